//! The Foxglove/Lichtblick layout for declutter recordings: a top-down 3D panel on the
//! table (with the bin, home, labels and a legend, all from the recording), a Plot of A, B
//! and A+B, a Raw Messages panel on `/progress` (the episode so far, whole after a seek)
//! and the event log.
//!
//! The 3D panel follows the `view_centre` frame (the recording's `/tf` puts it at the centre
//! of the [`View`]: table, walls, `home`, the bin and the legend), so the camera is centred
//! on any recording; the orthographic camera shows a `distance`-high strip of the plane
//! (Lichtblick: the view is `distance` tall and `distance × aspect` wide), so
//! [`Camera::for_view`] picks the distance that fits the view with a margin. Frame axes and
//! their labels are hidden: the frames are bookkeeping, not something to look at.

use crate::view::View;
use crate::{MetricsMessage, Topic};
use serde_json::{json, Value};

/// The committed layout's view height (m): every committed scene's view (a table up to
/// about 0.9 m across with its walls, home, bin and legend) fits in a panel at least as wide
/// as it is tall. `declutter layout SCENE` writes one fitted to any other scene.
pub const GENERIC_VIEW: f64 = 1.6;

/// The margin round the table and its walls, as a fraction of the view.
const MARGIN: f64 = 0.08;

/// The narrowest panel (width over height) the fitted view is made for.
pub const MIN_ASPECT: f64 = 1.0;

/// A top-down orthographic camera on the table's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The height of the view, m (Lichtblick's `distance` for an orthographic camera).
    pub distance: f64,
}

impl Camera {
    /// The camera that shows `view` whole, with a margin, in a panel at least
    /// [`MIN_ASPECT`] wide for its height.
    pub fn for_view(view: &View) -> Camera {
        let b = &view.bounds;
        let need = b.depth().max(b.width() / MIN_ASPECT);
        Camera {
            distance: need / (1.0 - 2.0 * MARGIN),
        }
    }

    /// The rectangle of the table plane it shows in a panel of `aspect` (width over
    /// height), centred on the table's centre: (half-width, half-height), m.
    pub fn half_extent(&self, aspect: f64) -> (f64, f64) {
        (self.distance * aspect / 2.0, self.distance / 2.0)
    }
}

/// A square grid under the table, centred on it, covering the widest view.
struct Grid {
    size: f64,
    divisions: u32,
}

impl Grid {
    /// Lines every 10 cm (every metre on views wider than [`COARSE_VIEW`]) over twice the
    /// view's height.
    fn for_camera(camera: Camera) -> Grid {
        let spacing = if camera.distance > COARSE_VIEW {
            1.0
        } else {
            0.1
        };
        let divisions = (2.0 * camera.distance / spacing).ceil().max(1.0) as u32;
        Grid {
            size: f64::from(divisions) * spacing,
            divisions,
        }
    }
}

/// Views taller than this (m) get a coarser grid.
const COARSE_VIEW: f64 = 5.0;

/// The Plot's y range: from −1 (a series at 0 off the border) to `max` when known — for a
/// layout made for one recording, a whole number above its final A+B, so the highest
/// series has headroom — or to what the data reaches (Lichtblick's automatic range, whose
/// top is the data's maximum).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlotRange {
    /// The top of the y axis, if fixed.
    pub max: Option<f64>,
}

impl PlotRange {
    /// Room above a final A+B of `a_plus_b`: a fifth more, at least one, a whole number.
    pub fn above(a_plus_b: usize) -> PlotRange {
        let top = a_plus_b as f64;
        PlotRange {
            max: Some((top + (top / 5.0).max(1.0)).ceil()),
        }
    }
}

/// The layout, with the 3D panel's camera at `camera` and the Plot's y range `plot`: the 3D
/// view, the Plot, the episode so far and the Log, and how they are arranged.
pub fn layout(camera: Camera, plot: PlotRange) -> Value {
    json!({
      "configById": {
        "3D!declutter": scene_panel(camera),
        "Plot!declutter": plot_panel(plot),
        "RawMessages!declutter": progress_panel(),
        "RosOut!declutter": log_panel()
      },
      "globalVariables": {},
      "userNodes": {},
      "playbackConfig": { "speed": 1 },
      "layout": {
        "first": "3D!declutter",
        "second": {
          "first": "Plot!declutter",
          "second": {
            "first": "RawMessages!declutter",
            "second": "RosOut!declutter",
            "direction": "column",
            "splitPercentage": 62
          },
          "direction": "column",
          "splitPercentage": 30
        },
        "direction": "row",
        "splitPercentage": 62
      }
    })
}

/// The 3D panel: the camera, the table-centred frame it follows, the topics and the grid.
fn scene_panel(camera: Camera) -> Value {
    let grid = Grid::for_camera(camera);
    json!({
      "cameraState": {
        "perspective": false,
        "distance": camera.distance,
        "phi": 0,
        "thetaOffset": 0,
        "targetOffset": [0, 0, 0],
        "target": [0, 0, 0],
        "targetOrientation": [0, 0, 0, 1],
        "fovy": 45,
        "near": 0.01,
        "far": 100
      },
      "followMode": "follow-pose",
      "followTf": "view_centre",
      "scene": {
        "enableStats": false,
        "backgroundColor": "#1e1e24",
        "transforms": { "showLabel": false, "axisScale": 0.2 }
      },
      "transforms": {
        "frame:view_centre": { "visible": false },
        "frame:table": { "visible": false }
      },
      "topics": {
        "/table": { "visible": true },
        "/scene": { "visible": true },
        "/gripper": { "visible": true },
        "/plan": { "visible": true }
      },
      "layers": {
        "grid": {
          "visible": true,
          "frameLocked": true,
          "label": "Grid",
          "instanceId": "grid",
          "layerId": "foxglove.Grid",
          "frameId": "view_centre",
          "size": grid.size,
          "divisions": grid.divisions,
          "lineWidth": 1,
          "color": "#248eff55",
          "position": [0, 0, -0.001],
          "rotation": [0, 0, 0]
        }
      },
      "publish": {
        "type": "point",
        "poseTopic": "/move_base_simple/goal",
        "pointTopic": "/clicked_point",
        "poseEstimateTopic": "/initialpose"
      },
      "imageMode": {}
    })
}

/// How each plotted `/metrics` field is drawn: colour and line width (px). A+B is drawn
/// first, wide and pale, so that where it equals A (no collisions) both stay visible.
fn series_style(field: &str) -> (&'static str, f64) {
    match field {
        "A_plus_B" => ("#9fb4ff", 6.0),
        "A" => ("#f28c1a", 2.0),
        _ => ("#e23b3b", 2.0),
    }
}

/// The Plot panel: A+B, A and B over time. The y axis starts at −1 so that a series at 0
/// is not drawn on the border (and the ticks stay whole numbers), and the legend sits above the chart, off the lines.
fn plot_panel(range: PlotRange) -> Value {
    let mut fields = MetricsMessage::PLOTTED;
    fields.sort_by_key(|(f, _)| *f != "A_plus_B");
    let mut panel = json!({
      "foxglovePanelTitle": "A (relocated), B (collisions), A+B",
      "paths": fields.map(|(field, label)| {
        let (color, width) = series_style(field);
        json!({
          "value": format!("{}.{field}", Topic::Metrics.name()),
          "enabled": true,
          "timestampMethod": "receiveTime",
          "label": label,
          "color": color,
          "lineSize": width,
          "showLine": true,
        })
      }),
      "minYValue": -1,
      "showXAxisLabels": true,
      "showYAxisLabels": true,
      "showLegend": true,
      "legendDisplay": "top",
      "showPlotValuesInLegend": true,
      "isSynced": true,
      "xAxisVal": "timestamp",
      "sidebarDimension": 240
    });
    if let Some(max) = range.max {
        panel["maxYValue"] = json!(max);
    }
    panel
}

/// The Raw Messages panel on `/progress`: the episode so far, whole after any seek.
fn progress_panel() -> Value {
    json!({
      "foxglovePanelTitle": "Episode so far (/progress)",
      "topicPath": Topic::Progress.name(),
      "diffEnabled": false,
      "diffMethod": "custom",
      "diffTopicPath": "",
      "showFullMessageForDiff": false,
      "expansion": "all",
      "fontSize": 12
    })
}

/// The Log panel on `/events`.
fn log_panel() -> Value {
    json!({
      "foxglovePanelTitle": "Events (/events: the latest only after a seek)",
      "searchTerms": [],
      "minLogLevel": 1,
      "topicToRender": Topic::Events.name()
    })
}

/// [`layout`] as the text written to a file (pretty JSON, a final newline).
pub fn layout_text(camera: Camera, plot: PlotRange) -> String {
    let mut s = serde_json::to_string_pretty(&layout(camera, plot)).expect("a layout serializes");
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use declutter_geom::Scene;
    use declutter_sim::SimConfig;

    fn scene(w: f64, d: f64, open: &str) -> Scene {
        Scene::from_json(&format!(
            r#"{{ "name": "t", "table": {{ "width": {w}, "depth": {d}, "open": [{open}] }},
                 "gripper": {{ "radius": 0.02, "home": [{}, -0.05] }},
                 "objects": [ {{ "id": "t", "pos": [{}, {}], "radius": 0.02, "target": true }} ] }}"#,
            w / 2.0,
            w / 2.0,
            d / 2.0
        ))
        .unwrap()
    }

    #[test]
    fn the_fitted_view_holds_the_table_walls_home_bin_and_legend_and_fills_the_panel() {
        for (w, d) in [
            (0.5, 0.5),
            (1.0, 1.0),
            (0.565, 0.51),
            (3.0, 0.4),
            (0.3, 2.0),
            (25.0, 25.0),
        ] {
            let s = scene(w, d, r#""bottom""#);
            let view = View::new(&s, &SimConfig::default());
            let cam = Camera::for_view(&view);
            let (fw, fd) = (view.bounds.width(), view.bounds.depth());
            for aspect in [MIN_ASPECT, 1.3, 1.8, 2.5] {
                let (hw, hh) = cam.half_extent(aspect);
                assert!(fw / 2.0 <= hw && fd / 2.0 <= hh, "{w}x{d} at {aspect}");
            }
            // Tight in the limiting direction at the narrowest panel.
            let (hw, hh) = cam.half_extent(MIN_ASPECT);
            let fill = (fw / (2.0 * hw)).max(fd / (2.0 * hh));
            assert!(fill > 0.8, "{w}x{d}: the view fills {fill} of the panel");
        }
    }
}

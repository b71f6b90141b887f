//! `TaskCore`: the driven episode (`declutter_sim::Retrieval`) the task-level Gymnasium
//! environment steps, with what its observation needs — poses, what the gripper can reach
//! now — and its picture.

use crate::errors::{config, runtime_error};
use crate::raster::{draw, Frame};
use crate::scene::PyScene;
use declutter_geom::{
    reachability, shaped_reachability, CSpace, ObjIdx, Outline, Removed, Scene, Shape, ShapeSpace,
};
use declutter_sim::{Control, Cycle, Grip, Retrieval};
use nalgebra::Vector2;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::sync::Mutex;

/// The per-object features of the environments' observations, in order (one home: the
/// Python side reads this list). `radius` is a box's or a polygon's bounding radius;
/// `shape_kind` is 0 for a disc, 1 for a box, 2 for a polygon; `extent_a`, `extent_b` a
/// disc's radius twice, a box's half sizes along its own axes, a polygon's half sizes of
/// its bounding box along the axes it was placed with (turning with it); `cos`, `sin` the
/// orientation (a box's angle, a polygon's turn since it was placed; 1, 0 for a disc).
pub(crate) const OBJECT_FEATURES: [&str; 13] = [
    "x",
    "y",
    "radius",
    "on_table",
    "is_target",
    "reachable",
    "held",
    "present",
    "shape_kind",
    "extent_a",
    "extent_b",
    "cos",
    "sin",
];

/// Object `i`'s `shape_kind`, `extent_a`, `extent_b`, `cos`, `sin` ([`OBJECT_FEATURES`])
/// when it has turned by `turn` since it was placed.
fn shape_features(scene: &Scene, i: ObjIdx, turn: f64) -> [f32; 5] {
    let (kind, [a, b], heading) = match (&scene.object(i).shape, scene.outline(i)) {
        (Some(Shape::Box { size, angle }), _) => {
            (1.0, [size[0] / 2.0, size[1] / 2.0], angle + turn)
        }
        (_, Outline::Convex(poly)) => {
            let half = |f: fn(&nalgebra::Vector2<f64>) -> f64| {
                let (lo, hi) = (poly.vertices().iter().map(f))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                        (l.min(v), h.max(v))
                    });
                (hi - lo) / 2.0
            };
            (2.0, [half(|v| v.x), half(|v| v.y)], turn)
        }
        (_, Outline::Disc(r)) => (0.0, [r, r], 0.0),
    };
    let (s, c) = heading.sin_cos();
    [kind, a as f32, b as f32, c as f32, s as f32]
}

/// What a relocation cycle did, for Python: `(what, failure kind, failure message)`.
type CycleReport = (&'static str, Option<String>, Option<String>);

/// What a command did, for Python: `(what, object index, failure kind, failure message)`.
type CommandReport = (&'static str, Option<usize>, Option<String>, Option<String>);

/// An observation's blocks, for Python: the objects' features (float32 bytes), the gripper
/// `(x, y, holds)`, the action mask (one byte per slot).
type Observation<'py> = (Bound<'py, PyBytes>, (f64, f64, bool), Bound<'py, PyBytes>);

/// One driven episode. Not thread-safe to step from two threads at once (a lock makes
/// that an orderly wait, not a race).
#[pyclass(module = "declutter._declutter", frozen)]
pub struct TaskCore {
    scene: PyScene,
    /// Where relocated objects go.
    bin: nalgebra::Point2<f64>,
    task: Mutex<Retrieval>,
}

impl TaskCore {
    fn with<T>(&self, f: impl FnOnce(&mut Retrieval) -> T) -> PyResult<T> {
        let mut guard = self.task.lock().map_err(runtime_error)?;
        Ok(f(&mut guard))
    }
}

#[pymethods]
impl TaskCore {
    /// A fresh episode on `scene` with the simulation config overridden by `config` (JSON).
    #[new]
    #[pyo3(signature = (scene, config = None))]
    fn new(scene: PyScene, config: Option<&str>) -> PyResult<TaskCore> {
        let cfg = self::config(config)?;
        let bin = cfg.bin_position(&scene.scene);
        let task = Retrieval::new((*scene.scene).clone(), cfg);
        Ok(TaskCore {
            scene,
            bin,
            task: Mutex::new(task),
        })
    }

    /// One relocation cycle of the object at `index` (the target: fetch it). Returns
    /// `("relocated" | "retrieved" | "failed", failure kind, failure message)`; `None`
    /// when the object is not on the table (nothing moved).
    fn retrieve(&self, py: Python<'_>, index: usize) -> PyResult<Option<CycleReport>> {
        let cycle = self.with(|task| py.detach(|| task.retrieve(ObjIdx(index as u32))))?;
        Ok(match cycle {
            Err(declutter_sim::Error::NotOnTable { .. }) => None,
            Err(e) => return Err(runtime_error(e)),
            Ok(Cycle::Relocated) => Some(("relocated", None, None)),
            Ok(Cycle::Retrieved) => Some(("retrieved", None, None)),
            Ok(Cycle::Failed(f)) => Some((
                "failed",
                Some(f.kind().name().to_string()),
                Some(f.to_string()),
            )),
        })
    }

    /// One command to the gripper: velocity `(vx, vy)` m/s for `period` s, `grip` 1 to
    /// grasp what it touches, -1 to release what it holds, 0 to only move. Returns
    /// `("moved" | "grasped" | "put_down" | "binned" | "retrieved" | "failed", object
    /// index, failure kind, failure message)`.
    fn control(
        &self,
        py: Python<'_>,
        vx: f64,
        vy: f64,
        grip: i32,
        period: f64,
    ) -> PyResult<CommandReport> {
        let grip = match grip {
            1 => Grip::Grasp,
            -1 => Grip::Release,
            _ => Grip::Hold,
        };
        let v = Vector2::new(vx, vy);
        if !(v.x.is_finite() && v.y.is_finite() && period.is_finite() && period > 0.0) {
            return Err(crate::errors::value_error(format!(
                "a command needs a finite velocity and a period > 0, got ({vx}, {vy}) for {period} s"
            )));
        }
        let done = self.with(|t| py.detach(|| t.control(v, grip, period)))?;
        Ok(match done.map_err(runtime_error)? {
            Control::Moved => ("moved", None, None, None),
            Control::Grasped(o) => ("grasped", Some(o.index()), None, None),
            Control::PutDown(o) => ("put_down", Some(o.index()), None, None),
            Control::Binned(o) => ("binned", Some(o.index()), None, None),
            Control::Retrieved => ("retrieved", None, None, None),
            Control::Failed(f) => (
                "failed",
                None,
                Some(f.kind().name().to_string()),
                Some(f.to_string()),
            ),
        })
    }

    /// The observation's blocks as float32 bytes: the objects, `max_objects` rows of
    /// [`OBJECT_FEATURES`] (padding rows zero), the gripper `(x, y, holds)`, and the action
    /// mask, one byte per slot (1 where the object is reachable now). `reachable` false
    /// skips the reachability (its column and the mask stay 0).
    fn observe<'py>(
        &self,
        py: Python<'py>,
        max_objects: usize,
        reachable: bool,
    ) -> PyResult<Observation<'py>> {
        let scene = &self.scene.scene;
        let f = OBJECT_FEATURES.len();
        let (rows, gripper, mask) = self.with(|t| {
            let world = t.world();
            let mut rows = vec![0f32; max_objects * f];
            let mut mask = vec![0u8; max_objects];
            let reach = reachable
                .then(|| t.perceived())
                .flatten()
                .map(|(p, original)| {
                    let r = if p.has_shapes() {
                        shaped_reachability(&ShapeSpace::of_scene(&p), &Removed::NONE)
                    } else {
                        reachability(&CSpace::new(&p), &Removed::NONE)
                    };
                    let mut flags = vec![false; scene.len()];
                    for (j, &o) in original.iter().enumerate() {
                        flags[o.index()] = r.is_reachable(ObjIdx(j as u32));
                    }
                    flags
                });
            for i in scene.indices().take(max_objects) {
                let row = &mut rows[i.index() * f..(i.index() + 1) * f];
                let r = scene.radius(i);
                let pose = world.turned(i);
                let on = pose.map(|(p, _)| p);
                let can = reach.as_ref().is_some_and(|fl| fl[i.index()]) && on.is_some();
                let c = on.unwrap_or_default();
                let flag = |b: bool| if b { 1.0 } else { 0.0 };
                let [kind, a, b, cos, sin] = shape_features(scene, i, pose.map_or(0.0, |p| p.1));
                row.copy_from_slice(&[
                    c.x as f32,
                    c.y as f32,
                    r as f32,
                    flag(on.is_some()),
                    flag(i == scene.target()),
                    flag(can),
                    flag(t.held() == Some(i)),
                    1.0,
                    kind,
                    a,
                    b,
                    cos,
                    sin,
                ]);
                mask[i.index()] = u8::from(can);
            }
            let g = world.gripper();
            (rows, (g.x, g.y, t.held().is_some()), mask)
        })?;
        let bytes: Vec<u8> = rows.iter().flat_map(|v| v.to_ne_bytes()).collect();
        Ok((PyBytes::new(py, &bytes), gripper, PyBytes::new(py, &mask)))
    }

    /// `(time s, time limit s, relocated A, collisions B, over)`.
    fn status(&self) -> PyResult<(f64, f64, usize, usize, bool)> {
        self.with(|t| {
            let p = t.progress();
            (
                t.time(),
                t.time_limit(),
                p.relocated,
                p.collisions,
                t.is_over(),
            )
        })
    }

    /// The scene as perceived now, as JSON (for a policy that plans afresh); `None` once
    /// the target is off the table.
    fn perceived_json(&self) -> PyResult<Option<String>> {
        self.with(|t| t.perceived().map(|(s, _)| s.doc().to_json_pretty()))
    }

    /// The scene as perceived now: its objects' indices in the episode's scene.
    fn perceived_indices(&self) -> PyResult<Option<Vec<usize>>> {
        self.with(|t| {
            t.perceived()
                .map(|(_, o)| o.iter().map(|i| i.index()).collect())
        })
    }

    /// The route a planned approach would take now from the gripper to contact with the
    /// object at `index` (routed motion in the perceived state); `None` when there is none.
    fn approach_route(&self, py: Python<'_>, index: usize) -> PyResult<Option<Vec<(f64, f64)>>> {
        if index >= self.scene.scene.len() {
            return Ok(None);
        }
        self.with(|t| {
            py.detach(|| t.approach_route(ObjIdx(index as u32)))
                .map(|r| r.iter().map(|p| (p.x, p.y)).collect())
        })
    }

    /// The route a planned carry-out would take now for the held object to the bin;
    /// `None` when nothing is held or there is none.
    fn carry_route(&self, py: Python<'_>) -> PyResult<Option<Vec<(f64, f64)>>> {
        self.with(|t| {
            py.detach(|| t.carry_route())
                .map(|r| r.iter().map(|p| (p.x, p.y)).collect())
        })
    }

    /// The index of the object the gripper holds, if any.
    fn held(&self) -> PyResult<Option<usize>> {
        self.with(|t| t.held().map(|o| o.index()))
    }

    /// Where relocated objects go `(x, y)`.
    fn bin(&self) -> (f64, f64) {
        (self.bin.x, self.bin.y)
    }

    /// The gripper's centre `(x, y)` now.
    fn gripper(&self) -> PyResult<(f64, f64)> {
        self.with(|t| {
            let g = t.world().gripper();
            (g.x, g.y)
        })
    }

    /// The state drawn as an RGB image, `height` rows of `width` pixels, 3 bytes each.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let scene = &self.scene.scene;
        let pixels = self.with(|t| {
            let world = t.world();
            let frame = Frame {
                poses: scene.indices().map(|i| world.turned(i)).collect(),
                gripper: world.gripper(),
                bin: self.bin,
            };
            draw(scene, &frame, width, height)
        })?;
        Ok(PyBytes::new(py, &pixels))
    }

    /// End the episode: its `{metrics, events}` as JSON (the CLI's `run --json` form). The
    /// world stays, to be observed and drawn; a second call is a `RuntimeError`.
    fn finish(&self) -> PyResult<String> {
        let episode = self.with(|t| t.finish())?.map_err(runtime_error)?;
        serde_json::to_string(&episode.named(&self.scene.scene)).map_err(runtime_error)
    }
}

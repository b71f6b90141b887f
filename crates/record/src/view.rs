//! [`View`]: what a recording frames — the table with its walls, `home` and the drop bin,
//! and the legend beside them. One home for these rectangles: `/table` draws them, `/tf`
//! puts the `view_centre` frame at their centre, and [`crate::layout::Camera::for_view`]
//! fits the 3D panel's camera to them.

use declutter_geom::{Aabb, Scene};
use declutter_sim::SimConfig;
use nalgebra::{Point2, Vector2};

/// The side of the square drawn for the drop bin, m: the simulator's
/// [`declutter_sim::BIN_SIZE`].
pub const BIN_SIZE: f64 = declutter_sim::BIN_SIZE;

/// The legend column's width as a fraction of the framed height.
const LEGEND_WIDTH: f64 = 0.32;

/// The rectangles a recording of `scene` frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The table with the walls on its closed sides.
    pub table: Aabb,
    /// Where the gripper starts and returns.
    pub home: Point2<f64>,
    /// Where relocated objects are dropped.
    pub bin: Point2<f64>,
    /// The bin's square ([`BIN_SIZE`] on a side, centred on `bin`).
    pub bin_box: Aabb,
    /// The legend's column, right of everything else.
    pub legend: Aabb,
    /// Everything above.
    pub bounds: Aabb,
}

impl View {
    /// The view of `scene` run with `cfg` (whose `bin_offset` places the bin).
    pub fn new(scene: &Scene, cfg: &SimConfig) -> View {
        let table = scene.walls().extent();
        let (home, bin) = (scene.home(), cfg.bin_position(scene));
        let half = Vector2::new(BIN_SIZE, BIN_SIZE) / 2.0;
        let bin_box = Aabb {
            lo: bin - half,
            hi: bin + half,
        };
        let g = scene.gripper_radius();
        let home_box = Aabb { lo: home, hi: home }.grown(g);
        let framed = table.union(&bin_box).union(&home_box);
        let w = LEGEND_WIDTH * framed.depth().max(framed.width() / 2.0);
        let legend = Aabb {
            lo: Point2::new(framed.hi.x + 0.1 * w, framed.lo.y),
            hi: Point2::new(framed.hi.x + 1.1 * w, framed.hi.y),
        };
        View {
            table,
            home,
            bin,
            bin_box,
            legend,
            bounds: framed.union(&legend),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_holds_the_table_its_walls_home_and_the_bin() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
        for name in ["paper-fig2", "paper-fig1-shelf", "gen-s11-n100"] {
            let s = Scene::from_path(format!("{dir}{name}.json")).unwrap();
            let cfg = SimConfig::default();
            let v = View::new(&s, &cfg);
            let inside = |p: Point2<f64>| v.bounds.contains(&p, 1e-12);
            for (_, w) in s.walls().boxes() {
                assert!(inside(w.lo) && inside(w.hi), "{name}");
            }
            assert!(inside(s.home()) && inside(v.bin_box.lo) && inside(v.bin_box.hi));
            assert_eq!(v.bin, cfg.bin_position(&s));
            // The bin lies beyond the table, where the simulator drops objects.
            assert!(!s.table_box().contains(&v.bin, 0.0), "{name}");
            assert!(v.legend.lo.x > v.table.hi.x && v.legend.lo.x > v.bin_box.hi.x);
        }
    }
}

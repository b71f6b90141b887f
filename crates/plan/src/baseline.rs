//! The distance-optimal baseline (Dogar & Srinivasa 2012, as used in the paper): go
//! straight from `home` to the target and relocate everything the segment cuts.

use crate::error::{Error, Result};
use crate::plan::{polyline_length, Plan};
use crate::Planner;
use declutter_geom::{CSpace, Scene, Side};
use nalgebra::Point2;

/// The straight-line baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct Baseline;

impl Planner for Baseline {
    fn name(&self) -> &'static str {
        "baseline"
    }

    /// The segment from `home` to the target centroid, cut where it enters the target's
    /// C-space disc; every other obstacle whose C-space interior it enters is relocated, in
    /// order of first entry. Nothing is left on the path, so `predicted_collisions` is empty.
    ///
    /// # Errors
    /// [`Error::CrossesWall`] if the segment crosses a wall.
    fn plan(&self, scene: &Scene) -> Result<Plan> {
        let cs = CSpace::new(scene);
        let home = scene.home();
        let t = cs.disc(scene.target());
        let v = t.c - home;
        let d = v.norm();
        let contact = home + v * ((d - t.r).max(0.0) / d);
        if let Some(side) = crosses_wall(&cs, &home, &contact) {
            return Err(Error::CrossesWall(side.name().into()));
        }
        let mut skip = vec![false; cs.len()];
        skip[scene.target().index()] = true;
        let relocations: Vec<_> = cs
            .segment_hits(&home, &contact, &skip)
            .into_iter()
            .map(|(_, i)| i)
            .collect();
        let path = vec![home, contact];
        Ok(Plan {
            planner: self.name(),
            hops: relocations.len(),
            relocations,
            path_length: polyline_length(&path),
            path,
            predicted_collisions: Vec::new(),
        })
    }
}

/// The first wall (closed side) that segment `a → b` crosses properly, if any.
pub(crate) fn crosses_wall(cs: &CSpace, a: &Point2<f64>, b: &Point2<f64>) -> Option<Side> {
    let cross = |u: nalgebra::Vector2<f64>, v: nalgebra::Vector2<f64>| u.x * v.y - u.y * v.x;
    Side::ALL.into_iter().find(|&s| {
        if cs.is_open(s) {
            return false;
        }
        let (p, q) = cs.side_segment(s);
        let (d, e) = (b - a, q - p);
        let (s1, s2) = (cross(e, a - p), cross(e, b - p));
        let (t1, t2) = (cross(d, p - a), cross(d, q - a));
        s1 * s2 < 0.0 && t1 * t2 < 0.0
    })
}

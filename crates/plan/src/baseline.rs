//! The distance-optimal baseline (Dogar & Srinivasa 2012, as used in the paper): go
//! straight from `home` to the target and relocate everything the segment cuts.

use crate::error::{Error, Result};
use crate::plan::{polyline_length, Plan};
use crate::{Planner, PlannerKind};
use declutter_geom::{CSpace, Scene};

/// The straight-line baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct Baseline;

impl Planner for Baseline {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Baseline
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
        if let Some(side) = cs.crosses_wall(&home, &contact) {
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
            planner: self.kind(),
            hops: relocations.len(),
            relocations,
            path_length: polyline_length(&path),
            path,
            predicted_collisions: Vec::new(),
        })
    }
}

//! The distance-optimal baseline (Dogar & Srinivasa 2012, as used in the paper): go
//! straight from `home` to the target and relocate everything the segment cuts.

use crate::error::{Error, Result};
use crate::plan::{Plan, PlanOptions};
use crate::{Planner, PlannerKind};
use declutter_geom::{CSpace, Removed, Scene};
use nalgebra::Point2;

/// The straight-line baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct Baseline;

impl Planner for Baseline {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Baseline
    }

    /// The segment from `home` to the target centroid, cut where it enters the target's
    /// C-space disc; every other obstacle whose C-space interior it enters is relocated, in
    /// order of first entry. Nothing is left on the path, so `predicted_collisions` lists
    /// only carry-out sweeps. The segment is not routed: its `clearance` is the one it
    /// happens to keep from the kept objects, capped at the option's.
    ///
    /// # Errors
    /// [`Error::CrossesWall`] if the segment crosses a wall.
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        crate::plan::ensure_freeable(scene)?;
        let cs = CSpace::new(scene);
        let home = scene.home();
        let t = cs.disc(scene.target());
        let v = t.c - home;
        let d = v.norm();
        let contact = home + v * ((d - t.r).max(0.0) / d);
        if let Some(side) = cs.crosses_wall(&home, &contact) {
            return Err(Error::CrossesWall(side.name().into()));
        }
        let skip = Removed::NONE.with(scene.target());
        let relocations: Vec<_> = cs
            .segment_hits(&home, &contact, &skip)
            .into_iter()
            .map(|(_, i)| i)
            .collect();
        let mut gone = skip;
        for &o in &relocations {
            gone.insert(o);
        }
        let clearance = segment_clearance(&cs, &gone, home, contact).min(opts.clearance);
        Ok(Plan::new(
            self.kind(),
            relocations,
            vec![home, contact],
            clearance,
        ))
    }
}

/// The smallest gap between segment `a → b` and the kept (not `gone`) C-space discs.
pub(crate) fn segment_clearance(
    cs: &CSpace,
    gone: &Removed,
    a: Point2<f64>,
    b: Point2<f64>,
) -> f64 {
    cs.discs()
        .iter()
        .enumerate()
        .filter(|(i, _)| !gone.contains_index(*i))
        .map(|(_, d)| d.segment_gap(&a, &b))
        .fold(f64::INFINITY, f64::min)
}

//! The planners' common output.

use crate::predict::{predict, NamedPrediction, PredictedCollision};
use crate::replay::Replay;
use crate::{Motion, PlannerKind};
use declutter_geom::internals::{reachable_by_crops, DiscIndex};
use declutter_geom::{reachability, CSpace, Disc, ObjIdx, Removed, Scene};
use nalgebra::Point2;

/// The default clearance margin (m) a planner's router keeps from kept objects, and the
/// simulator's routed moves too (`SimConfig::clearance`).
pub const DEFAULT_CLEARANCE: f64 = 0.003;

/// Options every planner takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Margin (m) the router keeps between the gripper and every kept object, relaxed to
    /// half, a quarter and none only where no path has it (see
    /// [`declutter_geom::internals::clearance_ladder`]); also the margin a carry-out must keep for the
    /// carried object to be predicted collision-free. 0 gives the paper's tangent paths.
    pub clearance: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            clearance: DEFAULT_CLEARANCE,
        }
    }
}

/// Half-size of the first crop deciding whether a disc is reachable ([`Plan::check`], the
/// planners' orders and searches), in its C-space radii: a box a few radii wide usually
/// proves a disc enclosed by its neighbours.
const FIRST_CROP: f64 = 3.0;

/// [`Error::ShapedScene`] for a scene with boxes or polygons (the planner types plan discs;
/// [`crate::PlannerKind`] takes such a scene to [`crate::plan_shapes`]), then
/// [`Error::Unfreeable`] when the gripper could not touch the target even with every other
/// object gone (exact: the reachability of the target's disc alone among the walls, unless
/// a straight way out to an open side proves it first). Every
/// planner asks this first, so such a scene gets the same one-line answer from each.
pub(crate) fn ensure_freeable(scene: &Scene) -> crate::error::Result<()> {
    if scene.has_shapes() {
        return Err(crate::error::Error::ShapedScene);
    }
    let t = scene.target();
    let disc = Disc {
        c: scene.centre(t),
        r: scene.radius(t) + scene.gripper_radius(),
    };
    let alone = declutter_geom::internals::cspace_from_parts(
        vec![disc],
        scene.walls().space(scene.gripper_radius()),
        ObjIdx(0),
    );
    // Straight out to an open side, most targets; else the reachability decides.
    if declutter_geom::internals::touched_from_outside(&alone, &Removed::NONE, ObjIdx(0))
        || reachability(&alone, &Removed::NONE).is_reachable(ObjIdx(0))
    {
        Ok(())
    } else {
        Err(crate::error::Error::Unfreeable(scene.id(t).into()))
    }
}

pub(crate) fn reachable_now(cs: &CSpace, index: &DiscIndex, removed: &Removed, d: ObjIdx) -> bool {
    reachable_by_crops(cs, index, removed, d, FIRST_CROP * cs.disc(d).r)
}

/// A rearrangement plan: which obstacles to relocate, in order, and the gripper's path.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The planner that made it.
    pub planner: PlannerKind,
    /// Obstacles to relocate, first to last (outermost first).
    pub relocations: Vec<ObjIdx>,
    /// The gripper point's path as a polyline, starting at `home`.
    pub path: Vec<Point2<f64>>,
    /// Links in the chain of objects from the first relocated obstacle to the target
    /// (equal to the number of relocations; 0 when the target is reachable as it is).
    pub hops: usize,
    /// Length of `path`, metres.
    pub path_length: f64,
    /// The clearance (m) the path keeps from every kept object until it first touches an
    /// object to grasp: the largest of the clearance ladder (up to
    /// [`PlanOptions::clearance`]) that admitted it.
    pub clearance: f64,
    /// Whether the planner's first answer was repaired to make it executable (only
    /// min-rearrange's chains ever are).
    pub repair: Repair,
}

/// Whether and how a planner made its first answer executable: min-rearrange's repair of a
/// chain that does not free the target (see `repair.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Repair {
    /// The planner's answer as it is.
    #[default]
    None,
    /// Each blocked step of the chain unblocked by relocating first the disc blocking it:
    /// `added` relocations more than the chain.
    Unblocked {
        /// Relocations added to the chain.
        added: usize,
    },
    /// A step no blocker unblocked, and a min-hop chain planned anew from there
    /// (the relocations so far kept, costing no hop) freed the target.
    Replanned,
    /// Neither unblocking nor replanning freed the target: the chain's reachable prefix,
    /// then the exact search's fewest more (greedy where the search is past its budget).
    Searched,
    /// No repair was found: the chain stands, infeasible.
    Failed,
}

impl std::fmt::Display for Repair {
    /// `none`, `unblocked +K`, `replanned`, `searched`, `failed`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Repair::None => f.write_str("none"),
            Repair::Unblocked { added } => write!(f, "unblocked +{added}"),
            Repair::Replanned => f.write_str("replanned"),
            Repair::Searched => f.write_str("searched"),
            Repair::Failed => f.write_str("failed"),
        }
    }
}

impl Repair {
    /// Whether the plan was changed by a repair.
    pub fn changed(self) -> bool {
        matches!(
            self,
            Repair::Unblocked { .. } | Repair::Replanned | Repair::Searched
        )
    }
}

/// A [`Plan`] with ids instead of indices (see [`Plan::named`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NamedPlan<'s> {
    /// The planner.
    pub planner: PlannerKind,
    /// Ids of the obstacles to relocate, in order.
    pub relocations: Vec<&'s str>,
    /// The path as `[x, y]` pairs.
    pub path: Vec<[f64; 2]>,
    /// [`Plan::hops`].
    pub hops: usize,
    /// [`Plan::path_length`].
    pub path_length: f64,
    /// [`Plan::clearance`].
    pub clearance: f64,
    /// [`Plan::repair`], absent when none.
    #[serde(skip_serializing_if = "is_none")]
    pub repair: Repair,
    /// [`Plan::predict`]'s collisions for one motion, with ids (`{id, stage}`), when the
    /// plan was named with them ([`Plan::named_with`]); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_collisions: Option<Vec<NamedPrediction<'s>>>,
}

/// What [`Plan::check`] finds when it replays a plan geometrically.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Check {
    /// Relocations (by position in the plan) that are not reachable when their turn comes,
    /// with everything before them removed.
    pub unreachable_steps: Vec<usize>,
    /// Whether the target is reachable once every relocation is done.
    pub target_reachable: bool,
}

impl Check {
    /// A plan is feasible when every relocation and then the target can be touched in turn.
    pub fn feasible(&self) -> bool {
        self.unreachable_steps.is_empty() && self.target_reachable
    }
}

impl Plan {
    /// The plan of `planner` that relocates `relocations` in order along `path` (whose
    /// approach keeps `clearance`), with its length and hops: the planner's answer. What
    /// its execution will touch is an analysis, [`Plan::predict`].
    pub fn new(
        planner: PlannerKind,
        relocations: Vec<ObjIdx>,
        path: Vec<Point2<f64>>,
        clearance: f64,
    ) -> Plan {
        Plan {
            planner,
            hops: relocations.len(),
            path_length: polyline_length(&path),
            clearance,
            path,
            relocations,
            repair: Repair::None,
        }
    }

    /// The kept objects (neither relocated nor the target) executing this plan on `scene`
    /// with `motion` is expected to touch, each with its stage: those whose C-space disc the
    /// path enters, in order of first entry, then those a carry-out sweeps — in routed motion
    /// where the carried object (with the gripper holding it) has no way out, in paper motion
    /// wherever its way back along the approach brings it (see the `predict` module).
    /// Computed on demand: an analysis of the plan, not part of it.
    ///
    /// Approximate on a scene with boxes or polygons: each object is taken as its bounding
    /// disc (round its centre), so the prediction is a superset of what the exact shapes
    /// would touch along the same motion (`declutter plan` and the figures leave it out on
    /// such scenes).
    pub fn predict(&self, scene: &Scene, motion: Motion) -> Vec<PredictedCollision> {
        predict(scene, &self.relocations, &self.path, motion)
    }

    /// Replay the relocations with exact reachability: each must be touchable with the ones
    /// before it removed, and the target at the end. Each step is decided on a crop: first
    /// through the hole the step before left (a closed crop round the object and a point
    /// known reachable, [`touch_from`](declutter_geom::internals::touch_from); for the first step, where the path first touches
    /// it), then on the smallest crop that proves it ([`reachable_by_crops`]). A chain costs
    /// about one small reachability per step, whatever the scene's size.
    ///
    /// On a scene with boxes or polygons, the exact shaped replay ([`crate::check_shapes`]).
    pub fn check(&self, scene: &Scene) -> Check {
        if scene.has_shapes() {
            return crate::check_shapes(self, scene.doc())
                .expect("a validated scene's document gives its shape space");
        }
        let cs = CSpace::new(scene);
        Replay::new(&cs, &self.path, self.relocations.first().copied()).check(&self.relocations)
    }

    /// The plan with object ids resolved in `scene` and `predicted` (from
    /// [`Plan::predict`]) beside it, for JSON (`plan --json`, the recording's `plan.json`
    /// attachment).
    pub fn named_with<'s>(
        &'s self,
        scene: &'s Scene,
        predicted: &[PredictedCollision],
    ) -> NamedPlan<'s> {
        NamedPlan {
            predicted_collisions: Some(predicted.iter().map(|c| c.named(scene)).collect()),
            ..self.named(scene)
        }
    }

    /// The plan with object ids resolved in `scene`, for JSON: `planner`, `relocations`,
    /// `path`, `hops`, `path_length`, `clearance`.
    pub fn named<'s>(&'s self, scene: &'s Scene) -> NamedPlan<'s> {
        NamedPlan {
            planner: self.planner,
            relocations: self.relocation_ids(scene),
            path: self.path.iter().map(|p| [p.x, p.y]).collect(),
            hops: self.hops,
            path_length: self.path_length,
            clearance: self.clearance,
            repair: self.repair,
            predicted_collisions: None,
        }
    }

    /// The ids of the relocated objects, in order.
    pub fn relocation_ids<'s>(&self, scene: &'s Scene) -> Vec<&'s str> {
        self.relocations.iter().map(|&i| scene.id(i)).collect()
    }
}

fn is_none(r: &Repair) -> bool {
    *r == Repair::None
}

/// Length of a polyline.
pub(crate) fn polyline_length(path: &[Point2<f64>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Discs not in `skip` whose interior `path` enters, in order of first entry along the path.
pub fn path_hits(cs: &CSpace, path: &[Point2<f64>], skip: &Removed) -> Vec<ObjIdx> {
    path_hits_at(cs, path, skip)
        .into_iter()
        .map(|(_, i)| i)
        .collect()
}

/// [`path_hits`] with where each disc is first entered: the segment's index in `path` and
/// the parameter along it.
pub(crate) fn path_hits_at(
    cs: &CSpace,
    path: &[Point2<f64>],
    skip: &Removed,
) -> Vec<((usize, f64), ObjIdx)> {
    let mut seen = vec![false; cs.len()];
    let mut out = Vec::new();
    let index = cs.index();
    for (k, w) in path.windows(2).enumerate() {
        for (t, i) in index.segment_hits(&w[0], &w[1], skip) {
            if !seen[i.index()] {
                seen[i.index()] = true;
                out.push(((k, t), i));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planner;
    use declutter_geom::{generate, GenParams};

    /// The replay with a whole-table reachability per step.
    fn check_by_full_replay(plan: &Plan, scene: &Scene) -> Check {
        let cs = CSpace::new(scene);
        let mut removed = Removed::with_capacity(cs.len());
        let mut unreachable_steps = Vec::new();
        for (k, &o) in plan.relocations.iter().enumerate() {
            if !reachability(&cs, &removed).is_reachable(o) {
                unreachable_steps.push(k);
            }
            removed.insert(o);
        }
        Check {
            unreachable_steps,
            target_reachable: reachability(&cs, &removed).is_reachable(scene.target()),
        }
    }

    #[test]
    fn the_cropped_check_equals_a_whole_table_replay() {
        let (mut steps, mut infeasible) = (0, 0);
        for seed in 0..40u64 {
            let n = [9usize, 30, 100, 400][seed as usize % 4];
            let scene = Scene::new(generate(&GenParams::ring_scaled(seed, n)).unwrap()).unwrap();
            for k in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
                let mut plan = k.plan(&scene).unwrap();
                assert_eq!(plan.check(&scene), check_by_full_replay(&plan, &scene));
                // The same relocations reversed: mostly unreachable steps.
                plan.relocations.reverse();
                let check = plan.check(&scene);
                assert_eq!(check, check_by_full_replay(&plan, &scene));
                infeasible += usize::from(!check.feasible());
                steps += plan.relocations.len();
            }
        }
        assert!(
            steps > 200 && infeasible > 20,
            "{steps} steps, {infeasible} infeasible"
        );
    }
}

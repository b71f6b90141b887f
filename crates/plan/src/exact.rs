//! The exact planner: a minimum-cardinality set of obstacles whose removal lets the gripper
//! touch the target's C-space disc — Minimum Constraint Removal restricted to discs (Hauser
//! 2014) — decided with the exact reachability routine.
//!
//! **Why a search over removal sets is complete.** Take any path from an open side to the
//! target disc and order the discs it enters by first entry. Before entering the first, the
//! path runs in free space, so that disc is reachable with nothing removed; before entering
//! the `i`-th it runs only through free space and the discs before it, so that disc is
//! reachable once those are removed. Hence every removal set that frees the target can be
//! built one *reachable* disc at a time, and a breadth-first search over sets by size —
//! children of `S` are `S ∪ {d}` for each disc `d` reachable with `S` removed — meets a
//! minimum set first. Sets are deduplicated. Whether a set frees the target is decided on
//! the smallest crop round the target that proves it (`reachable_by_crops`: usually a box
//! a few radii wide, since the target stays enclosed); only the sets that are expanded pay
//! a whole-table reachability, for their children — so the last level, the largest, costs
//! little (dense N = 100: 966 whole-table reachabilities instead of 3,736).
//!
//! **Which minimum set.** The minimum sets found at the optimal size — up to
//! [`MAX_CANDIDATES`], found within the [`MORE_CANDIDATE_SETS`] budget after the first
//! one, in the search's (deterministic) order — are made into plans: the
//! router's path from `home` to the target with the set removed (the largest clearance of
//! the ladder that admits one), the relocations in the order that path first enters them —
//! which is a valid order by the argument above, since a minimum set is minimal so every
//! such path crosses each of its discs. The plan whose predicted collisions are fewest wins,
//! then the shorter path. The search is exponential in the optimum in the worst case
//! (MCR is NP-hard): it gives up past a budget ([`MAX_SETS`]); the README gives measured
//! times.

use crate::error::{Error, Result};
use crate::plan::{routed, Plan, PlanOptions};
use crate::{Planner, PlannerKind};
use declutter_geom::{
    reachability, reachable_by_crops, CSpace, ObjIdx, Reachability, Scene, CROPS_FROM,
};
use nalgebra::Point2;
use std::collections::BTreeSet;

/// Minimum sets made into plans to choose among (the first found, in search order).
pub const MAX_CANDIDATES: usize = 16;

/// Budget (sets × discs) for the sets examined after the first minimum one is found,
/// looking for more to choose among: the count is exact either way; this bounds the search
/// for alternatives (proving there are no more costs the whole optimal level — 1.2 s instead
/// of 0.15 s on the dense N = 100 scene). 500 sets at N = 100, 1,666 at N = 30.
pub const MORE_CANDIDATE_SETS: usize = 50_000;

/// The search's budget: removal sets examined times discs in the scene (each set costs at
/// most one exact reachability, linear-ish in the discs). Past it the search gives up with
/// [`Error::SearchLimit`] rather than return a set it cannot prove minimum: 2·10⁴ sets (about
/// 2 s) at N = 100, 200 at N = 10⁴, so a huge scene fails in seconds instead of hanging.
pub const MAX_SETS: usize = 2_000_000;

/// The exact minimum-relocation planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Exact;

/// A removal set (ascending indices) and the reachability with it removed, computed when
/// the set is expanded (most sets of the last level never are).
struct Node {
    set: Vec<u32>,
    reach: Option<Reachability>,
}

/// Half-size of the first crop round the target whose reachability decides whether a set
/// frees it, in the target's C-space radii.
const TARGET_CROP: f64 = 3.0;

/// Minimum removal sets of `cs` freeing `target` (up to `limit` of them, all of the same,
/// minimum size, found within the [`MORE_CANDIDATE_SETS`] budget after the first), or an
/// error when none exists or the search is too large.
///
/// # Errors
/// [`Error::NoFrontier`] when no set frees the target; [`Error::SearchLimit`] past the
/// [`MAX_SETS`] budget (sets × discs).
pub fn minimum_sets(cs: &CSpace, target: ObjIdx, limit: usize) -> Result<Vec<Vec<ObjIdx>>> {
    minimum_sets_after(cs, target, &[], limit)
}

/// [`minimum_sets`] of the discs to remove besides those flagged in `base` (already gone;
/// may be shorter than the disc list): the fewest more that free the target.
///
/// # Errors
/// As [`minimum_sets`].
pub fn minimum_sets_after(
    cs: &CSpace,
    target: ObjIdx,
    base: &[bool],
    limit: usize,
) -> Result<Vec<Vec<ObjIdx>>> {
    let n = cs.len();
    let removed_of = |set: &[u32]| {
        let mut r = removed_flags(base, n);
        for &i in set {
            r[i as usize] = true;
        }
        r
    };
    let root = reachability(cs, &removed_of(&[]));
    if root.is_reachable(target) {
        return Ok(vec![Vec::new()]);
    }
    let index = cs.index();
    let frees = |set: &[u32]| {
        let first = TARGET_CROP * cs.disc(target).r;
        reachable_by_crops(cs, &index, &removed_of(set), target, first)
    };
    let mut level = vec![Node {
        set: Vec::new(),
        reach: Some(root),
    }];
    let mut seen: BTreeSet<Vec<u32>> = BTreeSet::new();
    while !level.is_empty() {
        let mut next = Vec::new();
        let mut found: Vec<Vec<ObjIdx>> = Vec::new();
        let mut after_first = 0usize;
        for node in &mut level {
            let reach = node
                .reach
                .get_or_insert_with(|| reachability(cs, &removed_of(&node.set)));
            for d in reach.reachable() {
                // (Reachable discs are never removed ones, so never in `base`.)
                if d == target || node.set.binary_search(&d.0).is_ok() {
                    continue;
                }
                let mut set = node.set.clone();
                let at = set.binary_search(&d.0).unwrap_err();
                set.insert(at, d.0);
                if !seen.insert(set.clone()) {
                    continue;
                }
                if seen.len().saturating_mul(n.max(1)) > MAX_SETS {
                    return Err(Error::SearchLimit {
                        planner: "exact",
                        steps: seen.len(),
                    });
                }
                if !found.is_empty() {
                    after_first += 1;
                    if after_first.saturating_mul(n.max(1)) > MORE_CANDIDATE_SETS {
                        return Ok(found);
                    }
                }
                // On a small table the whole-table answer is the cheap one: keep it.
                let (freed, reach) = if n < CROPS_FROM {
                    let r = reachability(cs, &removed_of(&set));
                    (r.is_reachable(target), Some(r))
                } else {
                    (frees(&set), None)
                };
                if freed {
                    found.push(set.iter().map(|&i| ObjIdx(i)).collect());
                    if found.len() >= limit {
                        return Ok(found);
                    }
                } else if found.is_empty() {
                    next.push(Node { set, reach });
                }
            }
        }
        if !found.is_empty() {
            return Ok(found);
        }
        level = next;
    }
    Err(Error::NoFrontier)
}

impl Planner for Exact {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Exact
    }

    /// A minimum set of relocations (see the module doc), ordered along the router's path
    /// to the target with the set removed; among minimum sets the one with the fewest
    /// predicted collisions, then the shortest path.
    ///
    /// # Errors
    /// [`Error::NoFrontier`] when no relocation frees the target; [`Error::SearchLimit`] for
    /// a search too large; [`Error::Unroutable`] if the router finds no path with a minimum
    /// set removed (which reachability says exists).
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        let cs = CSpace::new(scene);
        let target = scene.target();
        let sets = minimum_sets(&cs, target, MAX_CANDIDATES)?;
        let mut best: Option<Plan> = None;
        for set in sets {
            let plan = plan_for(scene, &cs, &set, opts.clearance)?;
            let better = best.as_ref().is_none_or(|b| {
                (plan.predicted_collisions.len(), plan.path_length)
                    < (b.predicted_collisions.len(), b.path_length)
            });
            if better {
                best = Some(plan);
            }
        }
        best.ok_or(Error::NoFrontier)
    }
}

/// The plan relocating `set`: the routed path to the target with `set` removed, the set in
/// the order the path first enters it.
fn plan_for(scene: &Scene, cs: &CSpace, set: &[ObjIdx], max_clearance: f64) -> Result<Plan> {
    let target = scene.target();
    let mut removed = vec![false; cs.len()];
    for o in set {
        removed[o.index()] = true;
    }
    let reach = reachability(cs, &removed);
    let (route, clearance) = routed(cs, &removed, &reach, scene.home(), target, max_clearance)
        .ok_or_else(|| Error::Unroutable(scene.id(target).into()))?;
    let relocations = feasible_order(cs, &[], entry_order(cs, &route.points, set));
    Ok(Plan::new(
        PlannerKind::Exact,
        scene,
        relocations,
        route.points,
        clearance,
    ))
}

/// `preferred` (a removal set that frees the target with `base` gone, in the order the
/// route enters it) as an order in which each is reachable when its turn comes: at each turn the first of
/// those left that is reachable now. The entry order is such an order by the module doc's
/// argument wherever the router and reachability agree on the way in; where they do not
/// (a route that reaches a disc past a closed side's wall line, which reachability does not
/// count — found by the fuzzer with a gripper wider than half the table), this repairs it.
/// Some set member is always reachable: the breadth-first search built the set one
/// reachable disc at a time, and removing more never makes a disc unreachable.
pub(crate) fn feasible_order(cs: &CSpace, base: &[bool], preferred: Vec<ObjIdx>) -> Vec<ObjIdx> {
    let (mut order, _) = reachable_order(cs, base, &preferred);
    // (None is left for a set the search built; any would go last, as given.)
    order.extend(
        preferred
            .iter()
            .filter(|o| !order.contains(o))
            .copied()
            .collect::<Vec<_>>(),
    );
    order
}

/// Those of `preferred` that can be removed one at a time with `base` gone, each the first
/// of those left that is reachable at its turn, until none is; and the removed flags after
/// them (`base` with the order's discs set).
pub(crate) fn reachable_order(
    cs: &CSpace,
    base: &[bool],
    preferred: &[ObjIdx],
) -> (Vec<ObjIdx>, Vec<bool>) {
    let index = cs.index();
    let mut removed = removed_flags(base, cs.len());
    let mut left = preferred.to_vec();
    let mut order = Vec::with_capacity(left.len());
    while let Some(k) = left
        .iter()
        .position(|o| reachable_by_crops(cs, &index, &removed, *o, ORDER_CROP * cs.disc(*o).r))
    {
        let o = left.remove(k);
        removed[o.index()] = true;
        order.push(o);
    }
    (order, removed)
}

/// `base` (removed flags, possibly shorter: missing entries kept) as `n` flags.
fn removed_flags(base: &[bool], n: usize) -> Vec<bool> {
    (0..n)
        .map(|i| base.get(i).copied().unwrap_or(false))
        .collect()
}

/// Half-size of the first crop [`reachable_order`] decides a step on, in C-space radii.
const ORDER_CROP: f64 = 3.0;

/// `set` in the order `path` first enters each disc (by arc length; discs it never enters,
/// which a minimum set does not have, last by index).
fn entry_order(cs: &CSpace, path: &[Point2<f64>], set: &[ObjIdx]) -> Vec<ObjIdx> {
    let mut first: Vec<(f64, ObjIdx)> = set
        .iter()
        .map(|&o| {
            let d = cs.disc(o);
            let mut along = 0.0;
            for w in path.windows(2) {
                if let Some(t) = d.segment_entry(&w[0], &w[1]) {
                    return (along + t * (w[1] - w[0]).norm(), o);
                }
                along += (w[1] - w[0]).norm();
            }
            (f64::INFINITY, o)
        })
        .collect();
    first.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    first.into_iter().map(|(_, o)| o).collect()
}

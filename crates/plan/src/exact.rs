//! The exact planner: a minimum-cardinality set of obstacles whose removal lets the gripper
//! touch the target's C-space disc — Minimum Constraint Removal restricted to discs (Hauser
//! 2014) — decided with the exact reachability routine.
//!
//! **Why a search over removal sets is complete.** Take any path from an open side to the
//! target disc and order the discs it enters by first entry. Before entering the first, the
//! path runs in free space, so that disc is reachable with nothing removed; before entering
//! the `i`-th it runs only through free space and the discs before it, so that disc is
//! reachable once those are removed. Hence every removal set that frees the target can be
//! built one *reachable* disc at a time: a search over sets whose children of `S` are
//! `S ∪ {d}` for each disc `d` reachable with `S` removed (or for each of a superset of
//! those) meets every minimum set.
//!
//! **The search is A\*.** Each set `S` has a lower bound `h(S)` on the discs still to remove:
//! the cheapest walk to the target in the [`CrossingGraph`] (discs, free components and the
//! outside, joined wherever a path can pass; entering a kept disc costs 1), which never
//! exceeds the truth. Sets are popped by `|S| + h(S)`, ties to the larger set, then first
//! queued; the first popped set that frees the target is minimum, and the others of that size
//! are popped before any larger. A set with `h(S) > 0` cannot free the target, so only sets
//! with a zero bound pay the exact check — reachability on the smallest crop round the
//! target that proves it (`reachable_by_crops`). Children come from the graph's frontier (the
//! kept discs next to the zero-cost region), a superset of the reachable discs that costs a
//! graph walk instead of a reachability; one walk per expanded set gives the bounds of all
//! its children ([`CrossingGraph::expand`]). Where the free-space boundary is too near
//! tangency to build the graph, the search runs without a bound (breadth-first by size)
//! with exact reachability for children.
//!
//! **Which minimum set.** The minimum sets found at the optimal size — up to
//! [`MAX_CANDIDATES`], found within the [`MORE_CANDIDATE_SETS`] budget after the first
//! one, in the search's (deterministic) order — are made into plans: the
//! router's path from `home` to the target with the set removed (the largest clearance of
//! the ladder that admits one), the relocations in the order that path first enters them —
//! which is a valid order by the argument above, since a minimum set is minimal so every
//! such path crosses each of its discs. The plan whose predicted collisions are fewest wins,
//! then the shorter path. The search is exponential in the optimum in the worst case
//! (MCR is NP-hard): it gives up past a budget ([`MAX_WORK`], [`MAX_SETS`]); the book's
//! Performance chapter gives measured times.

use crate::error::{Error, Result};
use crate::plan::{reachable_now, Plan, PlanOptions};
use crate::{Motion, Planner, PlannerKind};
use declutter_geom::internals::{route_with_clearance, CrossingGraph, DiscIndex};
use declutter_geom::{reachability, CSpace, ObjIdx, Removed, Scene};
use nalgebra::Point2;
use std::collections::{BTreeSet, BinaryHeap};

/// Minimum sets made into plans to choose among (the first found, in search order).
pub const MAX_CANDIDATES: usize = 16;

/// Budget (sets × discs) for the sets queued after the first minimum one is found,
/// looking for more to choose among: the count is exact either way; this bounds the search
/// for alternatives. 500 sets at N = 100, 1,666 at N = 30.
pub const MORE_CANDIDATE_SETS: usize = 50_000;

/// The search's budget in work: removal sets queued times discs in the scene (each set
/// popped costs a walk of the crossing graph, linear in the discs, and at most one crop
/// reachability). Past it — or past [`MAX_SETS`] — the search gives up with
/// [`Error::SearchLimit`] rather than return a set it cannot prove minimum: 2·10⁵ sets at
/// N = 1000 (0.3–1 s), 2·10⁴ at N = 10⁴ (0.1 s), so a huge scene fails in about a second
/// instead of hanging.
pub const MAX_WORK: usize = 200_000_000;

/// The search's budget in memory: removal sets queued (each kept twice, as the set seen
/// and in the queue: about 200 bytes a set, so about 100 MB at the limit).
pub const MAX_SETS: usize = 500_000;

/// The exact minimum-relocation planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Exact;

/// Minimum removal sets of `cs` freeing `target` (up to `limit` of them, all of the same,
/// minimum size, found within the [`MORE_CANDIDATE_SETS`] budget after the first), or an
/// error when none exists or the search is too large.
///
/// # Errors
/// [`Error::NoFrontier`] when no set frees the target; [`Error::SearchLimit`] past the
/// [`MAX_WORK`] or [`MAX_SETS`] budgets.
pub fn minimum_sets(cs: &CSpace, target: ObjIdx, limit: usize) -> Result<Vec<Vec<ObjIdx>>> {
    minimum_sets_after(cs, target, &Removed::NONE, limit)
}

/// [`minimum_sets`] of the discs to remove besides those flagged in `base` (already gone;
/// may be shorter than the disc list): the fewest more that free the target.
///
/// # Errors
/// As [`minimum_sets`].
pub(crate) fn minimum_sets_after(
    cs: &CSpace,
    target: ObjIdx,
    base: &Removed,
    limit: usize,
) -> Result<Vec<Vec<ObjIdx>>> {
    SetSearch::new(cs, target, base, CrossingGraph::new(cs, base)).solve(limit)
}

/// A removal set in the search's queue: popped by lowest `f` = size + lower bound, then
/// largest set (nearest a goal), then first pushed.
#[derive(Debug, PartialEq, Eq)]
struct Entry {
    f: u32,
    bound: u32,
    seq: u64,
    set: Vec<u32>,
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        // `BinaryHeap` pops the greatest: lowest f, then longest set, then earliest.
        (other.f, self.set.len(), other.seq).cmp(&(self.f, other.set.len(), self.seq))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The A* search over removal sets (see the module doc): its state and named stages.
struct SetSearch<'a> {
    cs: &'a CSpace,
    index: DiscIndex<'a>,
    target: ObjIdx,
    base: &'a Removed,
    /// The lower bound's graph; `None` on a boundary too near tangency to build it, where
    /// the search runs without a bound (breadth-first) and expands with exact reachability.
    graph: Option<CrossingGraph>,
    queue: BinaryHeap<Entry>,
    seen: BTreeSet<Vec<u32>>,
    pushed: u64,
}

impl<'a> SetSearch<'a> {
    fn new(
        cs: &'a CSpace,
        target: ObjIdx,
        base: &'a Removed,
        graph: Option<CrossingGraph>,
    ) -> SetSearch<'a> {
        SetSearch {
            cs,
            index: cs.index(),
            target,
            base,
            graph,
            queue: BinaryHeap::new(),
            seen: BTreeSet::new(),
            pushed: 0,
        }
    }

    /// `base` and `set`.
    fn removed(&self, set: &[u32]) -> Removed {
        let mut r = self.base.clone();
        r.extend(set.iter().map(|&i| ObjIdx(i)));
        r
    }

    /// Whether removing `set` lets the gripper touch the target (exact; on crops first).
    fn frees(&self, set: &[u32]) -> bool {
        reachable_now(self.cs, &self.index, &self.removed(set), self.target)
    }

    /// Queue `set` with its lower bound (`None`: it cannot free the target; dropped) unless
    /// it was queued before; an error past the [`MAX_WORK`] or [`MAX_SETS`] budget.
    fn push(&mut self, set: Vec<u32>, bound: Option<u32>) -> Result<()> {
        if !self.seen.insert(set.clone()) {
            return Ok(());
        }
        if self.seen.len() > MAX_SETS
            || self.seen.len().saturating_mul(self.cs.len().max(1)) > MAX_WORK
        {
            return Err(Error::SearchLimit {
                planner: "exact",
                steps: self.seen.len(),
            });
        }
        if let Some(bound) = bound {
            self.pushed += 1;
            self.queue.push(Entry {
                f: set.len() as u32 + bound,
                bound,
                seq: self.pushed,
                set,
            });
        }
        Ok(())
    }

    /// The lower bound with `set` removed (0 without a graph; `None`: no removal frees the
    /// target).
    fn bound(&self, set: &[u32]) -> Option<u32> {
        self.graph
            .as_ref()
            .map_or(Some(0), |g| g.lower_bound(&self.removed(set), self.target))
    }

    /// The discs that may be removed next after `set`, each with the lower bound once it
    /// is: every disc reachable with `set` gone (the crossing graph's frontier, a superset,
    /// where there is a graph; bound 0 without one), but the target.
    fn children(&self, set: &[u32]) -> Vec<(ObjIdx, Option<u32>)> {
        let removed = self.removed(set);
        let next = match &self.graph {
            Some(g) => g.expand(&removed, self.target).children,
            None => reachability(self.cs, &removed)
                .reachable()
                .into_iter()
                .map(|d| (d, Some(0)))
                .collect(),
        };
        next.into_iter()
            .filter(|&(d, _)| d != self.target)
            .collect()
    }

    /// The minimum sets (up to `limit`): none needed if the target is reachable as it is,
    /// else the search from the empty set.
    fn solve(mut self, limit: usize) -> Result<Vec<Vec<ObjIdx>>> {
        if self.frees(&[]) {
            return Ok(vec![Vec::new()]);
        }
        let bound = self.bound(&[]);
        self.push(Vec::new(), bound)?;
        self.run(limit)
    }

    /// Pop sets in order until the minimum ones are found: a popped set whose bound is 0
    /// is checked and kept if it frees the target (the first fixes the optimum), else its
    /// children are queued. Stops at `limit` sets, at the first set above the optimum, or
    /// past the [`MORE_CANDIDATE_SETS`] budget after the first.
    fn run(&mut self, limit: usize) -> Result<Vec<Vec<ObjIdx>>> {
        let mut found: Vec<Vec<ObjIdx>> = Vec::new();
        let mut pushed_at_first = 0u64;
        while let Some(e) = self.queue.pop() {
            let optimum = found.first().map(|s| s.len() as u32);
            if optimum.is_some_and(|k| e.f > k) {
                break;
            }
            if optimum.is_some()
                && (self.pushed - pushed_at_first).saturating_mul(self.cs.len().max(1) as u64)
                    > MORE_CANDIDATE_SETS as u64
            {
                break;
            }
            if e.bound == 0 && self.frees(&e.set) {
                if found.is_empty() {
                    pushed_at_first = self.pushed;
                }
                found.push(e.set.iter().map(|&i| ObjIdx(i)).collect());
                if found.len() >= limit {
                    break;
                }
                continue;
            }
            for (d, bound) in self.children(&e.set) {
                let mut set = e.set.clone();
                if let Err(at) = set.binary_search(&d.0) {
                    set.insert(at, d.0);
                    self.push(set, bound)?;
                }
            }
        }
        if found.is_empty() {
            Err(Error::NoFrontier)
        } else {
            Ok(found)
        }
    }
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
        crate::plan::ensure_freeable(scene)?;
        let cs = CSpace::new(scene);
        let target = scene.target();
        let sets = minimum_sets(&cs, target, MAX_CANDIDATES)?;
        // Among minimum sets, the one whose (routed) execution is predicted to touch the
        // fewest kept objects, then the shortest: the prediction is part of this planner's
        // choice, so of its planning time.
        let mut best: Option<(usize, Plan)> = None;
        for set in sets {
            let plan = plan_for(scene, &cs, &set, opts.clearance)?;
            let touched = plan.predict(scene, Motion::Routed).len();
            let better = best
                .as_ref()
                .is_none_or(|(t, b)| (touched, plan.path_length) < (*t, b.path_length));
            if better {
                best = Some((touched, plan));
            }
        }
        best.map(|(_, p)| p).ok_or(Error::NoFrontier)
    }
}

/// The plan relocating `set`: the routed path to the target with `set` removed, the set in
/// the order the path first enters it.
fn plan_for(scene: &Scene, cs: &CSpace, set: &[ObjIdx], max_clearance: f64) -> Result<Plan> {
    let target = scene.target();
    let removed: Removed = set.iter().copied().collect();
    let reach = reachability(cs, &removed);
    let (route, clearance) = route_with_clearance(
        cs,
        &removed,
        &reach,
        scene.home(),
        target,
        max_clearance,
        None,
    )
    .ok_or_else(|| Error::Unroutable(scene.id(target).into()))?;
    let relocations = feasible_order(cs, &Removed::NONE, entry_order(cs, &route.points, set));
    Ok(Plan::new(
        PlannerKind::Exact,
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
/// For a minimum set the order is always complete: every path through it enters each of
/// its discs (fewer would free the target), so ordering by entry along any path gives an
/// order in which each is reachable at its turn, and removing more never makes a disc
/// unreachable.
pub(crate) fn feasible_order(cs: &CSpace, base: &Removed, preferred: Vec<ObjIdx>) -> Vec<ObjIdx> {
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
/// of those left that is reachable at its turn, until none is; and the removed set after
/// them (`base` and the order's discs).
pub(crate) fn reachable_order(
    cs: &CSpace,
    base: &Removed,
    preferred: &[ObjIdx],
) -> (Vec<ObjIdx>, Removed) {
    let index = cs.index();
    let mut removed = base.clone();
    let mut left = preferred.to_vec();
    let mut order = Vec::with_capacity(left.len());
    while let Some(k) = left
        .iter()
        .position(|&o| reachable_now(cs, &index, &removed, o))
    {
        let o = left.remove(k);
        removed.insert(o);
        order.push(o);
    }
    (order, removed)
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use declutter_geom::{generate, GenParams, Preset};

    /// The search without the bound (breadth-first by size, children by exact
    /// reachability): the path taken where the crossing graph cannot be built.
    fn unbounded(cs: &CSpace, target: ObjIdx, limit: usize) -> Result<Vec<Vec<ObjIdx>>> {
        SetSearch::new(cs, target, &Removed::NONE, None).solve(limit)
    }

    #[test]
    fn the_bounded_search_finds_the_optimum_of_the_unbounded_one_beyond_brute_force_sizes() {
        let mut above_two = 0;
        for seed in 0..40u64 {
            let (preset, n) =
                [(Preset::Ring, 30), (Preset::Paper, 30), (Preset::Ring, 60)][seed as usize % 3];
            let scene = Scene::new(generate(&GenParams::new(preset, seed, n)).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let target = scene.target();
            let fast = minimum_sets(&cs, target, 4).unwrap();
            let slow = unbounded(&cs, target, 4).unwrap();
            assert_eq!(fast[0].len(), slow[0].len(), "{preset} seed {seed} N {n}");
            for set in &fast {
                assert_eq!(set.len(), fast[0].len());
                let removed: Removed = set.iter().copied().collect();
                assert!(reachability(&cs, &removed).is_reachable(target));
            }
            above_two += usize::from(fast[0].len() > 2);
        }
        assert!(
            above_two >= 10,
            "{above_two} scenes need more than two: too easy"
        );
    }
}

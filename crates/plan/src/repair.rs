//! Repair of a MINREARRANGE chain that does not free the target (beyond the paper).
//!
//! Delaunay adjacency does not promise that removing one obstacle exposes the next: on
//! 7 % of the paper-preset scenes at N = 9 (46 % at N = 30) removing the whole chain does
//! not free the target. The chain is replayed a step at a time ([`Replay`]); where a step
//! is blocked — its object not reachable with the ones before it gone — the disc that
//! blocks it is relocated first: of the discs the straight way from the hole to it
//! crosses, then those overlapping it (nearest the hole first), the first that is reachable
//! now and whose removal exposes the blocked object through the hole (each a proof on a
//! small crop). Where none does, a new min-hop chain is planned from there — the frontier of
//! the current state (one whole-table reachability, walked over the loops the gripper
//! enters only, which also seeds the new chain), the
//! relocated discs costing no hop and the disc the walk got stuck at barred — up to
//! [`MAX_REPLANS`] times. So a repair costs a few small reachabilities per blocked step
//! and, rarely, a replan or two, whatever the scene's size; every relocation it adds is
//! reachable at its turn. It is not minimum (the first blocker that works, not the fewest
//! overall). Where the replans do not free the target either, [`ChainRepair::run`] says so
//! and the planner falls back to the exact search from the chain's reachable prefix
//! (`min_rearrange.rs`).

use crate::min_rearrange::min_hop_path_through;
use crate::replay::{Replay, Seed};
use declutter_geom::internals::reachability_with_touches;
use declutter_geom::{CSpace, DelaunayGraph, ObjIdx, Removed};
use nalgebra::Point2;

/// The most blockers tried to unblock one step (each a small crop reachability or two).
const MAX_BLOCKERS: usize = 8;

/// The most times a stuck repair plans a new chain from where it is stuck (each a
/// whole-table reachability). Three were too few on a ring of 10⁶ (`gen --preset ring
/// --seed 1 --obstacles 1000000 --table auto`: the repair failed, the fallback search gave
/// up, and the plan was not executable); with eight it is replanned, 557 relocations in
/// 7.0 s. No plan of the measured smaller scenes changed.
const MAX_REPLANS: usize = 8;

/// What the replay of a chain found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Walked {
    /// Every step and then the target were reachable: the chain frees the target as it is.
    Frees,
    /// Blocked steps were unblocked: the relocations in order, the chain's and the added.
    Unblocked(Vec<ObjIdx>),
    /// A step no blocker unblocked, and a chain planned anew from there (the relocations so
    /// far kept) freed the target: the relocations in order.
    Replanned(Vec<ObjIdx>),
    /// Neither unblocking nor [`MAX_REPLANS`] new chains freed the target.
    Stuck,
}

/// The replay of one chain with the blockers it adds.
pub(crate) struct ChainRepair<'a> {
    replay: Replay<'a>,
    /// The Delaunay graph the chain was found in, and its points (the centres).
    graph: &'a DelaunayGraph,
    points: &'a [Point2<f64>],
    target: ObjIdx,
    /// The relocations so far, in order: the chain's and the blockers added.
    order: Vec<ObjIdx>,
}

impl<'a> ChainRepair<'a> {
    /// A repair of a chain in `cs`, found in `graph` over `points`, whose replay starts at `seed`: a free point beside the chain's first
    /// disc that the whole-table reachability found reachable (`None`: the first step is
    /// decided on crops).
    pub(crate) fn new(
        cs: &'a CSpace,
        graph: &'a DelaunayGraph,
        points: &'a [Point2<f64>],
        seed: Option<Point2<f64>>,
    ) -> Self {
        ChainRepair {
            replay: Replay::seeded(cs, seed.map(Seed::at)),
            graph,
            points,
            target: cs.target(),
            order: Vec::new(),
        }
    }

    /// Replay `chain` (outermost first), then the target, unblocking each blocked step;
    /// where a step stays blocked, plan a new chain from there (up to [`MAX_REPLANS`]
    /// times): the min-hop chain to the frontier of the current state, the relocated discs
    /// costing no hop and the discs a walk got stuck at barred, seeded where the
    /// whole-table reachability touches its first disc.
    pub(crate) fn run(mut self, chain: &[ObjIdx]) -> Walked {
        let Err(mut stuck_at) = self.walk(chain) else {
            // Nothing added: the walk pushed the chain as it was.
            return if self.order == chain {
                Walked::Frees
            } else {
                Walked::Unblocked(self.order)
            };
        };
        let mut barred = vec![false; self.points.len()];
        for _ in 0..MAX_REPLANS {
            barred[stuck_at.index()] = true;
            let Some(next) = self.replan(&barred) else {
                return Walked::Stuck;
            };
            match self.walk(&next) {
                Ok(()) => return Walked::Replanned(self.order),
                Err(d) => stuck_at = d,
            }
        }
        Walked::Stuck
    }

    /// The min-hop chain (outermost first, relocated discs left out) from the target to the
    /// frontier of the current state, relocated discs costing no hop and the `barred` ones
    /// impassable, with the seed moved to where the whole-table reachability touches its
    /// first disc (or the target, when it is reachable already: the chain is empty). `None`
    /// when no chain or seed is found.
    fn replan(&mut self, barred: &[bool]) -> Option<Vec<ObjIdx>> {
        let (reach, touches) =
            reachability_with_touches(self.replay.cspace(), self.replay.removed(), None);
        if reach.is_reachable(self.target) {
            if let Some(seed) = touches[self.target.index()] {
                self.replay.reseed(Seed::at(seed));
            }
            return Some(Vec::new());
        }
        let removed = self.replay.removed();
        let hop = |k: usize| match (removed.contains_index(k), barred[k]) {
            (true, _) => Some(0),
            (false, true) => None,
            (false, false) => Some(1),
        };
        let (next, _, _) =
            min_hop_path_through(self.graph, self.points, self.target, reach.flags(), &hop)?;
        let next: Vec<ObjIdx> = next[1..]
            .iter()
            .rev()
            .copied()
            .filter(|&o| !self.replay.is_removed(o))
            .collect();
        let seed = touches[next.first()?.index()]?;
        self.replay.reseed(Seed::at(seed));
        Some(next)
    }

    /// Replay `chain`, then the target, unblocking each blocked step: `Ok` when the target
    /// was reached, else the step no blocker unblocks.
    fn walk(&mut self, chain: &[ObjIdx]) -> Result<(), ObjIdx> {
        let target = self.target;
        for &d in chain.iter().chain([&target]) {
            if self.replay.is_removed(d) {
                continue; // removed earlier to unblock a step
            }
            if !self.replay.reachable(d) && !self.unblock(d) {
                return Err(d);
            }
            if d != target {
                self.replay.remove(d);
                self.order.push(d);
            }
        }
        Ok(())
    }

    /// Relocate the first blocker of `d` (see [`ChainRepair::blockers`]) that is reachable
    /// now and whose removal exposes `d` through its hole; the seed moves to `d`. Whether
    /// one did.
    fn unblock(&mut self, d: ObjIdx) -> bool {
        let Some(seed) = self.replay.seed() else {
            return false;
        };
        for e in self.blockers(d, seed.at) {
            let Some(at_e) = self.replay.touch(e) else {
                continue;
            };
            self.replay.remove(e);
            self.replay.reseed(at_e);
            if let Some(at_d) = self.replay.touch(d) {
                self.replay.reseed(at_d);
                self.order.push(e);
                return true;
            }
            self.replay.restore(e);
            self.replay.reseed(seed);
        }
        false
    }

    /// The discs that may block `d` from the hole at `seed`: those the straight way from the
    /// seed to `d`'s centre crosses, in order, then those overlapping `d`, nearest the seed
    /// first; kept, not the target; at most [`MAX_BLOCKERS`].
    fn blockers(&self, d: ObjIdx, seed: Point2<f64>) -> Vec<ObjIdx> {
        let cs = self.replay.cspace();
        let index = self.replay.index();
        let gone = |e: ObjIdx| e == self.target || e == d || self.replay.is_removed(e);
        let mut blockers: Vec<ObjIdx> = index
            .segment_hits(&seed, &cs.disc(d).c, &Removed::NONE)
            .into_iter()
            .map(|(_, e)| e)
            .filter(|&e| !gone(e))
            .collect();
        let mut around: Vec<ObjIdx> = index.overlapping(d);
        around.retain(|&e| !gone(e) && !blockers.contains(&e));
        around.sort_by(|&a, &b| {
            let da = (cs.disc(a).c - seed).norm();
            let db = (cs.disc(b).c - seed).norm();
            da.total_cmp(&db).then(a.cmp(&b))
        });
        blockers.extend(around);
        blockers.truncate(MAX_BLOCKERS);
        blockers
    }
}

#[cfg(test)]
mod tests {
    use crate::{MinRearrange, Planner, Repair};
    use declutter_geom::{generate, reachability, CSpace, GenParams, Preset, Removed, Scene};

    /// Every relocation of a repaired plan is reachable at its turn and the target at the
    /// end, by whole-table reachability (the slow, obviously right replay).
    #[test]
    fn repaired_chains_are_executable_by_a_whole_table_replay() {
        let mut repaired = [0usize; 2];
        for seed in 0..60u64 {
            let (preset, n) =
                [(Preset::Paper, 9), (Preset::Paper, 30), (Preset::Ring, 200)][seed as usize % 3];
            let p = match preset {
                Preset::Ring => GenParams::ring_scaled(seed, n),
                _ => GenParams::new(preset, seed, n),
            };
            let scene = Scene::new(generate(&p).unwrap()).unwrap();
            let plan = MinRearrange::default().plan(&scene).unwrap();
            let cs = CSpace::new(&scene);
            let mut removed = Removed::with_capacity(cs.len());
            for &o in &plan.relocations {
                assert!(
                    reachability(&cs, &removed).is_reachable(o),
                    "{preset} N = {n} seed {seed}: {} not reachable at its turn ({:?})",
                    scene.id(o),
                    plan.repair
                );
                removed.insert(o);
            }
            assert!(
                reachability(&cs, &removed).is_reachable(scene.target()),
                "{preset} N = {n} seed {seed}: target not freed ({:?})",
                plan.repair
            );
            match plan.repair {
                Repair::Unblocked { added } => {
                    assert!(added > 0);
                    repaired[0] += 1;
                }
                Repair::Searched | Repair::Replanned => repaired[1] += 1,
                Repair::None => {}
                Repair::Failed => panic!("seed {seed}: no repair"),
            }
        }
        assert!(
            repaired[0] >= 10 && repaired[1] >= 2,
            "only {repaired:?} repairs (unblocked, replanned or searched): the test checks little"
        );
    }
}

//! A lower bound on the relocations that free a disc, for pruning a search over removal sets.
//!
//! The *crossing graph* of a C-space has a node per disc, per free-space component and one
//! for the outside (beyond the open sides). Its edges are every way a gripper path can pass
//! from one region to another once discs are removed: outside ↔ a component with a piece on
//! an open side; outside ↔ a disc that reaches past an open side's line; component ↔ a
//! disc with an arc on one of its loops; disc ↔ disc when the two overlap. A path from an
//! open side to disc `t` through the free space and the removed discs passes only along
//! these edges, so the discs it enters, read as a walk in the graph, cost at least the
//! graph's cheapest walk from the outside to `t` where entering a kept disc costs 1 and
//! everything else 0. That cost is therefore a lower bound on the discs still to remove
//! ([`CrossingGraph::lower_bound`]): exact search over removal sets is A* with it, and a
//! set whose bound is positive does not free `t` (no reachability needed to say so). The
//! kept discs next to the zero-cost region ([`CrossingGraph::frontier`]) are a superset of
//! the reachable ones.
//!
//! Every adjacency is over-approximated, never missed: the components are those of the
//! discs shrunk by [`crate::tol::TANGENCY_SHRINK_REL`] (so two components that meet at a tangency, which
//! [`super::reachability`] may join, are one here), discs count as overlapping within
//! [`TOUCH`], and any disc reaching past an open side's line counts as touching the
//! outside. A bound from a graph with extra edges is only lower. Where the shrunk discs
//! still give an inconsistent boundary, no graph is built ([`CrossingGraph::new`] returns
//! `None`) and the caller searches without a bound.

use super::PieceGeom;
use super::{shrunk_for_tangency, FreeBoundary};
use crate::cspace::{CSpace, Disc};
use crate::csr::Csr;
use crate::removed::Removed;
use crate::scene::Side;
use crate::tol::TOUCH;
use crate::ObjIdx;
use std::collections::VecDeque;

/// What [`CrossingGraph::expand`] finds for a removal set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Expansion {
    /// The lower bound with the set removed (`None`: no walk reaches the target at all).
    pub bound: Option<u32>,
    /// The frontier discs, each with the lower bound once it is removed as well.
    pub children: Vec<(ObjIdx, Option<u32>)>,
}

/// A node no walk reaches, in the search's distance table (never returned: [`walk`] makes it
/// `None`).
const NO_WALK: u32 = u32::MAX;

/// A distance of the search's table as an answer.
fn walk(d: u32) -> Option<u32> {
    (d != NO_WALK).then_some(d)
}

/// The crossing graph of a C-space (see the module doc).
#[derive(Debug, Clone)]
pub struct CrossingGraph {
    /// Discs (nodes `0..discs`); components follow, then the outside.
    discs: usize,
    adj: Csr<u32>,
}

impl CrossingGraph {
    /// The crossing graph of `cs` with the discs in `base` gone for good (they are part
    /// of the free space and have no node of their own). `None` where the free-space boundary comes out inconsistent
    /// even on shrunk discs (circles within rounding of tangency on both scales).
    pub fn new(cs: &CSpace, base: &Removed) -> Option<CrossingGraph> {
        let fb = FreeBoundary::new(&shrunk_for_tangency(cs), base);
        if !fb.has_one_outer_loop_per_component() {
            return None;
        }
        let n = cs.len();
        let outside = (n + fb.ncomp) as u32;
        let gone = |i: usize| base.contains_index(i);
        let mut edges: Vec<(u32, u32)> = Vec::new();
        let mut link = |a: u32, b: u32| {
            edges.push((a, b));
            edges.push((b, a));
        };
        for (l, lp) in fb.loops.iter().enumerate() {
            let comp = (n as u32) + fb.component[l];
            for &k in lp {
                match fb.pieces[k as usize].geom {
                    PieceGeom::Arc { disc, .. } => link(comp, disc),
                    PieceGeom::Side { side, .. } if cs.is_open(side) => link(comp, outside),
                    PieceGeom::Side { .. } => {}
                }
            }
        }
        for (i, d) in cs.discs().iter().enumerate() {
            if !gone(i)
                && Side::ALL
                    .iter()
                    .any(|&s| cs.is_open(s) && past_line(cs, d, s))
            {
                link(i as u32, outside);
            }
        }
        cs.index().for_each_overlapping_pair(TOUCH, |i, j| {
            if !gone(i) && !gone(j) {
                link(i as u32, j as u32);
            }
        });
        edges.sort_unstable();
        edges.dedup();
        let adj = Csr::new(outside as usize + 1, &edges);
        Some(CrossingGraph { discs: n, adj })
    }

    /// The outside's node.
    fn outside(&self) -> usize {
        self.adj.buckets() - 1
    }

    /// The cost of entering node `v` with the discs flagged in `removed` gone: 1 for a kept
    /// disc, 0 for a removed one, a component or the outside.
    fn cost(&self, removed: &Removed, v: usize) -> u32 {
        u32::from(v < self.discs && !removed.contains_index(v))
    }

    /// A lower bound on how many more discs must be removed, besides those flagged in
    /// `removed`, before the gripper can touch disc `target` from an open side (0 does not
    /// promise it can; a positive bound proves it cannot yet). `None` if the graph has no
    /// walk to it at all (no removal frees it).
    pub fn lower_bound(&self, removed: &Removed, target: ObjIdx) -> Option<u32> {
        walk(self.costs_from(removed, target)[self.outside()])
    }

    /// The lower bound with `removed` gone and the [`CrossingGraph::frontier`] with each
    /// disc's lower bound once it is removed too — what a search expanding the removal set
    /// needs, for the price of one walk of the graph. Removing disc `d` only cheapens
    /// walks through `d`; a frontier disc costs 1 to reach, so the cheapest walk through
    /// it with it removed costs its cost to the target less one, and the new bound is the
    /// smaller of that and the old. Equal to [`CrossingGraph::lower_bound`] of each child
    /// (tested).
    pub fn expand(&self, removed: &Removed, target: ObjIdx) -> Expansion {
        let to_target = self.costs_from(removed, target);
        let bound = walk(to_target[self.outside()]);
        let children = self
            .frontier(removed)
            .into_iter()
            .map(|d| {
                let through = walk(to_target[d.index()]).map(|c| c.saturating_sub(1));
                let child = match (bound, through) {
                    _ if d == target => Some(0),
                    (Some(b), Some(t)) => Some(b.min(t)),
                    (b, t) => b.or(t),
                };
                (d, child)
            })
            .collect();
        Expansion { bound, children }
    }

    /// Each node's cheapest walk to `target`, counting the kept discs entered on the way
    /// (the node itself included when it is one, the target not), by a 0-1 breadth-first
    /// search from the target; [`NO_WALK`] where there is none.
    fn costs_from(&self, removed: &Removed, target: ObjIdx) -> Vec<u32> {
        let t = target.index();
        let mut dist = vec![NO_WALK; self.adj.buckets()];
        let mut queue = VecDeque::new();
        dist[t] = 0;
        queue.push_back(t);
        while let Some(u) = queue.pop_front() {
            for &v in self.adj.bucket(u) {
                let v = v as usize;
                let w = if v == t { 0 } else { self.cost(removed, v) };
                let nd = dist[u] + w;
                if nd < dist[v] {
                    dist[v] = nd;
                    if w == 0 {
                        queue.push_front(v);
                    } else {
                        queue.push_back(v);
                    }
                }
            }
        }
        dist
    }

    /// The kept discs (not flagged in `removed`) adjacent to the region reachable at no
    /// cost — the outside, the components and the removed discs joined to it — in index
    /// order: a superset of the discs [`super::reachability`] calls reachable.
    pub fn frontier(&self, removed: &Removed) -> Vec<ObjIdx> {
        let mut seen = vec![false; self.adj.buckets()];
        let mut stack = vec![self.outside()];
        seen[self.outside()] = true;
        let mut out = Vec::new();
        while let Some(u) = stack.pop() {
            for &v in self.adj.bucket(u) {
                let v = v as usize;
                if !seen[v] {
                    seen[v] = true;
                    if self.cost(removed, v) == 0 {
                        stack.push(v);
                    } else {
                        out.push(ObjIdx(v as u32));
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// Check the graph's invariants and panic, naming the first one broken: every edge has
    /// its reverse, no node is its own neighbour, discs are joined only to discs,
    /// components and the outside, and components only to discs and the outside.
    pub fn sanity_check(&self) {
        let n = self.adj.buckets();
        for u in 0..n {
            for &v in self.adj.bucket(u) {
                let v = v as usize;
                assert!(v != u, "node {u} is its own neighbour");
                assert!(
                    self.adj.bucket(v).contains(&(u as u32)),
                    "edge {u} → {v} has no reverse"
                );
                let component = |x: usize| x >= self.discs && x < self.outside();
                assert!(
                    !(component(u) && component(v)),
                    "components {u} and {v} are joined directly"
                );
            }
        }
    }
}

/// Whether `d` reaches past (or within [`TOUCH`] of) the line of `side`.
fn past_line(cs: &CSpace, d: &Disc, side: Side) -> bool {
    cs.bounds().inside_distance(side, &d.c) - d.r < TOUCH
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reach::reachability;
    use crate::{generate, GenParams, Scene};

    /// The fewest discs besides `removed` whose removal makes `target` reachable, by trying
    /// every subset of the kept discs in increasing size (small scenes only).
    fn brute_minimum(cs: &CSpace, removed: &Removed, target: ObjIdx) -> u32 {
        let kept: Vec<usize> = (0..cs.len())
            .filter(|&i| i != target.index() && !removed.contains_index(i))
            .collect();
        let mut best = u32::MAX;
        for mask in 0u32..(1 << kept.len()) {
            let k = mask.count_ones();
            if k >= best {
                continue;
            }
            let mut r = removed.clone();
            for (b, &i) in kept.iter().enumerate() {
                if mask & (1 << b) != 0 {
                    r.insert(ObjIdx(i as u32));
                }
            }
            if reachability(cs, &r).is_reachable(target) {
                best = k;
            }
        }
        best
    }

    #[test]
    fn the_bound_never_exceeds_the_brute_force_minimum_and_the_frontier_covers_reachability() {
        let (mut tight, mut positive, mut cases) = (0, 0, 0);
        for seed in 0..60u64 {
            let n = 5 + (seed as usize % 8);
            let p = if seed % 2 == 0 {
                GenParams::paper(seed, n)
            } else {
                GenParams::ring_scaled(seed, n)
            };
            let scene = Scene::new(generate(&p).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let target = scene.target();
            let graph =
                CrossingGraph::new(&cs, &Removed::NONE).expect("generated scenes are not tangent");
            graph.sanity_check();
            for step in [0usize, 3, 4] {
                let removed: Removed = (0..cs.len() as u32)
                    .map(ObjIdx)
                    .filter(|&k| step > 0 && k.index() % step == 1 && k != target)
                    .collect();
                let truth = brute_minimum(&cs, &removed, target);
                let bound = graph
                    .lower_bound(&removed, target)
                    .expect("a generated scene's target can be freed");
                assert!(bound <= truth, "seed {seed} step {step}: {bound} > {truth}");
                tight += usize::from(bound == truth && truth > 0);
                positive += usize::from(bound > 0);
                let frontier = graph.frontier(&removed);
                let expansion = graph.expand(&removed, target);
                assert_eq!(expansion.bound, Some(bound));
                for &(d, child) in &expansion.children {
                    let r = removed.clone().with(d);
                    assert_eq!(
                        child,
                        graph.lower_bound(&r, target),
                        "seed {seed} child {d:?}"
                    );
                }
                for d in reachability(&cs, &removed).reachable() {
                    assert!(frontier.contains(&d), "seed {seed}: reachable {d:?} missed");
                }
                cases += 1;
            }
        }
        assert!(
            positive > cases / 3 && tight > positive * 3 / 4,
            "{cases} cases, {positive} positive bounds, {tight} of them tight: the test checks little"
        );
    }

    #[test]
    fn the_graph_of_base_removals_is_the_graph_with_them_removed() {
        for seed in 0..20u64 {
            let scene = Scene::new(generate(&GenParams::paper(seed, 12)).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let target = scene.target();
            let base: Removed = (0..cs.len() as u32)
                .map(ObjIdx)
                .filter(|&k| k.index() % 5 == 2 && k != target)
                .collect();
            let whole = CrossingGraph::new(&cs, &Removed::NONE).unwrap();
            let after = CrossingGraph::new(&cs, &base).unwrap();
            after.sanity_check();
            let truth = brute_minimum(&cs, &base, target);
            let (b_after, b_whole) = (
                after.lower_bound(&base, target).unwrap(),
                whole.lower_bound(&base, target).unwrap(),
            );
            assert!(b_after <= truth && b_whole <= truth);
            // Built without the base discs, the graph knows more and is at least as tight.
            assert!(b_after >= b_whole, "seed {seed}: {b_after} < {b_whole}");
        }
    }
}

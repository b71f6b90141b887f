//! MINREARRANGE (Algorithms 1 and 2 of the paper), in `O(N log N)`.
//!
//! The frontier `T` is the set of obstacles reachable with nothing removed (exact
//! reachability). `G` is the Delaunay graph of all centroids, the dual of their Voronoi
//! diagram. `P*` minimises `(hops, Euclidean length of the centroid polyline)`
//! lexicographically over every `t ∈ T` and every path target → t in `G`. Where the paper
//! runs one BFS per `t` (`O(N³)` overall), one search from the target on the lexicographic
//! cost stops at the first frontier vertex it settles, which is the optimum over all of
//! `T` at once: breadth first, each layer's lengths settled from the layer before
//! ([`min_hop_path`], Dijkstra's answer bit for bit without its heap). Among equal-hop
//! paths it finds the shortest, not just whichever a BFS happens to return, so its `P*` is
//! never longer than the paper's.
//!
//! **Repair (beyond the paper).** Delaunay adjacency does not promise that removing one
//! obstacle exposes the next: on some scenes removing the whole chain does not free the
//! target (the book's Performance chapter counts how often, per preset and size). There
//! (unless [`MinRearrange::repair`] is off, [`MinRearrange::PAPER`]) the chain is walked
//! step by step (`repair.rs`): a step that is not reachable gets a blocker relocated first
//! that is reachable and exposes it, or else a new min-hop chain from where the walk got
//! stuck; only if both fail, the chain's obstacles in order and then the fewest more that
//! free the target (the exact planner's search from that state, or past its budget a greedy
//! set, `greedy.rs`: executable, not minimum), along a path of the paper's form (the
//! router's leg to the first, then the centroids in order).

use crate::error::{Error, Result};
use crate::exact::{feasible_order, minimum_sets_after, reachable_order};
use crate::greedy::greedy_set_after;
use crate::plan::{Plan, PlanOptions, Repair};
use crate::repair::{ChainRepair, Walked};
use crate::{Planner, PlannerKind};
use declutter_geom::internals::{reachability_with_touches, route_with_clearance};
use declutter_geom::{reachability, CSpace, DelaunayGraph, ObjIdx, Reachability, Removed, Scene};
use nalgebra::Point2;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The minimum-relocation planner of the paper.
#[derive(Debug, Clone, Copy)]
pub struct MinRearrange {
    /// Make a chain that does not free the target executable (see the module doc); the
    /// default. Off, the plan is the paper's Algorithm 1 exactly, feasible or not.
    pub repair: bool,
}

impl MinRearrange {
    /// The paper's Algorithm 1 as written: no repair.
    pub const PAPER: MinRearrange = MinRearrange { repair: false };
}

impl Default for MinRearrange {
    fn default() -> Self {
        MinRearrange { repair: true }
    }
}

#[derive(Clone, Copy, PartialEq)]
struct Key {
    hops: u32,
    len: f64,
    v: u32,
}
impl Eq for Key {}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        // Reversed for a min-heap.
        o.hops
            .cmp(&self.hops)
            .then(o.len.total_cmp(&self.len))
            .then(o.v.cmp(&self.v))
    }
}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The optimal chain `P*` from `source` to the nearest vertex flagged in `frontier`, as
/// vertices source first, with its hop count and length; `None` if no frontier vertex is
/// connected to `source`.
///
/// Minimises `(hops, Euclidean length)` lexicographically; exact ties go to the path whose
/// end vertex has the lower index.
///
/// Every hop costs one, so the search goes layer by layer (breadth first): a vertex `h`
/// hops away can only be reached from layer `h − 1`, so its length is settled once that
/// layer has been relaxed. Of equal candidates it keeps the one from the vertex settled
/// first (by length, then index), as Dijkstra on `(hops, length)` does, with the same sums,
/// so the chain is that Dijkstra's (the one the repair's replans run, where hops may cost
/// nothing), bit for bit (tested against it), without a heap or a sort: a ring of 10⁵
/// objects, whose chain is 172 hops long, settles nearly every vertex on the way.
pub fn min_hop_path(
    graph: &DelaunayGraph,
    points: &[Point2<f64>],
    source: ObjIdx,
    frontier: &[bool],
) -> Option<(Vec<ObjIdx>, u32, f64)> {
    let n = graph.len();
    let mut len = vec![f64::INFINITY; n];
    let mut prev = vec![u32::MAX; n];
    // The layer each vertex is in (`u32::MAX`: not reached yet).
    let mut layer_of = vec![u32::MAX; n];
    len[source.index()] = 0.0;
    layer_of[source.index()] = 0;
    let (mut layer, mut next) = (vec![source.0], Vec::new());
    let mut hops = 0;
    while !layer.is_empty() {
        hops += 1;
        for &u in &layer {
            let u = u as usize;
            for w in graph.neighbours(ObjIdx(u as u32)) {
                let k = w.index();
                let cand = len[u] + (points[k] - points[u]).norm();
                if layer_of[k] == u32::MAX {
                    layer_of[k] = hops;
                    next.push(w.0);
                } else if layer_of[k] != hops || !settles_first(&len, &prev, cand, u, k) {
                    continue;
                }
                len[k] = cand;
                prev[k] = u as u32;
            }
        }
        // The first frontier vertex Dijkstra would settle in this layer.
        let end = next
            .iter()
            .copied()
            .filter(|&v| frontier[v as usize])
            .min_by(|&a, &b| len[a as usize].total_cmp(&len[b as usize]).then(a.cmp(&b)));
        if let Some(end) = end {
            return Some((chain_to(&prev, end), hops, len[end as usize]));
        }
        std::mem::swap(&mut layer, &mut next);
        next.clear();
    }
    None
}

/// Whether `u` (in the layer being relaxed) improves on `k`'s predecessor with `cand`:
/// shorter, or as long and settled before it (Dijkstra relaxes in settle order, by length
/// then index, and keeps the first of equal candidates), so no layer need be sorted.
fn settles_first(len: &[f64], prev: &[u32], cand: f64, u: usize, k: usize) -> bool {
    match cand.total_cmp(&len[k]) {
        Ordering::Less => true,
        Ordering::Equal => {
            let p = prev[k] as usize;
            len[u].total_cmp(&len[p]).then(u.cmp(&p)) == Ordering::Less
        }
        Ordering::Greater => false,
    }
}

/// The chain that `prev` links back from `end` to the source (whose `prev` is unset),
/// source first.
fn chain_to(prev: &[u32], end: u32) -> Vec<ObjIdx> {
    let mut chain = vec![ObjIdx(end)];
    let mut cur = end as usize;
    while prev[cur] != u32::MAX {
        cur = prev[cur] as usize;
        chain.push(ObjIdx(cur as u32));
    }
    chain.reverse();
    chain
}

/// [`min_hop_path`] where entering vertex `k` costs `hop(k)` hops, `None` for a vertex the
/// chain may not pass (the repair's replans: relocated vertices cost none, those it got
/// stuck at are barred). The chain as vertices source first, free ones included.
pub(crate) fn min_hop_path_through(
    graph: &DelaunayGraph,
    points: &[Point2<f64>],
    source: ObjIdx,
    frontier: &[bool],
    hop: &dyn Fn(usize) -> Option<u32>,
) -> Option<(Vec<ObjIdx>, u32, f64)> {
    let n = graph.len();
    let mut best: Vec<(u32, f64)> = vec![(u32::MAX, f64::INFINITY); n];
    let mut prev: Vec<u32> = vec![u32::MAX; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    best[source.index()] = (0, 0.0);
    heap.push(Key {
        hops: 0,
        len: 0.0,
        v: source.0,
    });
    while let Some(Key { hops, len, v }) = heap.pop() {
        let u = v as usize;
        if done[u] {
            continue;
        }
        done[u] = true;
        if u != source.index() && frontier[u] {
            return Some((chain_to(&prev, v), hops, len));
        }
        for w in graph.neighbours(ObjIdx(v)) {
            let k = w.index();
            if done[k] {
                continue;
            }
            let Some(cost) = hop(k) else {
                continue;
            };
            let cand = (hops + cost, len + (points[k] - points[u]).norm());
            let cur = best[k];
            if cand.0 < cur.0 || (cand.0 == cur.0 && cand.1 < cur.1) {
                best[k] = cand;
                prev[k] = v;
                heap.push(Key {
                    hops: cand.0,
                    len: cand.1,
                    v: w.0,
                });
            }
        }
    }
    None
}

impl Planner for MinRearrange {
    fn kind(&self) -> PlannerKind {
        PlannerKind::MinRearrange
    }

    /// Relocations are `P*` without the target, outermost first. The path is the router's
    /// collision-free path from `home` to the first relocated obstacle, then the centroids
    /// of the relocated obstacles outermost first, then the target's centroid (the paper's
    /// experiment). If the target is reachable as it is, nothing is relocated and the path is
    /// the router's path to the target. Where that chain does not free the target, it is
    /// repaired (see the module doc) unless `repair` is off.
    ///
    /// # Errors
    /// [`Error::NoFrontier`] when no obstacle is reachable; [`Error::Unroutable`] if the
    /// router cannot reach the first obstacle (which reachability says it can).
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        crate::plan::ensure_freeable(scene)?;
        let cs = CSpace::new(scene);
        let target = scene.target();
        let points: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
        let Frontier {
            reach,
            touches,
            graph,
        } = Frontier::new(&cs, &points);
        let home = scene.home();
        // The graph, where it is at hand, lets a clearance rung that cannot reach its goal
        // be passed without a reachability (the answer is the same).
        let route = |goal: ObjIdx, graph: Option<&DelaunayGraph>| {
            route_with_clearance(
                &cs,
                &Removed::NONE,
                &reach,
                home,
                goal,
                opts.clearance,
                graph,
            )
            .ok_or_else(|| Error::Unroutable(scene.id(goal).into()))
        };
        if reach.is_reachable(target) {
            let (r, c) = route(target, graph.as_ref())?;
            return Ok(Plan::new(self.kind(), Vec::new(), r.points, c));
        }
        let graph = graph.unwrap_or_else(|| DelaunayGraph::new(&points));
        let (chain, _, _) =
            min_hop_path(&graph, &points, target, reach.flags()).ok_or(Error::NoFrontier)?;
        // chain = target, ..., t: relocate from t inward.
        let relocations: Vec<ObjIdx> = chain[1..].iter().rev().copied().collect();
        let (first, c) = route(relocations[0], Some(&graph))?;
        let along = |order: Vec<ObjIdx>| {
            let mut path = first.points.clone();
            path.extend(order.iter().map(|&o| points[o.index()]));
            path.push(points[target.index()]);
            Plan::new(self.kind(), order, path, c)
        };
        let plan = along(relocations);
        if !self.repair {
            return Ok(plan);
        }
        Ok(
            match ChainRepair::new(&cs, &graph, &points, touches[plan.relocations[0].index()])
                .run(&plan.relocations)
            {
                Walked::Frees => plan,
                Walked::Unblocked(order) => Plan {
                    repair: Repair::Unblocked {
                        added: order.len() - plan.relocations.len(),
                    },
                    ..along(order)
                },
                Walked::Replanned(order) => Plan {
                    repair: Repair::Replanned,
                    ..along(order)
                },
                Walked::Stuck => match repaired(scene, &cs, &plan.relocations, opts) {
                    Some(p) => Plan {
                        repair: Repair::Searched,
                        ..p
                    },
                    None => Plan {
                        repair: Repair::Failed,
                        ..plan
                    },
                },
            },
        )
    }
}

/// Scenes of at least this many objects find the frontier and the Delaunay graph at once,
/// on two threads of rayon's pool (the caller's: a sweep's, else the global one), the graph
/// whether or not the target turns out reachable. Below it the two run one after the
/// other, the graph only where the target is not reachable. The answer is the same either
/// way (pure functions). Measured on this repository's 2-core VM (criterion medians, the
/// book's Benchmarks chapter, before the frontier was walked): at N = 10⁴ 19.9 / 20.5 ms
/// against 22.6 / 26.3 ms one after the other, at 10⁵ 284 / 314 ms against 357 / 398 ms;
/// at N = 5,000 and below handing a job to another thread costs what it saves or more
/// (5,000: 10.5 against 9.9 ms; 100: 310 against 170 µs).
pub const PARALLEL_FROM: usize = 8192;

/// The plan's first stage: the reachability with nothing removed, and the Delaunay graph
/// beside it from [`PARALLEL_FROM`] objects on.
struct Frontier {
    reach: Reachability,
    /// Beside each reachable disc, a free point the gripper reaches
    /// ([`reachability_with_touches`]): where the repair's replay starts.
    touches: Vec<Option<Point2<f64>>>,
    /// The Delaunay graph of the centres (`None`: found when needed).
    graph: Option<DelaunayGraph>,
}

impl Frontier {
    fn new(cs: &CSpace, points: &[Point2<f64>]) -> Frontier {
        Frontier::found(cs, points, cs.len() >= PARALLEL_FROM)
    }

    /// The frontier, with the graph found beside it when `beside` holds.
    fn found(cs: &CSpace, points: &[Point2<f64>], beside: bool) -> Frontier {
        let frontier = || reachability_with_touches(cs, &Removed::NONE, None);
        let ((reach, touches), graph) = if beside {
            let (found, graph) = rayon::join(frontier, || DelaunayGraph::new(points));
            (found, Some(graph))
        } else {
            (frontier(), None)
        };
        Frontier {
            reach,
            touches,
            graph,
        }
    }
}

/// Where the paper's chain does not free the target (Delaunay adjacency does not promise
/// that removing one obstacle exposes the next: 7 % of the paper-preset scenes at N = 9,
/// 46 % at N = 30), the chain made executable: its obstacles in chain order as each becomes
/// reachable, then the fewest more that free the target (the exact planner's search from
/// that state), along a path of the paper's form (the router's leg to the first, then the
/// centroids in order). Where that search is past its budget (a huge scene) the extra
/// relocations are a greedy set instead ([`greedy_set_after`]: executable, not minimum).
/// `None` when no route is found: the paper's plan stands, infeasible as it is.
fn repaired(scene: &Scene, cs: &CSpace, chain: &[ObjIdx], opts: &PlanOptions) -> Option<Plan> {
    let target = scene.target();
    // Chain order, each as soon as it is reachable.
    let (mut order, removed) = reachable_order(cs, &Removed::NONE, chain);
    let extra = match minimum_sets_after(cs, target, &removed, 1) {
        Ok(sets) => feasible_order(cs, &removed, sets.into_iter().next()?),
        Err(Error::SearchLimit { .. }) => greedy_set_after(cs, target, &removed)?,
        Err(_) => return None,
    };
    order.extend(extra);
    // The paper's form of path: the router's leg to the first, then the centroids in order.
    let first = *order.first()?;
    let reach = reachability(cs, &Removed::NONE);
    let (leg, clearance) = route_with_clearance(
        cs,
        &Removed::NONE,
        &reach,
        scene.home(),
        first,
        opts.clearance,
        None,
    )?;
    let mut path = leg.points;
    path.extend(order.iter().chain([&target]).map(|&o| scene.centre(o)));
    Some(Plan::new(PlannerKind::MinRearrange, order, path, clearance))
}

#[cfg(test)]
mod tests {
    use super::*;
    use declutter_geom::{generate, GenParams};

    /// The layered search is Dijkstra's with every hop costing one, bit for bit: random
    /// scenes and random frontiers, and lattices (whose lengths tie exactly).
    #[test]
    fn the_layered_min_hop_path_is_dijkstras() {
        let mut next = {
            let mut s = 0x2545_f491_4f6c_dd1d_u64;
            move || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                s
            }
        };
        let mut compared = 0;
        for case in 0..60 {
            let n = 20 + (next() % 400) as usize;
            let points: Vec<Point2<f64>> = (0..n)
                .map(|i| {
                    if case % 3 == 0 {
                        Point2::new((i % 17) as f64 * 0.1, (i / 17) as f64 * 0.1)
                    } else {
                        let u = |x: u64| (x >> 11) as f64 / (1u64 << 53) as f64;
                        Point2::new(u(next()), u(next()))
                    }
                })
                .collect();
            let graph = DelaunayGraph::new(&points);
            let frontier: Vec<bool> = (0..n).map(|_| next() % 23 == 0).collect();
            for source in [0, n / 2, n - 1].map(|i| ObjIdx(i as u32)) {
                let dijkstra =
                    min_hop_path_through(&graph, &points, source, &frontier, &|_| Some(1));
                let layered = min_hop_path(&graph, &points, source, &frontier);
                let bits = |p: &Option<(Vec<ObjIdx>, u32, f64)>| {
                    p.as_ref().map(|(c, h, l)| (c.clone(), *h, l.to_bits()))
                };
                assert_eq!(
                    bits(&layered),
                    bits(&dijkstra),
                    "case {case}, source {source:?}"
                );
                compared += usize::from(dijkstra.is_some());
            }
        }
        assert!(compared > 100, "only {compared} chains compared");
    }

    #[test]
    fn the_frontier_found_beside_the_graph_is_the_one_found_alone() {
        for (seed, n) in [(3u64, 300usize), (1, 2_000)] {
            let scene = Scene::new(generate(&GenParams::ring_scaled(seed, n)).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let points: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
            let alone = Frontier::found(&cs, &points, false);
            let beside = Frontier::found(&cs, &points, true);
            assert!(alone.graph.is_none());
            assert_eq!(alone.reach, beside.reach, "N = {n}");
            assert_eq!(alone.touches, beside.touches, "N = {n}");
            assert_eq!(beside.graph, Some(DelaunayGraph::new(&points)), "N = {n}");
            assert_eq!(reachability(&cs, &Removed::NONE), alone.reach);
            assert!(
                alone.reach.flags().iter().any(|&f| f),
                "N = {n}: nothing reachable"
            );
        }
    }
}

//! Seeded random property tests of both planners against slow, obviously correct oracles.

#![allow(clippy::needless_range_loop)]

use declutter_geom::{
    generate, reachability, CSpace, DelaunayGraph, GenParams, ObjIdx, Removed, Scene,
};
use declutter_plan::{min_hop_path, Baseline, MinRearrange, Motion, Plan, Planner};
use nalgebra::Point2;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use std::collections::VecDeque;

const SEED: u64 = 0x91A4;

fn dense_scene(seed: u64, n: usize) -> Scene {
    Scene::new(generate(&GenParams::ring(seed, n)).expect("generator succeeds")).expect("valid")
}

/// Hop distances (and BFS parents) from `s` by plain BFS.
fn bfs(g: &DelaunayGraph, s: ObjIdx) -> (Vec<u32>, Vec<u32>) {
    let mut dist = vec![u32::MAX; g.len()];
    let mut prev = vec![u32::MAX; g.len()];
    dist[s.index()] = 0;
    let mut q = VecDeque::from([s]);
    while let Some(u) = q.pop_front() {
        for v in g.neighbours(u) {
            if dist[v.index()] == u32::MAX {
                dist[v.index()] = dist[u.index()] + 1;
                prev[v.index()] = u.0;
                q.push_back(v);
            }
        }
    }
    (dist, prev)
}

fn centroid_len(pts: &[Point2<f64>], chain: &[ObjIdx]) -> f64 {
    chain
        .windows(2)
        .map(|w| (pts[w[1].index()] - pts[w[0].index()]).norm())
        .sum()
}

struct Brute<'a> {
    g: &'a DelaunayGraph,
    pts: &'a [Point2<f64>],
    frontier: &'a [bool],
    best: f64,
    seen: Vec<bool>,
}

impl Brute<'_> {
    fn dfs(&mut self, u: ObjIdx, left: u32, len: f64) {
        if left == 0 {
            if self.frontier[u.index()] {
                self.best = self.best.min(len);
            }
            return;
        }
        let nb: Vec<ObjIdx> = self.g.neighbours(u).collect();
        for v in nb {
            if !self.seen[v.index()] {
                self.seen[v.index()] = true;
                self.dfs(
                    v,
                    left - 1,
                    len + (self.pts[v.index()] - self.pts[u.index()]).norm(),
                );
                self.seen[v.index()] = false;
            }
        }
    }
}

/// The minimum length over every simple path with exactly `hops` edges from `s` to a
/// frontier vertex (exhaustive DFS; small graphs only).
fn brute_min_len(
    g: &DelaunayGraph,
    pts: &[Point2<f64>],
    s: ObjIdx,
    frontier: &[bool],
    hops: u32,
) -> f64 {
    let mut b = Brute {
        g,
        pts,
        frontier,
        best: f64::INFINITY,
        seen: vec![false; g.len()],
    };
    b.seen[s.index()] = true;
    b.dfs(s, hops, 0.0);
    b.best
}

fn check_min_rearrange(scene: &Scene, plan: &Plan, exhaustive: bool) {
    let cs = CSpace::new(scene);
    let reach = reachability(&cs, &Removed::NONE);
    let target = scene.target();
    assert_eq!(plan.path[0], scene.home());
    if reach.is_reachable(target) {
        assert!(plan.relocations.is_empty());
        assert_eq!(plan.hops, 0);
        for w in plan.path.windows(2) {
            assert!(
                cs.segment_hits(&w[0], &w[1], &Removed::NONE).is_empty(),
                "route to a reachable target collides"
            );
        }
        return;
    }
    let pts: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
    let g = DelaunayGraph::new(&pts);
    // Chain target → ... → outermost: consecutive Delaunay edges, outermost in T.
    let mut chain = vec![target];
    chain.extend(plan.relocations.iter().rev());
    for w in chain.windows(2) {
        assert!(
            g.has_edge(w[0], w[1]),
            "{}: {:?} not a Delaunay edge",
            scene.name(),
            w
        );
    }
    assert!(
        reach.is_reachable(plan.relocations[0]),
        "first relocation not in T"
    );
    assert!(
        plan.relocations
            .iter()
            .skip(1)
            .all(|&o| !reach.is_reachable(o)),
        "a later relocation is in T: the chain could stop earlier"
    );
    // Hops equal plain BFS's minimum over T.
    let (dist, prev) = bfs(&g, target);
    let tset = reach.reachable();
    let hmin = tset.iter().map(|t| dist[t.index()]).min().unwrap();
    assert_eq!(plan.hops as u32, hmin);
    assert_eq!(plan.relocations.len(), plan.hops);
    // Never longer than the paper's per-t BFS choice (Algorithm 1 as written).
    let ours = centroid_len(&pts, &chain);
    let mut paper = f64::INFINITY;
    for t in &tset {
        if dist[t.index()] == hmin {
            let mut c = vec![*t];
            while prev[c.last().unwrap().index()] != u32::MAX {
                c.push(ObjIdx(prev[c.last().unwrap().index()]));
            }
            paper = paper.min(centroid_len(&pts, &c));
        }
    }
    assert!(
        ours <= paper + 1e-12,
        "ours {ours} longer than the paper's {paper}"
    );
    if exhaustive {
        let best = brute_min_len(&g, &pts, target, reach.flags(), hmin);
        assert!(
            (ours - best).abs() < 1e-12,
            "ours {ours} vs exhaustive {best}"
        );
    }
    // The routed prefix (home → first obstacle) enters no disc.
    let first = plan.relocations[0];
    let c_first = pts[first.index()];
    let k = plan
        .path
        .iter()
        .position(|p| *p == c_first)
        .expect("path visits the first centroid");
    for w in plan.path[..k].windows(2) {
        let hits = cs.segment_hits(&w[0], &w[1], &Removed::NONE);
        assert!(hits.is_empty(), "router segment enters {hits:?}");
    }
    // Predicted collisions start with exactly the kept discs the path enters; the rest are
    // carry-out sweeps.
    let skip: Removed = [target]
        .into_iter()
        .chain(plan.relocations.iter().copied())
        .collect();
    let hits = declutter_plan::path_hits(&cs, &plan.path, &skip);
    // Paper motion follows the path: its prediction starts with what the path enters.
    let all = plan.predict(scene, Motion::Paper);
    let predicted: Vec<ObjIdx> = all.iter().map(|p| p.object).collect();
    assert_eq!(predicted[..hits.len()], hits[..]);
    for p in &all[hits.len()..] {
        assert_ne!(p.stage, declutter_plan::Stage::Approach, "{p:?}");
    }
    // Routed motion routes its approaches: only carry-out sweeps.
    for p in plan.predict(scene, Motion::Routed) {
        assert_ne!(p.stage, declutter_plan::Stage::Approach, "{p:?}");
    }
}

fn check_baseline(scene: &Scene, plan: &Plan) {
    let cs = CSpace::new(scene);
    let (a, b) = (plan.path[0], plan.path[1]);
    assert_eq!(a, scene.home());
    // The segment ends on the target's C-space circle, on the line to its centre.
    let t = cs.disc(scene.target());
    assert!(((b - t.c).norm() - t.r).abs() < 1e-9);
    let mut removed = Removed::NONE.with(scene.target());
    let all = cs.segment_hits(&a, &b, &removed);
    assert_eq!(
        all.iter().map(|h| h.1).collect::<Vec<_>>(),
        plan.relocations
    );
    for &o in &plan.relocations {
        removed.insert(o);
    }
    assert!(
        cs.segment_hits(&a, &b, &removed).is_empty(),
        "baseline's set does not clear its segment"
    );
    // Nothing is left on the path: only carry-out sweeps are predicted.
    for motion in [Motion::Routed, Motion::Paper] {
        assert!(plan
            .predict(scene, motion)
            .iter()
            .all(|p| p.stage != declutter_plan::Stage::Approach));
    }
}

#[test]
fn dense_generated_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    for case in 0..120 {
        let n = 6 + (rng.next_u32() % 50) as usize;
        let scene = dense_scene(case, n);
        let mr = MinRearrange::PAPER.plan(&scene).unwrap();
        check_min_rearrange(&scene, &mr, n <= 14);
        let bl = Baseline.plan(&scene).unwrap();
        check_baseline(&scene, &bl);
    }
}

#[test]
fn sparse_random_scenes_including_reachable_targets() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 1);
    let u = |r: &mut ChaCha8Rng| (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let (mut reachable, mut used) = (0, 0);
    for case in 0..150 {
        let n = 2 + (rng.next_u32() % 70) as usize;
        let mut objs: Vec<serde_json::Value> = Vec::new();
        let mut placed: Vec<(f64, f64, f64)> = Vec::new();
        let mut tries = 0;
        while placed.len() < n && tries < 4000 {
            tries += 1;
            let r = 0.015 + 0.02 * u(&mut rng);
            let (x, y) = (
                r + (0.5 - 2.0 * r) * u(&mut rng),
                r + (0.5 - 2.0 * r) * u(&mut rng),
            );
            if placed
                .iter()
                .all(|&(a, b, q)| ((a - x).powi(2) + (b - y).powi(2)).sqrt() >= q + r)
            {
                objs.push(serde_json::json!({
                    "id": format!("o{}", placed.len()), "pos": [x, y], "radius": r, "target": placed.is_empty()
                }));
                placed.push((x, y, r));
            }
        }
        let g = 0.01 + 0.035 * u(&mut rng);
        let doc = serde_json::json!({
            "name": format!("sparse-{case}"),
            "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
            "gripper": { "radius": g, "home": [0.25, -0.05] },
            "objects": objs,
        });
        let Ok(scene) = Scene::from_json(&doc.to_string()) else {
            continue;
        };
        let mr = MinRearrange::PAPER.plan(&scene).unwrap();
        reachable += usize::from(mr.relocations.is_empty());
        used += 1;
        check_min_rearrange(&scene, &mr, n <= 12);
        check_baseline(&scene, &Baseline.plan(&scene).unwrap());
    }
    assert!(used > 100, "only {used} valid scenes");
    assert!(
        reachable * 5 > used && reachable * 5 < used * 4,
        "{reachable} of {used} targets reachable: test scenes too uniform"
    );
}

#[test]
fn min_hop_path_returns_none_when_no_frontier_is_connected() {
    let pts = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)];
    let g = DelaunayGraph::new(&pts);
    assert!(min_hop_path(&g, &pts, ObjIdx(0), &[false, false]).is_none());
    let (chain, hops, len) = min_hop_path(&g, &pts, ObjIdx(0), &[false, true]).unwrap();
    assert_eq!(chain, vec![ObjIdx(0), ObjIdx(1)]);
    assert_eq!(hops, 1);
    assert!((len - 1.0).abs() < 1e-15);
}

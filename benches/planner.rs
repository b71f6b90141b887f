//! Planner benchmarks: the paper's Table I sizes (N = 10..100) and large scenes (10³..10⁶).
//!
//! Run with `cargo bench --bench planner`. Scenes come from the seeded generator (paper
//! setting: diameters 3.5–5 cm, gripper radius 2 cm, open at the bottom), on a table scaled
//! so that the obstacles fit (0.5 m × 0.5 m up to N ≈ 60).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use declutter::geom::{generate, reachability, CSpace, DelaunayGraph, GenParams, Removed, Scene};
use declutter::plan::{
    min_hop_path, minimum_sets, Baseline, Exact, MinRearrange, Planner, Resilient,
};
use nalgebra::Point2;
use std::hint::black_box;
use std::time::Duration;

fn scene(n: usize) -> Scene {
    let p = GenParams::ring_scaled(n as u64, n);
    Scene::new(generate(&p).expect("generator")).expect("valid scene")
}

fn table_one(c: &mut Criterion) {
    let mut g = c.benchmark_group("table1");
    g.measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    for n in (10..=100).step_by(10) {
        let s = scene(n);
        let cs = CSpace::new(&s);
        let pts: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
        let frontier = reachability(&cs, &Removed::NONE);
        let repair = MinRearrange::default().plan(&s).unwrap().repair;
        eprintln!("table1/{n}: min-rearrange repair {repair:?}");
        g.bench_with_input(BenchmarkId::new("core_delaunay_search", n), &n, |b, _| {
            b.iter(|| {
                let graph = DelaunayGraph::new(black_box(&pts));
                min_hop_path(&graph, &pts, s.target(), frontier.flags())
            })
        });
        g.bench_with_input(BenchmarkId::new("frontier_plus_core", n), &n, |b, _| {
            b.iter(|| {
                let cs = CSpace::new(black_box(&s));
                let t = reachability(&cs, &Removed::NONE);
                let graph = DelaunayGraph::new(&pts);
                min_hop_path(&graph, &pts, s.target(), t.flags())
            })
        });
        g.bench_with_input(BenchmarkId::new("delaunay", n), &n, |b, _| {
            b.iter(|| DelaunayGraph::new(black_box(&pts)))
        });
        g.bench_with_input(BenchmarkId::new("min_rearrange_plan", n), &n, |b, _| {
            b.iter(|| MinRearrange::default().plan(black_box(&s)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("baseline_plan", n), &n, |b, _| {
            b.iter(|| Baseline.plan(black_box(&s)).unwrap())
        });
    }
    g.finish();
}

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("large");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let s = scene(n);
        let plan = MinRearrange::default().plan(&s).unwrap();
        eprintln!(
            "large/{n}: min-rearrange relocates {} ({:?})",
            plan.relocations.len(),
            plan.repair
        );
        g.bench_with_input(BenchmarkId::new("min_rearrange_plan", n), &n, |b, _| {
            b.iter(|| MinRearrange::default().plan(black_box(&s)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("frontier", n), &n, |b, _| {
            b.iter(|| reachability(&CSpace::new(black_box(&s)), &Removed::NONE))
        });
        let pts: Vec<Point2<f64>> = CSpace::new(&s).discs().iter().map(|d| d.c).collect();
        g.bench_with_input(BenchmarkId::new("delaunay", n), &n, |b, _| {
            b.iter(|| DelaunayGraph::new(black_box(&pts)))
        });
        g.bench_with_input(BenchmarkId::new("frontier_plus_core", n), &n, |b, _| {
            b.iter(|| {
                let cs = CSpace::new(black_box(&s));
                let t = reachability(&cs, &Removed::NONE);
                let pts: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
                let graph = DelaunayGraph::new(&pts);
                min_hop_path(&graph, &pts, s.target(), t.flags())
            })
        });
        g.bench_with_input(BenchmarkId::new("baseline_plan", n), &n, |b, _| {
            b.iter(|| Baseline.plan(black_box(&s)).unwrap())
        });
    }
    g.finish();
}

/// The exact and resilient planners: the paper-preset N = 9 scenes (seeds 0..4) and the
/// benches' dense N = 30 and N = 100 scenes.
fn peers(c: &mut Criterion) {
    let mut g = c.benchmark_group("peers");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(300));
    let mut cases: Vec<(String, Scene)> = (0..4u64)
        .map(|seed| {
            let p = GenParams::paper(seed, 9);
            (
                format!("paper9-s{seed}"),
                Scene::new(generate(&p).expect("generator")).expect("valid"),
            )
        })
        .collect();
    cases.push(("dense30".into(), scene(30)));
    cases.push(("dense100".into(), scene(100)));
    for (name, s) in &cases {
        g.bench_with_input(BenchmarkId::new("exact_plan", name), s, |b, s| {
            b.iter(|| Exact.plan(black_box(s)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("resilient_plan", name), s, |b, s| {
            b.iter(|| Resilient::default().plan(black_box(s)).unwrap())
        });
    }
    g.finish();
}

/// The exact planner's search alone (no candidate plans), on the `exact_scaling` example's
/// first scene at N = 100 and N = 300 (`ring_scaled(N, N)`; optimum 3 and 5).
fn exact_search(c: &mut Criterion) {
    let mut g = c.benchmark_group("exact_search");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(300));
    for n in [100usize, 300] {
        let s = Scene::new(generate(&GenParams::ring_scaled(n as u64, n)).expect("generator"))
            .expect("valid");
        let cs = CSpace::new(&s);
        g.bench_with_input(BenchmarkId::from_parameter(n), &cs, |b, cs| {
            b.iter(|| minimum_sets(black_box(cs), s.target(), 1).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, table_one, large, peers, exact_search);
criterion_main!(benches);

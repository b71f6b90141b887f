//! Simulation benchmarks: one full episode on a paper-sized scene (N = 9), and episodes on
//! N = 30 and 100 (report steps per second from the printed step counts and the medians).
//!
//! Run with `cargo bench --bench sim`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, NoObserver, SimConfig};
use std::hint::black_box;
use std::time::Duration;

fn scene(n: usize) -> Scene {
    let mut p = GenParams::paper(n as u64 + 7, n);
    let side = (0.078 * (n as f64).sqrt()).max(0.5);
    (p.width, p.depth) = (side, side);
    Scene::new(generate(&p).expect("generator")).expect("valid scene")
}

fn episodes(c: &mut Criterion) {
    let mut g = c.benchmark_group("episode");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    let cfg = SimConfig::default();
    for n in [9usize, 30, 100] {
        let s = scene(n);
        for k in PlannerKind::ALL {
            let plan = k.plan(&s).unwrap();
            let steps = run_episode(&s, &plan, &cfg, &mut NoObserver).metrics.steps;
            eprintln!("episode/{}/{n}: {steps} steps per episode", k.name());
            g.bench_with_input(BenchmarkId::new(k.name(), n), &n, |b, _| {
                b.iter(|| run_episode(black_box(&s), &plan, &cfg, &mut NoObserver))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, episodes);
criterion_main!(benches);

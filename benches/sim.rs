//! Simulation benchmarks: one full episode on a paper-sized scene (N = 9), and episodes on
//! N = 30 and 100 (report steps per second from the printed step counts and the medians).
//!
//! Run with `cargo bench --bench sim`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::record::{RecordOptions, Recorder};
use declutter::sim::{run_episode, NoObserver, SimConfig};
use std::hint::black_box;
use std::time::{Duration, Instant};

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

/// The same N = 9 episode with and without an MCAP recording (30 Hz scene updates, zstd).
///
/// `extra_over_plain/9` is the recording's cost measured in pairs: each iteration runs the
/// episode plain and recorded back to back (alternating which goes first) and each sample
/// reports the recorded total minus the plain total. On a shared machine whose speed drifts
/// between the two separate benches, this difference over `episode_plain/9` is the overhead
/// to quote.
fn recording_overhead(c: &mut Criterion) {
    let mut g = c.benchmark_group("recording");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    let cfg = SimConfig::default();
    let s = scene(9);
    let plan = PlannerKind::MinRearrange.plan(&s).unwrap();
    let dir = std::env::temp_dir().join(format!("declutter-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bench.mcap");
    let plain = || run_episode(black_box(&s), &plan, &cfg, &mut NoObserver);
    let recorded = || {
        let mut rec = Recorder::create(&path, &s, &plan, &cfg, RecordOptions::default()).unwrap();
        let ep = run_episode(black_box(&s), &plan, &cfg, &mut rec);
        rec.finish(&ep).unwrap()
    };
    g.bench_function("episode_plain/9", |b| b.iter(plain));
    g.bench_function("episode_recorded/9", |b| b.iter(recorded));
    g.bench_function("extra_over_plain/9", |b| {
        b.iter_custom(|iters| {
            let (mut tp, mut tr) = (Duration::ZERO, Duration::ZERO);
            let time = |f: &dyn Fn(), acc: &mut Duration| {
                let t = Instant::now();
                f();
                *acc += t.elapsed();
            };
            for i in 0..iters {
                if i % 2 == 0 {
                    time(&|| drop(plain()), &mut tp);
                    time(&|| drop(recorded()), &mut tr);
                } else {
                    time(&|| drop(recorded()), &mut tr);
                    time(&|| drop(plain()), &mut tp);
                }
            }
            tr.saturating_sub(tp)
        })
    });
    g.finish();
    eprintln!(
        "recording size: {} bytes",
        std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, episodes, recording_overhead);
criterion_main!(benches);

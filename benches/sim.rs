//! Simulation benchmarks: one full episode on a paper-sized scene (N = 9), and episodes on
//! N = 30 and 100 (report steps per second from the printed step counts and the medians);
//! the default preset's N = 9 episode with fast-forward on and off (`episode_default`,
//! printing how many times faster than real time each runs).
//!
//! Run with `cargo bench --bench sim` (`-- episode_routed` for routed motion alone,
//! `-- episode_default` for the fast-forward pair).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::Plan;
use declutter::plan::{Planner, PlannerKind};
use declutter::record::{RecordOptions, Recorder};
use declutter::sim::{run_episode, Motion, NoObserver, SimConfig};
use std::hint::black_box;
use std::time::{Duration, Instant};

fn scene(n: usize) -> Scene {
    let p = GenParams::ring_scaled(n as u64 + 7, n);
    Scene::new(generate(&p).expect("generator")).expect("valid scene")
}

/// One bench per planner and size, in group `group`, with `cfg`.
fn bench_episodes(c: &mut Criterion, group: &str, cfg: &SimConfig, sizes: &[usize]) {
    let mut g = c.benchmark_group(group);
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    for &n in sizes {
        let s = scene(n);
        for k in PlannerKind::ALL {
            let plan = k.plan(&s).unwrap();
            let steps = run_episode(&s, &plan, cfg, &mut NoObserver).metrics.steps;
            eprintln!("{group}/{}/{n}: {steps} steps per episode", k.name());
            g.bench_with_input(BenchmarkId::new(k.name(), n), &n, |b, _| {
                b.iter(|| run_episode(black_box(&s), &plan, cfg, &mut NoObserver))
            });
        }
    }
    g.finish();
}

/// Paper motion (the plan's polyline), as in the paper's experiment.
fn episodes(c: &mut Criterion) {
    let cfg = SimConfig {
        motion: Motion::Paper,
        ..SimConfig::default()
    };
    bench_episodes(c, "episode", &cfg, &[9, 30, 100]);
}

/// Routed motion (every move planned in the perceived state): the same scenes, so the
/// difference to the `episode` group is the router's share (plus the different steps).
fn routed_episodes(c: &mut Criterion) {
    let cfg = SimConfig {
        motion: Motion::Routed,
        ..SimConfig::default()
    };
    bench_episodes(c, "episode_routed", &cfg, &[9, 100]);
}

/// The default preset (the paper's shelf, N = 9, seed 1) in the default config (routed
/// motion), with fast-forward (the default) and stepping every step: the pair shows what
/// skipping the steps in which nothing can interact saves. Prints each one's simulated
/// time over its median wall time (× real time) from 21 timed runs.
fn default_preset_episodes(c: &mut Criterion) {
    let mut g = c.benchmark_group("episode_default");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    let s = Scene::new(generate(&GenParams::paper(1, 9)).expect("generator")).expect("scene");
    for k in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
        let plan = k.plan(&s).unwrap();
        for (mode, fast_forward) in [("fast_forward", true), ("stepped", false)] {
            let cfg = SimConfig {
                fast_forward,
                ..SimConfig::default()
            };
            eprintln!(
                "episode_default/{}_{mode}/9: {:.0} x real time",
                k.name(),
                real_time_factor(&s, &plan, &cfg)
            );
            g.bench_with_input(
                BenchmarkId::new(format!("{}_{mode}", k.name()), 9),
                &9,
                |b, _| b.iter(|| run_episode(black_box(&s), &plan, &cfg, &mut NoObserver)),
            );
        }
    }
    g.finish();
}

/// Simulated time over the median wall time of 21 runs of the episode.
fn real_time_factor(s: &Scene, plan: &Plan, cfg: &SimConfig) -> f64 {
    let mut sim = 0.0;
    let mut walls: Vec<f64> = (0..21)
        .map(|_| {
            let t = Instant::now();
            sim = run_episode(s, plan, cfg, &mut NoObserver).metrics.task_time;
            t.elapsed().as_secs_f64()
        })
        .collect();
    walls.sort_by(f64::total_cmp);
    sim / walls[walls.len() / 2]
}

/// The same N = 9 episode with and without an MCAP recording (30 Hz scene updates, zstd).
///
/// `episode_recorded_inline/9` writes on the calling thread (no writer thread): the
/// recorder's whole CPU cost. `recorded_paired/9` measures the overhead in pairs: each iteration runs the episode
/// plain and recorded back to back (alternating which goes first); criterion reports the
/// recorded time, and the bench prints the median and quartiles over samples of
/// recorded / plain − 1. On a shared machine whose speed drifts between the two separate
/// benches, that paired figure is the overhead to quote.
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
    let record = |opts: RecordOptions| {
        let mut rec = Recorder::create(&path, &s, &plan, &cfg, opts).unwrap();
        let ep = run_episode(black_box(&s), &plan, &cfg, &mut rec);
        rec.finish(&ep).unwrap()
    };
    let recorded = || record(RecordOptions::default());
    g.bench_function("episode_plain/9", |b| b.iter(plain));
    g.bench_function("episode_recorded/9", |b| b.iter(recorded));
    // Everything on the calling thread: the recorder's whole CPU cost.
    g.bench_function("episode_recorded_inline/9", |b| {
        b.iter(|| {
            record(RecordOptions {
                writer_thread: false,
                ..RecordOptions::default()
            })
        })
    });
    let ratios = std::cell::RefCell::new(Vec::new());
    g.bench_function("recorded_paired/9", |b| {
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
            ratios
                .borrow_mut()
                .push(tr.as_secs_f64() / tp.as_secs_f64() - 1.0);
            tr
        })
    });
    g.finish();
    let mut r = ratios.into_inner();
    if !r.is_empty() {
        r.sort_by(f64::total_cmp);
        let q = |f: f64| r[((r.len() - 1) as f64 * f).round() as usize] * 100.0;
        eprintln!(
            "recording overhead, paired over {} samples: median {:.1} % (quartiles {:.1} %, {:.1} %)",
            r.len(),
            q(0.5),
            q(0.25),
            q(0.75)
        );
    }
    eprintln!(
        "recording size: {} bytes",
        std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(
    benches,
    episodes,
    routed_episodes,
    default_preset_episodes,
    recording_overhead
);
criterion_main!(benches);

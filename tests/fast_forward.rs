//! Fast-forward (`SimConfig::fast_forward`, `crates/sim/src/coast.rs`) against stepping
//! every step, on default-preset episodes: 1000 seeds × {min-rearrange, baseline} in
//! release builds (`cargo test --release --test fast_forward`, run by `.ci/run`), the first
//! 25 seeds in debug builds.
//!
//! Every episode must be identical bit for bit: metrics (every count, time and outcome, the
//! penetration maxima, the travel, the final-pose digest) and every event.

use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, Episode, NoObserver, SimConfig};

fn episode(s: &Scene, k: PlannerKind, fast_forward: bool) -> Episode {
    let plan = k.plan(s).expect("plan");
    let cfg = SimConfig {
        fast_forward,
        ..SimConfig::default()
    };
    run_episode(s, &plan, &cfg, &mut NoObserver)
}

/// The outcome of one seed and planner: `None` when bit-identical, else what differs.
fn compare(seed: u64, k: PlannerKind) -> Option<String> {
    let s = Scene::new(generate(&GenParams::paper(seed, 9)).unwrap()).unwrap();
    let (fast, stepped) = (episode(&s, k, true), episode(&s, k, false));
    (fast != stepped).then(|| {
        format!(
            "seed {seed} {k}: {:?} against {:?}",
            fast.metrics, stepped.metrics
        )
    })
}

#[test]
fn fast_forward_changes_nothing_on_default_preset_seeds() {
    let seeds: u64 = if cfg!(debug_assertions) { 25 } else { 1000 };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    let episodes = 2 * seeds as usize;
    // Seeds split round-robin over the cores; the result does not depend on the split.
    let mut different: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|w| {
                scope.spawn(move || {
                    (w..seeds)
                        .step_by(threads as usize)
                        .flat_map(|seed| {
                            [PlannerKind::MinRearrange, PlannerKind::Baseline]
                                .map(|k| compare(seed, k))
                        })
                        .flatten()
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("worker"))
            .collect()
    });
    different.sort();
    assert!(
        different.is_empty(),
        "{} of {episodes} episodes differ: {different:?}",
        different.len()
    );
}

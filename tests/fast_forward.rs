//! Fast-forward (`SimConfig::fast_forward`, `crates/sim/src/coast.rs`) against stepping
//! every step, on default-preset episodes: 1000 seeds × {min-rearrange, baseline} in
//! release builds (`cargo test --release --test fast_forward`, run by `.ci/run`), the first
//! 25 seeds in debug builds.
//!
//! Every count, time and outcome must be identical. The whole episode (metrics with the
//! penetration maxima and the final-pose digest, and every event) is identical too except
//! where Rapier's own bookkeeping differs after a skipped span: its broad-phase tree is
//! maintained per step, so the order in which it visits later contact pairs can change, and
//! with it the rounding of the contact solve (f32). The test bounds that: at most 0.5 % of
//! the episodes, each with the same counts, maxima within 0.1 mm and travel within 1 mm.

use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, Episode, Metrics, NoObserver, SimConfig};

fn episode(s: &Scene, k: PlannerKind, fast_forward: bool) -> Episode {
    let plan = k.plan(s).expect("plan");
    let cfg = SimConfig {
        fast_forward,
        ..SimConfig::default()
    };
    run_episode(s, &plan, &cfg, &mut NoObserver)
}

/// What must match exactly: everything but the travel, the penetration maxima and the
/// digest (the final poses' bits).
fn counts(m: &Metrics) -> String {
    format!(
        "A {} B {} {:?} clearance {:?} unrouted {} reapproaches {} disturbed {} off {} \
         time {} steps {} success {} failure {:?}",
        m.relocated,
        m.collisions,
        m.collisions_by_stage,
        m.min_clearance,
        m.unrouted_moves,
        m.reapproaches,
        m.disturbed,
        m.pushed_off,
        m.task_time,
        m.steps,
        m.success,
        m.failure
    )
}

fn close(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= tol,
        (None, None) => true,
        _ => false,
    }
}

/// The outcome of one seed and planner: `None` when bit-identical, else what differs.
fn compare(seed: u64, k: PlannerKind) -> Option<String> {
    let s = Scene::new(generate(&GenParams::paper(seed, 9)).unwrap()).unwrap();
    let (fast, stepped) = (episode(&s, k, true), episode(&s, k, false));
    let what = format!("seed {seed} {k}");
    let (f, g) = (&fast.metrics, &stepped.metrics);
    assert_eq!(counts(f), counts(g), "{what}");
    if fast == stepped {
        return None;
    }
    let depth = |p: &Option<declutter::sim::Depth>| p.as_ref().map(|d| d.depth);
    assert!(
        close(depth(&f.penetration.wall), depth(&g.penetration.wall), 1e-4)
            && close(
                depth(&f.penetration.bodies),
                depth(&g.penetration.bodies),
                1e-4
            )
            && (f.travel - g.travel).abs() <= 1e-3,
        "{what}: {:?} {} vs {:?} {}",
        f.penetration,
        f.travel,
        g.penetration,
        g.travel
    );
    Some(what)
}

#[test]
fn fast_forward_changes_no_count_on_default_preset_seeds() {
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
    eprintln!(
        "{} of {episodes} episodes not bit-identical: {different:?}",
        different.len()
    );
    assert!(
        different.len() * 200 <= episodes,
        "{} of {episodes} episodes differ: {different:?}",
        different.len()
    );
}

//! Compare the motion modes and replanning on generated scenes: for every planner, the
//! means of A, B (by stage), A+B and task time, the success count, the episodes in which some
//! routed move found no route keeping a non-negative clearance (with the collisions in
//! them), and the failures.
//!
//! `cargo run --release --example motion_sweep -- N SEEDS` runs seeds `0..SEEDS` of
//! `declutter gen --preset ring --obstacles N` with paper and routed motion, without and with
//! `--replan`. (`declutter experiment` sweeps one motion mode at a time; the README's motion table
//! was made with `-- 9 1000` and `-- 30 200`.)

use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, Metrics, Motion, NoObserver, SimConfig};

fn arg(k: usize, default: u64) -> u64 {
    std::env::args()
        .nth(k)
        .map(|s| s.parse().expect("a whole number"))
        .unwrap_or(default)
}

fn main() {
    let (n, seeds) = (arg(1, 9) as usize, arg(2, 200));
    let scenes: Vec<Scene> = (0..seeds)
        .map(|seed| Scene::new(generate(&GenParams::ring(seed, n)).expect("gen")).expect("valid"))
        .collect();
    println!("N = {n}, seeds 0..{seeds}");
    println!(
        "motion  replan planner          A     B  (in / out / fetch)   A+B   time  success  squeezed (B)"
    );
    for (motion, replan) in [
        (Motion::Paper, false),
        (Motion::Routed, false),
        (Motion::Paper, true),
        (Motion::Routed, true),
    ] {
        let cfg = SimConfig {
            motion,
            replan,
            ..SimConfig::default()
        };
        for k in PlannerKind::ALL {
            let runs: Vec<(u64, Metrics)> = scenes
                .iter()
                .enumerate()
                .map(|(seed, s)| {
                    let plan = k.plan(s).expect("plan");
                    (
                        seed as u64,
                        run_episode(s, &plan, &cfg, &mut NoObserver).metrics,
                    )
                })
                .collect();
            let mean = |f: &dyn Fn(&Metrics) -> f64| {
                runs.iter().map(|(_, m)| f(m)).sum::<f64>() / seeds as f64
            };
            let squeezed: Vec<&Metrics> = runs
                .iter()
                .map(|(_, m)| m)
                .filter(|m| m.unrouted_moves > 0 || m.min_clearance.is_some_and(|c| c < 0.0))
                .collect();
            println!(
                "{:<7} {:<6} {:<14} {:>5.2} {:>5.2}  ({:.2} / {:.2} / {:.2})  {:>5.2} {:>6.1}  {}/{}  {} ({})",
                motion.name(),
                if replan { "yes" } else { "no" },
                k.name(),
                mean(&|m| m.relocated as f64),
                mean(&|m| m.collisions as f64),
                mean(&|m| m.collisions_by_stage.approach as f64),
                mean(&|m| m.collisions_by_stage.carry_out as f64),
                mean(&|m| m.collisions_by_stage.final_fetch as f64),
                mean(&|m| m.a_plus_b as f64),
                mean(&|m| m.task_time),
                runs.iter().filter(|(_, m)| m.success).count(),
                seeds,
                squeezed.len(),
                squeezed.iter().map(|m| m.collisions).sum::<usize>()
            );
            for (seed, m) in runs.iter().filter(|(_, m)| !m.success) {
                let why = m
                    .failure
                    .as_ref()
                    .map(|f| f.to_string())
                    .unwrap_or_default();
                println!("    seed {seed}: {why}");
            }
        }
    }
}

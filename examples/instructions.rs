//! One workload of the instruction-count gate (`.ci/instructions`): run under
//! `valgrind --tool=callgrind`, whose instruction count is the same on every run of the same
//! binary whatever else the machine does — unlike wall time on a shared 2-core VM.
//!
//! ```sh
//! cargo run --release --example instructions -- min-rearrange/100
//! ```
//!
//! Workloads: `min-rearrange/N` and `baseline/N` plan the `ring_scaled(N, N)` scene (the
//! planner benches' scenes), `exact/100` the dense N = 100 bench scene, `episode/9` plans and
//! runs one routed episode of `scenes/gen-s1-n9.json`. Scene generation and validation are
//! in the count too (a small, deterministic share).

use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, NoObserver, SimConfig};
use std::process::ExitCode;

fn scene(n: usize) -> Scene {
    Scene::new(generate(&GenParams::ring_scaled(n as u64, n)).expect("generator"))
        .expect("valid scene")
}

fn main() -> ExitCode {
    let Some(name) = std::env::args().nth(1) else {
        eprintln!(
            "usage: instructions WORKLOAD (min-rearrange/N, baseline/N, exact/100, episode/9)"
        );
        return ExitCode::from(2);
    };
    let (what, n) = name.split_once('/').unwrap_or((name.as_str(), ""));
    let Ok(n) = n.parse::<usize>() else {
        eprintln!("error: workload '{name}' has no size (e.g. min-rearrange/100)");
        return ExitCode::from(2);
    };
    let planner = match what {
        "min-rearrange" => PlannerKind::MinRearrange,
        "baseline" => PlannerKind::Baseline,
        "exact" => PlannerKind::Exact,
        "episode" => {
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/gen-s1-n9.json");
            let s = Scene::from_path(path).expect("committed scene");
            let plan = PlannerKind::MinRearrange.plan(&s).expect("plan");
            let m = run_episode(&s, &plan, &SimConfig::default(), &mut NoObserver).metrics;
            println!("{name}: {} steps, digest {}", m.steps, m.digest);
            return ExitCode::SUCCESS;
        }
        _ => {
            eprintln!("error: unknown workload '{name}'");
            return ExitCode::from(2);
        }
    };
    let s = scene(n);
    match planner.plan(&s) {
        Ok(p) => {
            println!("{name}: {} relocations", p.relocations.len());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {name}: {e}");
            ExitCode::from(1)
        }
    }
}

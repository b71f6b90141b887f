//! Golden regression tables of simulated episodes: (scene, planner) → (A, B, task time,
//! success, digest) for every scene in the repository's `scenes/` and 20 generated
//! paper-sized seeds, one table per motion mode (`golden/sim.tsv` for `paper`,
//! `sim-routed.tsv` for `routed`, whose rows also give B by stage approach/carry-out/final
//! fetch). The experiment's collision-count table is the lab's golden
//! (`crates/lab/tests/golden.rs`).
//!
//! Every golden episode's reported penetration maxima are checked against the named
//! tolerances (in whichever profile this suite runs), and every golden episode is run a
//! second time stepping every step (`fast_forward = false`): the two must be identical,
//! metrics, digest and events. A change fails with a diff naming
//! the rows that moved. After a deliberate change,
//! regenerate the tables with:
//!
//! ```sh
//! DECLUTTER_BLESS=1 cargo test -p declutter-sim --test golden
//! ```

#[path = "support/golden_table.rs"]
mod golden_table;

use declutter_geom::{generate, GenParams, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{run_episode, Motion, NoObserver, Penetrations, SimConfig};
use std::path::PathBuf;

const BLESS: &str = "DECLUTTER_BLESS=1 cargo test -p declutter-sim --test golden";

/// The repository's committed scenes, by file name, sorted (not the schema).
fn committed_scenes() -> Vec<(String, Scene)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenes/ is readable")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".json") && n != "scene.schema.json")
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let s = Scene::from_path(dir.join(&n)).unwrap_or_else(|e| panic!("{n}: {e}"));
            (n, s)
        })
        .collect()
}

const HEADER: &str = "scene\tplanner\tA\tB\ttask_time\tsuccess\tdigest";

fn rows(motion: Motion) -> Vec<String> {
    let mut scenes = committed_scenes();
    for seed in 1..=20u64 {
        let doc = generate(&GenParams::ring(seed + 1000, 9)).unwrap();
        scenes.push((format!("gen:{}:9", seed + 1000), Scene::new(doc).unwrap()));
    }
    let cfg = SimConfig {
        motion,
        ..SimConfig::default()
    };
    let mut out = Vec::new();
    for (name, s) in &scenes {
        for k in PlannerKind::ALL {
            let plan = k.plan(s).unwrap();
            let ep = run_episode(s, &plan, &cfg, &mut NoObserver);
            // Fast-forward (on by default) changes nothing a golden episode reports.
            let stepped = SimConfig {
                fast_forward: false,
                ..cfg.clone()
            };
            assert!(
                run_episode(s, &plan, &stepped, &mut NoObserver) == ep,
                "{name} {k} {}: fast-forward changed the episode",
                motion.name()
            );
            let m = ep.metrics;
            assert_physical(&format!("{name} {k} {}", motion.name()), &m.penetration);
            let mut row = format!(
                "{name}\t{}\t{}\t{}\t{:.4}\t{}\t{}",
                k.name(),
                m.relocated,
                m.collisions,
                m.task_time,
                m.success,
                m.digest
            );
            if motion == Motion::Routed {
                let by = m.collisions_by_stage;
                row += &format!("\t{}/{}/{}", by.approach, by.carry_out, by.final_fetch);
            }
            out.push(row);
        }
    }
    out
}

/// The physics of a golden episode stayed within the named tolerances: nothing deeper than
/// `WALL_PENETRATION_TOL` into a wall, no two bodies overlapping more than
/// `BODY_OVERLAP_TOL` (checked in debug builds every step too; here in release as well).
fn assert_physical(what: &str, p: &Penetrations) {
    assert!(p.within_tolerances(), "{what}: {p:?}");
}

/// Compare with the golden table `name` (in `golden/`).
fn check_golden(name: &str, header: &str, got: &[String]) {
    assert!(
        got.len() >= 2 * (20 + 7),
        "{} rows: scenes are missing",
        got.len()
    );
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    golden_table::check(&path, header, got, BLESS);
}

#[test]
fn simulated_episodes_match_the_golden_table() {
    check_golden("sim.tsv", HEADER, &rows(Motion::Paper));
}

#[test]
fn routed_episodes_match_their_golden_table() {
    check_golden(
        "sim-routed.tsv",
        &format!("{HEADER}\tB_by_stage"),
        &rows(Motion::Routed),
    );
}

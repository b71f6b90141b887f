//! Golden regression tables of simulated episodes: (scene, planner) → (A, B, task time,
//! success, digest) for every scene in `scenes/` and 20 generated paper-sized seeds, one
//! table per motion mode (`tests/golden/sim.tsv` for `paper`, `sim-routed.tsv` for
//! `routed`, whose rows also give B by stage approach/carry-out/final fetch); and the
//! collision-count table of an experiment (`experiment.tsv`: seeds 0..50, N = 9, every
//! planner and motion mode → A, B, success), run through `declutter experiment`'s library.
//!
//! Every golden episode's reported penetration maxima are checked against the named
//! tolerances (in whichever profile this suite runs), and every golden episode is run a
//! second time stepping every step (`fast_forward = false`): the two must be identical,
//! metrics, digest and events. A change fails with a diff naming
//! the rows that moved. After a deliberate change,
//! regenerate the tables with:
//!
//! ```sh
//! DECLUTTER_BLESS=1 cargo test --test sim_golden
//! ```

mod common;

use common::{committed_scene_files, load_scene};
use declutter::geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
use declutter::geom::{generate, GenParams, Preset, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, Motion, NoObserver, Penetrations, SimConfig};

const HEADER: &str = "scene\tplanner\tA\tB\ttask_time\tsuccess\tdigest";

fn rows(motion: Motion) -> Vec<String> {
    let mut scenes: Vec<(String, Scene)> = committed_scene_files()
        .into_iter()
        .map(|name| {
            let s = load_scene(&name);
            (name, s)
        })
        .collect();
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

/// Compare `rows` with the golden file `name` (or write it when blessing).
fn check_golden(name: &str, header: &str, got: &[String]) {
    let path = common::root().join("tests/golden").join(name);
    if std::env::var_os("DECLUTTER_BLESS").is_some() {
        let mut text = format!("{header}\n");
        for r in got {
            text.push_str(r);
            text.push('\n');
        }
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("tests/golden/{name}: {e} (bless with DECLUTTER_BLESS=1)"));
    let want: Vec<&str> = text.lines().skip(1).collect();
    let mut diff = Vec::new();
    for (i, g) in got.iter().enumerate() {
        match want.get(i) {
            Some(w) if w == g => {}
            Some(w) => diff.push(format!("- {w}\n+ {g}")),
            None => diff.push(format!("+ {g}")),
        }
    }
    for w in want.iter().skip(got.len()) {
        diff.push(format!("- {w}"));
    }
    assert!(
        diff.is_empty(),
        "{} golden rows of {name} moved ({header}); regenerate with DECLUTTER_BLESS=1 cargo test --test sim_golden if intended:\n{}",
        diff.len(),
        diff.join("\n")
    );
    assert!(got.len() >= 2 * (20 + 7));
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

#[test]
fn experiment_collision_counts_match_their_golden_table() {
    let mut got = Vec::new();
    for motion in [Motion::Paper, Motion::Routed] {
        let spec = declutter::lab::Spec {
            preset: Preset::Paper,
            obstacles: 9,
            seed_start: 0,
            seed_end: 50,
            planners: PlannerKind::ALL.to_vec(),
            config: SimConfig {
                motion,
                ..SimConfig::default()
            },
            shard: None,
            time_plans: false,
        };
        let dir = common::tmpdir(&format!("golden-experiment-{}", motion.name()));
        declutter::lab::run(&spec, &dir, 2, None, &|_, _| {}).unwrap();
        let rows = declutter::lab::read_rows(&dir.join("episodes.jsonl")).unwrap();
        for r in &rows {
            let what = format!("seed {} {} {}", r.seed, r.planner, r.motion);
            assert!(
                r.wall_mm.is_none_or(|d| d <= WALL_PENETRATION_TOL * 1e3),
                "{what}: {:?} mm into a wall ({})",
                r.wall_mm,
                r.wall_what
            );
            assert!(
                r.overlap_mm.is_none_or(|d| d <= BODY_OVERLAP_TOL * 1e3),
                "{what}: bodies overlap {:?} mm ({})",
                r.overlap_mm,
                r.overlap_what
            );
        }
        got.extend(rows.iter().map(|r| {
            format!(
                "{}\t{}\t{}\t{}\t{}\t{}",
                r.seed, r.planner, r.motion, r.a, r.b, r.success
            )
        }));
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert_eq!(got.len(), 50 * PlannerKind::ALL.len() * 2);
    check_golden(
        "experiment.tsv",
        "seed\tplanner\tmotion\tA\tB\tsuccess",
        &got,
    );
}

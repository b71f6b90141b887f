//! The collision-count table of an experiment (`golden/experiment.tsv`: seeds 0..50,
//! N = 9, every planner and motion mode → A, B, success), run through the sweep a user
//! runs, with every row's penetration maxima checked against the named tolerances. After a
//! deliberate change, regenerate it with:
//!
//! ```sh
//! DECLUTTER_BLESS=1 cargo test -p declutter-lab --test golden
//! ```

#[path = "../../sim/tests/support/golden_table.rs"]
mod golden_table;

use declutter_geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
use declutter_geom::Preset;
use declutter_plan::{Motion, PlannerKind};
use declutter_sim::SimConfig;
use std::path::PathBuf;

#[test]
fn experiment_collision_counts_match_their_golden_table() {
    let mut got = Vec::new();
    for motion in [Motion::Paper, Motion::Routed] {
        let spec = declutter_lab::Spec {
            preset: Preset::Paper,
            shapes: declutter_geom::ShapeFamily::Discs,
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
        let dir = std::env::temp_dir().join(format!(
            "declutter-golden-experiment-{}-{}",
            motion.name(),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        declutter_lab::run(&spec, &dir, 2, None, &|_, _| {}).unwrap();
        let rows = declutter_lab::read_rows(&dir.join("episodes.jsonl")).unwrap();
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
    golden_table::check(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/experiment.tsv"),
        "seed\tplanner\tmotion\tA\tB\tsuccess",
        &got,
        "DECLUTTER_BLESS=1 cargo test -p declutter-lab --test golden",
    );
}

//! Planner Arena: the OMPL benchmark log follows the grammar `ompl_benchmark_statistics.py`
//! reads (line by line, as that parser walks it), the database has the parser's tables with
//! one experiment per sweep, one planner config per planner and one run per episode, and
//! shards of one sweep become one experiment. (CI also loads the log with the official
//! parser and compares its database with this one: `tests/clients/check_arena.py`.)

use declutter_geom::Preset;
use declutter_lab::arena::{write_sqlite, ArenaExperiment, Machine, RUN_PROPERTIES};
use declutter_lab::{run, Spec};
use declutter_plan::PlannerKind;
use declutter_sim::SimConfig;
use std::path::PathBuf;

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("declutter-arena-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn spec(planners: Vec<PlannerKind>, shard: Option<(u64, u64)>) -> Spec {
    Spec {
        preset: Preset::Paper,
        shapes: declutter_geom::ShapeFamily::Discs,
        obstacles: 9,
        seed_start: 0,
        seed_end: 6,
        planners,
        config: SimConfig::default(),
        shard,
        time_plans: true,
    }
}

const QUIET: &(dyn Fn(usize, usize) + Sync) = &|_, _| {};

#[test]
fn the_log_reads_as_the_parser_reads_it() {
    let dir = tmp("log");
    let planners = vec![PlannerKind::MinRearrange, PlannerKind::Exact];
    run(&spec(planners, None), &dir, 2, None, QUIET).unwrap();
    let machine = Machine::read(&dir).unwrap().unwrap();
    assert!(
        machine.elapsed_s > 0.0 && machine.date.len() == 19,
        "{machine:?}"
    );
    let e = ArenaExperiment::load(&dir).unwrap();
    let log = e.ompl_log();
    let mut lines = log.lines();
    let mut next = || lines.next().unwrap();
    assert_eq!(next(), "declutter version 0.2.0");
    assert_eq!(next(), "Experiment paper-n9-routed");
    let props: usize = next()
        .strip_suffix(" experiment properties")
        .unwrap()
        .parse()
        .unwrap();
    for _ in 0..props {
        let l = next();
        let (name_type, _) = l.split_once(" = ").unwrap();
        assert_eq!(name_type.split(' ').count(), 2, "{l}");
    }
    assert!(next().starts_with("Running on ") && next().starts_with("Starting at "));
    assert_eq!(next(), "<<<|");
    while next() != "|>>>" {}
    assert_eq!(next(), "<<<|");
    while next() != "|>>>" {}
    assert_eq!(next(), "0 is the random seed");
    assert_eq!(next(), "900 seconds per run");
    assert_eq!(next(), "0 MB per run");
    assert_eq!(next(), "6 runs per planner");
    assert!(next().ends_with(" seconds spent to collect the data"));
    assert_eq!(next(), "0 enum types");
    assert_eq!(next(), "2 planners");
    for planner in ["min-rearrange", "exact"] {
        assert_eq!(next(), planner);
        assert_eq!(next(), "0 common properties");
        let k: usize = next()
            .strip_suffix(" properties for each run")
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(
            k,
            RUN_PROPERTIES.len() + 2,
            "the minimum's two columns with exact"
        );
        let names: Vec<&str> = (0..k).map(|_| next().split(' ').next().unwrap()).collect();
        assert_eq!(&names[..2], ["time", "solved"]);
        assert_eq!(names[k - 1], "relocations_above_minimum");
        assert_eq!(next(), "6 runs");
        for _ in 0..6 {
            let values: Vec<&str> = next().split("; ").collect();
            // k values each followed by "; ", so the split's last piece is empty.
            assert_eq!(values.len(), k + 1);
            assert_eq!(values[k], "");
            assert!(values[0].parse::<f64>().unwrap() > 0.0, "timed plans");
            if planner == "exact" {
                assert_eq!(values[k - 1], "0", "exact relocates its own minimum");
            }
        }
        assert_eq!(next(), ".");
    }
    assert!(lines.next().is_none());
}

#[test]
fn the_database_has_one_experiment_per_sweep_and_shards_join() {
    let planners = vec![PlannerKind::MinRearrange, PlannerKind::Baseline];
    let (whole, s1, s2) = (tmp("whole"), tmp("s1"), tmp("s2"));
    run(&spec(planners.clone(), None), &whole, 2, None, QUIET).unwrap();
    run(&spec(planners.clone(), Some((1, 2))), &s1, 1, None, QUIET).unwrap();
    run(&spec(planners, Some((2, 2))), &s2, 1, None, QUIET).unwrap();
    let joined = ArenaExperiment::load_all(&[&s2, &s1]).unwrap();
    assert_eq!(joined.len(), 1);
    let alone = ArenaExperiment::load(&whole).unwrap();
    let key = |rows: &[declutter_lab::Row]| -> Vec<(u64, PlannerKind, usize, usize)> {
        rows.iter().map(|r| (r.seed, r.planner, r.a, r.b)).collect()
    };
    assert_eq!(key(&joined[0].rows), key(&alone.rows));
    let db = tmp("db").with_extension("sqlite");
    write_sqlite(&[alone, joined.into_iter().next().unwrap()], &db).unwrap();
    let c = rusqlite::Connection::open(&db).unwrap();
    let count = |sql: &str| -> i64 { c.query_row(sql, [], |r| r.get(0)).unwrap() };
    assert_eq!(count("SELECT COUNT(*) FROM experiments"), 2);
    assert_eq!(
        count("SELECT COUNT(*) FROM plannerConfigs"),
        2,
        "configs shared"
    );
    assert_eq!(count("SELECT COUNT(*) FROM runs"), 24);
    assert_eq!(count("SELECT COUNT(*) FROM runs WHERE solved = 1"), 24);
    assert_eq!(
        count("SELECT SUM(relocations) FROM runs WHERE experimentid = 1"),
        count("SELECT SUM(relocations) FROM runs WHERE experimentid = 2")
    );
    // A database that cannot be written leaves nothing behind.
    let bad = tmp("missing").join("no").join("db.sqlite");
    assert!(write_sqlite(&[], &bad).is_err());
    assert!(!bad.exists());
}

/// A sweep of boxes is named by its shapes, carries them as a property, and still gets the
/// exact planner's minimum per seed (planned on the real shapes).
#[test]
fn a_sweep_of_boxes_is_named_by_its_shapes_and_keeps_the_minimum() {
    let dir = tmp("boxes");
    let s = Spec {
        shapes: declutter_geom::ShapeFamily::Boxes,
        ..spec(vec![PlannerKind::MinRearrange, PlannerKind::Exact], None)
    };
    run(&s, &dir, 2, None, QUIET).unwrap();
    let e = ArenaExperiment::load(&dir).unwrap();
    let log = e.ompl_log();
    assert!(log.contains("\nExperiment paper-n9-boxes-routed\n7 experiment properties\n"));
    assert!(log.contains("\nshapes VARCHAR(16) = boxes\n"), "{log}");
    assert!(log.contains("minimum_relocations INTEGER"), "{log}");
    let _ = std::fs::remove_dir_all(&dir);
}

//! Sweeps: the same bytes for any number of jobs, resumed after a kill without losing or
//! repeating a row, shards merged into exactly a single run's files, bad arguments refused
//! before anything is written.

use declutter_geom::Preset;
use declutter_lab::{merge, run, Error, Spec, Summary};
use declutter_plan::PlannerKind;
use declutter_sim::SimConfig;
use std::path::{Path, PathBuf};

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("declutter-lab-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn spec(seeds: std::ops::Range<u64>) -> Spec {
    Spec {
        preset: Preset::Ring,
        shapes: declutter_geom::ShapeFamily::Discs,
        obstacles: 9,
        seed_start: seeds.start,
        seed_end: seeds.end,
        planners: vec![PlannerKind::MinRearrange, PlannerKind::Baseline],
        config: SimConfig::default(),
        shard: None,
        time_plans: false,
    }
}

fn files(dir: &Path) -> [String; 3] {
    ["manifest.json", "episodes.csv", "episodes.jsonl"]
        .map(|f| std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}")))
}

const QUIET: &(dyn Fn(usize, usize) + Sync) = &|_, _| {};

#[test]
fn rows_are_the_same_bytes_for_any_number_of_jobs() {
    let (a, b) = (tmp("jobs1"), tmp("jobs3"));
    let s = spec(0..10);
    let out = run(&s, &a, 1, None, QUIET).unwrap();
    let out3 = run(&s, &b, 3, None, QUIET).unwrap();
    assert_eq!(out.episodes, 20);
    assert!(files(&a) == files(&b));
    assert_eq!(out.summary, out3.summary);
    let rows = declutter_lab::read_rows(&a.join("episodes.jsonl")).unwrap();
    assert_eq!(Summary::of(&rows), out.summary);
    // Seed-major, planners in the given order.
    let order: Vec<(u64, &str)> = rows.iter().map(|r| (r.seed, r.planner.name())).collect();
    assert_eq!(
        order[..3],
        [(0, "min-rearrange"), (0, "baseline"), (1, "min-rearrange")]
    );
    let summary = out.summary;
    assert_eq!(summary.planners.len(), 2);
    assert!(summary.planners[0].vs_baseline.is_some() && summary.planners[1].vs_baseline.is_none());
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_killed_run_resumes_without_losing_or_repeating_a_row() {
    let (whole, cut) = (tmp("whole"), tmp("cut"));
    let s = spec(0..8);
    run(&s, &whole, 2, None, QUIET).unwrap();
    let want = files(&whole);
    // A kill leaves some complete rows and a row cut short in each file (at different
    // places, as the two files are written one after the other).
    for (csv_keep, jsonl_keep) in [(5, 4), (0, 0), (9, 9), (15, 16)] {
        run(&s, &cut, 2, None, QUIET).unwrap();
        let [_, csv, jsonl] = files(&cut);
        let cut_at = |text: &str, lines: usize| {
            let bytes = text.as_bytes();
            let ends: Vec<usize> = bytes
                .iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1)
                .collect();
            let at = if lines == 0 { 0 } else { ends[lines - 1] };
            // Half of the next line too.
            let next = ends.get(lines).copied().unwrap_or(bytes.len());
            bytes[..at + (next - at) / 2].to_vec()
        };
        std::fs::write(cut.join("episodes.csv"), cut_at(&csv, csv_keep + 1)).unwrap();
        assert_ne!(files(&cut)[1], want[1]);
        std::fs::write(cut.join("episodes.jsonl"), cut_at(&jsonl, jsonl_keep)).unwrap();
        let out = run(&s, &cut, 2, None, QUIET).unwrap();
        assert_eq!(out.episodes, 16);
        assert!(
            files(&cut) == want,
            "after a cut at {csv_keep}/{jsonl_keep} rows"
        );
    }
    // Another sweep into the same directory is refused and changes nothing.
    let other = spec(0..9);
    match run(&other, &cut, 2, None, QUIET) {
        Err(Error::OtherRun { what, .. }) => assert_eq!(what, "seed_end"),
        r => panic!("expected a refusal, got {:?}", r.map(|v| v.episodes)),
    }
    assert!(files(&cut) == want);
    for d in [whole, cut] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn merged_shards_are_exactly_a_single_run() {
    let single = tmp("single");
    let s = spec(3..14);
    let whole = run(&s, &single, 2, None, QUIET).unwrap();
    let dirs: Vec<PathBuf> = (1..=3).map(|k| tmp(&format!("shard{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        let sh = Spec {
            shard: Some((k as u64 + 1, 3)),
            ..s.clone()
        };
        run(&sh, d, 1, None, QUIET).unwrap();
    }
    let out = tmp("merged");
    let shards: Vec<&Path> = dirs.iter().rev().map(PathBuf::as_path).collect();
    let merged = merge(&shards, &out).unwrap();
    assert_eq!(merged.episodes, 22);
    assert_eq!(merged.summary, whole.summary);
    assert!(files(&out) == files(&single));
    // A missing or a doubled shard is an error, and writes nothing.
    let partial = tmp("partial");
    let missing = merge(&shards[..2], &partial).unwrap_err();
    assert!(missing.to_string().contains("in no shard"), "{missing}");
    let doubled = [shards[0], shards[0], shards[1], shards[2]];
    let twice = merge(&doubled, &partial).unwrap_err();
    assert!(twice.to_string().contains("in two shards"), "{twice}");
    assert!(matches!(twice, Error::Spec(_)));
    assert!(!partial.join("episodes.csv").exists());
    assert!(!partial.join("manifest.json").exists());
    for d in dirs.iter().chain([&single, &out, &partial]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_arguments_are_refused_before_anything_is_written() {
    let dir = tmp("bad");
    let cases = [
        Spec {
            seed_end: 5,
            ..spec(5..6)
        },
        Spec {
            shard: Some((0, 2)),
            ..spec(0..4)
        },
        Spec {
            shard: Some((3, 2)),
            ..spec(0..4)
        },
        Spec {
            planners: vec![],
            ..spec(0..4)
        },
    ];
    for s in cases {
        let e = run(&s, &dir, 1, None, QUIET).unwrap_err();
        assert!(matches!(e, Error::Spec(_)), "{e}");
        assert!(!e.to_string().contains('\n'));
        assert!(!dir.exists(), "{e}: something was written");
    }
}

#[test]
fn a_sweep_of_boxes_runs_them_and_names_them_in_the_manifest() {
    use declutter_geom::ShapeFamily;
    let d = tmp("boxes");
    let s = Spec {
        shapes: ShapeFamily::Boxes,
        preset: Preset::Paper,
        ..spec(0..3)
    };
    let out = run(&s, &d, 2, None, QUIET).unwrap();
    assert_eq!(out.episodes, 6);
    let manifest = std::fs::read_to_string(d.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"shapes\": \"boxes\""), "{manifest}");
    let rows = declutter_lab::read_rows(&d.join("episodes.jsonl")).unwrap();
    assert!(rows.iter().all(|r| r.planned()), "{rows:?}");
    assert!(rows.iter().filter(|r| r.success).count() >= 5);
    // The first seed's scene holds boxes; a disc sweep's manifest does not name shapes.
    assert!(s.scene(0).unwrap().has_shapes());
    let discs = tmp("discs-manifest");
    run(&spec(0..1), &discs, 1, None, QUIET).unwrap();
    let m = std::fs::read_to_string(discs.join("manifest.json")).unwrap();
    assert!(!m.contains("shapes"), "{m}");
    // What takes discs only is refused before anything is written.
    let bad = Spec {
        config: SimConfig {
            replan: true,
            ..SimConfig::default()
        },
        ..s.clone()
    };
    let e = run(&bad, &tmp("boxes-bad"), 1, None, QUIET).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--shapes boxes: replanning takes discs only so far"
    );
    for dir in [d, discs] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn a_seed_a_planner_cannot_plan_becomes_a_failed_row_and_the_sweep_goes_on() {
    let d = tmp("noplan");
    // The exact search gives up on 2,000 obstacles (past its budget) in about a second.
    let s = Spec {
        obstacles: 2000,
        planners: vec![PlannerKind::Exact],
        preset: Preset::Paper,
        ..spec(0..1)
    };
    let out = run(&s, &d, 1, None, QUIET).unwrap();
    assert_eq!(out.episodes, 1);
    let rows = declutter_lab::read_rows(&d.join("episodes.jsonl")).unwrap();
    let r = &rows[0];
    assert!(!r.success && !r.planned(), "{r:?}");
    assert_eq!(r.failure_kind, Some(declutter_lab::RowFailure::NoPlan));
    assert!(r.failure.contains("gave up"), "{}", r.failure);
    assert_eq!((r.a, r.b, r.steps), (0, 0, 0));
    let p = &out.summary.planners[0];
    assert_eq!(p.success_rate, 0.0);
    assert_eq!(p.failures.get(&declutter_lab::RowFailure::NoPlan), Some(&1));
    let _ = std::fs::remove_dir_all(d);
}

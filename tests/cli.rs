//! End-to-end tests of the real `declutter` binary.

#![allow(clippy::needless_range_loop)]

mod common;

use common::tmpdir;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The planners `--planner all` runs.
const PLANNERS: usize = declutter::plan::PlannerKind::ALL.len();

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_declutter"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn root() -> PathBuf {
    common::root()
}

fn scene(name: &str) -> String {
    common::scene_path(name).display().to_string()
}

fn base_scene() -> Value {
    json!({
        "name": "unit",
        "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
        "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
        "objects": [
            { "id": "target", "pos": [0.25, 0.30], "radius": 0.03, "target": true },
            { "id": "o1", "pos": [0.25, 0.20], "radius": 0.025 },
            { "id": "o2", "pos": [0.15, 0.30], "radius": 0.025 }
        ]
    })
}

/// Run `validate` and `plan` on a scene text; both must fail with exit 2, a one-line error
/// containing `needle`, no panic.
fn expect_bad(dir: &Path, tag: &str, text: &str, needle: &str) {
    let p = dir.join(format!("{tag}.json"));
    std::fs::write(&p, text).unwrap();
    for cmd in ["validate", "plan"] {
        let o = run(&[cmd, p.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{tag}/{cmd}: exit code; stderr: {err}"
        );
        assert!(
            err.contains(needle),
            "{tag}/{cmd}: expected '{needle}' in: {err}"
        );
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{tag}/{cmd}: not one line: {err}"
        );
        assert!(!err.contains("panicked"), "{tag}/{cmd}: panic: {err}");
        assert!(
            stdout(&o).is_empty(),
            "{tag}/{cmd}: printed output on error"
        );
    }
}

fn edit(f: impl FnOnce(&mut Value)) -> String {
    let mut v = base_scene();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn bad_inputs_get_one_line_errors_and_exit_2() {
    let d = tmpdir("bad");
    // Unreadable.
    let o = run(&["validate", d.join("missing.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read scene file"));
    expect_bad(&d, "empty", "  \n", "is empty");
    expect_bad(&d, "badjson", "{ \"name\": ", "invalid scene JSON");
    expect_bad(&d, "notjson", "hello", "invalid scene JSON");
    expect_bad(
        &d,
        "unknown-field",
        &edit(|v| v["colour"] = json!("red")),
        "unknown field `colour`",
    );
    expect_bad(
        &d,
        "unknown-obj-field",
        &edit(|v| v["objects"][1]["mass"] = json!(1.0)),
        "unknown field `mass`",
    );
    expect_bad(
        &d,
        "no-target",
        &edit(|v| v["objects"][0]["target"] = json!(false)),
        "no object has",
    );
    expect_bad(
        &d,
        "two-targets",
        &edit(|v| v["objects"][1]["target"] = json!(true)),
        "'target' and 'o1' both",
    );
    expect_bad(
        &d,
        "dup-id",
        &edit(|v| v["objects"][2]["id"] = json!("o1")),
        "duplicate object id 'o1'",
    );
    expect_bad(
        &d,
        "empty-id",
        &edit(|v| v["objects"][2]["id"] = json!("")),
        "objects[2].id must not be empty",
    );
    expect_bad(
        &d,
        "huge-number",
        &edit(|v| v["objects"][1]["pos"] = json!([1.0, 1.0]))
            .replace("[\n        1.0,", "[\n        1e999,"),
        "invalid scene JSON",
    );
    expect_bad(
        &d,
        "zero-radius",
        &edit(|v| v["objects"][1]["radius"] = json!(0.0)),
        "objects[1].radius (object 'o1') must be > 0",
    );
    expect_bad(
        &d,
        "neg-radius",
        &edit(|v| v["objects"][2]["radius"] = json!(-0.01)),
        "objects[2].radius (object 'o2') must be > 0",
    );
    expect_bad(
        &d,
        "gripper-radius",
        &edit(|v| v["gripper"]["radius"] = json!(0.0)),
        "gripper.radius must be > 0",
    );
    expect_bad(
        &d,
        "off-table",
        &edit(|v| v["objects"][2]["pos"] = json!([0.01, 0.3])),
        "object 'o2'",
    );
    expect_bad(
        &d,
        "off-table-far",
        &edit(|v| v["objects"][2]["pos"] = json!([0.3, 0.49])),
        "not fully on the",
    );
    expect_bad(
        &d,
        "overlap",
        &edit(|v| v["objects"][1]["pos"] = json!([0.25, 0.25])),
        "objects 'target' and 'o1' overlap",
    );
    expect_bad(
        &d,
        "no-open",
        &edit(|v| v["table"]["open"] = json!([])),
        "table.open is empty",
    );
    expect_bad(
        &d,
        "unknown-side",
        &edit(|v| v["table"]["open"] = json!(["front"])),
        "unknown variant `front`",
    );
    expect_bad(
        &d,
        "dup-side",
        &edit(|v| v["table"]["open"] = json!(["bottom", "bottom"])),
        "lists side 'bottom' twice",
    );
    expect_bad(
        &d,
        "home-inside",
        &edit(|v| v["gripper"]["home"] = json!([0.25, 0.1])),
        "is on or inside the table",
    );
    expect_bad(
        &d,
        "home-walled",
        &edit(|v| v["gripper"]["home"] = json!([0.25, 0.6])),
        "not beyond an open side",
    );
    expect_bad(
        &d,
        "home-collides",
        &edit(|v| {
            v["objects"][2]["pos"] = json!([0.25, 0.03]);
            v["gripper"]["home"] = json!([0.25, -0.01]);
        }),
        "collides with object 'o2'",
    );
    expect_bad(
        &d,
        "table-width",
        &edit(|v| v["table"]["width"] = json!(-1.0)),
        "table.width must be > 0",
    );
    expect_bad(
        &d,
        "missing-field",
        &edit(|v| {
            v["objects"][1].as_object_mut().unwrap().remove("radius");
        }),
        "object 'o1' has neither \"radius\" nor \"shape\"",
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn usage_errors_exit_2() {
    let o = run(&["plan", &scene("paper-fig2.json"), "--planner", "magic"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("invalid value 'magic'"), "{e}");
    assert!(
        e.contains("[possible values: min-rearrange, baseline, exact, resilient, all]"),
        "every planner is listed: {e}"
    );
    let o = run(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["gen", "--seed", "1", "--obstacles", "9", "--table", "0.5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected W,D"));
}

/// `plan --json`'s keys for the plan itself (then `plan_time_us`).
const PLAN_KEYS: [&str; 6] = [
    "planner",
    "relocations",
    "path",
    "hops",
    "path_length",
    "clearance",
];

/// `plan --json`'s keys for the analyses, absent under `--no-analyses`.
const ANALYSIS_KEYS: [&str; 3] = ["predicted_collisions", "feasible", "analysis_time_us"];

#[test]
fn plan_json_has_the_documented_keys() {
    let o = run(&[
        "plan",
        &scene("paper-fig2.json"),
        "--planner",
        "all",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let arr = v.as_array().expect("an array for all");
    assert_eq!(arr.len(), PLANNERS);
    let keys: Vec<&str> = PLAN_KEYS
        .iter()
        .chain(&["plan_time_us"])
        .chain(&ANALYSIS_KEYS)
        .copied()
        .collect();
    for p in arr {
        let obj = p.as_object().unwrap();
        let mut got: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
        got.sort();
        let mut want = keys.clone();
        want.sort();
        assert_eq!(got, want);
        let path = p["path"].as_array().unwrap();
        assert_eq!(path[0], json!([0.5, -0.05]), "path starts at home");
        assert!(p["path_length"].as_f64().unwrap() > 0.0);
        // The paper's planners keep the default on Fig. 2; the exact planner's minimum set
        // may leave only a narrower gap (it takes the ladder's largest that fits).
        let c = p["clearance"].as_f64().unwrap();
        if ["min-rearrange", "baseline"].contains(&p["planner"].as_str().unwrap()) {
            assert_eq!(c, 0.003, "Fig. 2 has room for the default");
        } else {
            assert!((0.0..=0.003).contains(&c), "{c}");
        }
        for c in p["predicted_collisions"].as_array().unwrap() {
            assert!(c["id"].is_string(), "{c}");
            let stage = c["stage"].as_str().unwrap();
            assert!(
                ["approach", "carry_out", "final_fetch"].contains(&stage),
                "{c}"
            );
        }
    }
    assert_eq!(arr[0]["planner"], "min-rearrange");
    assert_eq!(arr[1]["planner"], "baseline");
    assert_eq!(arr[0]["relocations"].as_array().unwrap().len(), 2);
    assert_eq!(arr[1]["relocations"].as_array().unwrap().len(), 5);
    // The prediction is of the motion asked for: min-rearrange and exact relocate the same
    // two objects and, routed, execute alike (none predicted); min-rearrange's centroid path,
    // followed in paper motion, runs into five.
    assert_eq!(arr[0]["predicted_collisions"], json!([]));
    let paper = run(&[
        "plan",
        &scene("paper-fig2.json"),
        "--motion",
        "paper",
        "--json",
    ]);
    let v: Value = serde_json::from_str(&stdout(&paper)).unwrap();
    assert_eq!(
        v["predicted_collisions"].as_array().unwrap().len(),
        5,
        "{v}"
    );
    assert_eq!(v["feasible"], json!(true));
    // A single planner prints an object.
    let o = run(&[
        "plan",
        &scene("paper-fig1-shelf.json"),
        "--planner",
        "baseline",
        "--json",
    ]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["relocations"], json!(["c2r0", "c2r1", "c2r2", "c2r3"]));
}

#[test]
fn plan_without_analyses_prints_the_same_plans_and_no_analysis_keys() {
    let fig2 = scene("paper-fig2.json");
    let json = |extra: &[&str]| -> Vec<Value> {
        let mut args = vec!["plan", fig2.as_str(), "--planner", "all", "--json"];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        v.as_array().expect("an array for all").clone()
    };
    let (with, without) = (json(&[]), json(&["--no-analyses"]));
    assert_eq!(without.len(), PLANNERS);
    for (a, b) in with.iter().zip(&without) {
        for k in ANALYSIS_KEYS {
            assert!(b.get(k).is_none(), "{k} in {b}");
        }
        for k in PLAN_KEYS {
            assert_eq!(a[k], b[k], "{k}");
        }
        assert!(b["plan_time_us"].is_u64());
    }
    let o = run(&["plan", &fig2, "--no-analyses"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = stdout(&o).lines().nth(1).unwrap().to_string();
    assert!(
        line.starts_with("min-rearrange  relocate 2 [o13, o3]"),
        "{line}"
    );
    assert!(
        !line.contains("predicted") && !line.contains("feasible"),
        "{line}"
    );
    // The analyses' motion means nothing without them: a usage error.
    let o = run(&["plan", &fig2, "--no-analyses", "--motion", "paper"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
}

#[test]
fn plan_summary_is_readable() {
    let o = run(&["plan", &scene("paper-fig1-shelf.json"), "--planner", "all"]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("min-rearrange  relocate 2 [c0r4, c1r4]"), "{s}");
    assert!(
        s.contains("baseline       relocate 4 [c2r0, c2r1, c2r2, c2r3]"),
        "{s}"
    );
}

#[test]
fn validate_prints_one_line() {
    let o = run(&["validate", &scene("paper-fig2.json")]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert_eq!(s.lines().count(), 1);
    assert!(
        s.starts_with("ok: paper-fig2 (29 objects, target 'target'"),
        "{s}"
    );
}

/// The unit scene with a box and a polygon, written into `d`.
fn shaped_scene(d: &Path) -> PathBuf {
    let shaped = edit(|v| {
        v["objects"][1] = json!({ "id": "b1", "pos": [0.25, 0.2], "shape": { "box": { "size": [0.1, 0.02], "angle": 0.4 } } });
        v["objects"][2] = json!({ "id": "p1", "pos": [0.12, 0.3], "shape": { "polygon": { "vertices": [[-0.02, -0.02], [0.03, -0.01], [0.0, 0.03]] } } });
    });
    let p = d.join("shaped.json");
    std::fs::write(&p, &shaped).unwrap();
    p
}

/// Boxes and polygons: `validate` checks them exactly; `run` executes and records them
/// (the same bytes twice, verified), `render` draws them; `--replan` refuses them in one
/// line.
#[test]
fn boxes_and_polygons_validate_run_and_render() {
    let d = tmpdir("shapes");
    let p = shaped_scene(&d);
    let path = p.to_str().unwrap();
    let o = run(&["validate", path]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "ok: unit (3 objects, target 'target', table 0.5 x 0.5 m, open: bottom, gripper radius 0.02 m); \
         1 box and 1 polygon (every planner plans them; --replan takes discs only so far)\n"
    );
    // `run --mcap`: an episode per planner that plans, recorded; the same bytes twice.
    let mcap = d.join("rec.mcap");
    let args = ["run", path, "--mcap", mcap.to_str().unwrap(), "--json"];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["metrics"]["success"], true, "{v}");
    let first = std::fs::read(&mcap).unwrap();
    assert!(run(&args).status.success());
    assert_eq!(first, std::fs::read(&mcap).unwrap());
    let o = run(&["verify", mcap.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.join("fig.svg");
    let o = run(&["render", path, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    // The title's words, across the lines it is wrapped into.
    let words: Vec<&str> = (svg.split("</text>"))
        .filter_map(|t| t.rsplit('>').next())
        .flat_map(str::split_whitespace)
        .collect();
    assert!(
        words
            .join(" ")
            .contains("collisions not predicted on boxes and polygons"),
        "{words:?}"
    );
    let o = run(&["run", path, "--replan"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: --replan: replanning takes discs only; scene 'unit' holds boxes or polygons\n"
    );
}

/// `plan` plans boxes and polygons with every planner (JSON too), and generated shapes.
#[test]
fn boxes_and_polygons_plan_with_every_planner_and_generate() {
    let d = tmpdir("shapes-plan");
    let p = shaped_scene(&d);
    let path = p.to_str().unwrap();
    let o = run(&["plan", path, "--planner", "all"]);
    let (out, err) = (stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        out.starts_with("scene 'unit': 2 obstacles + target 'target'"),
        "{out}"
    );
    assert!(
        out.contains("\nmin-rearrange  relocate ") && out.contains("\nbaseline       relocate "),
        "{out}"
    );
    assert_eq!(out.matches("  feasible  (plan ").count(), 4, "{out}");
    assert!(
        out.contains("\nexact          relocate ") && out.contains("\nresilient      relocate "),
        "{out}"
    );
    let o = run(&["plan", path, "--planner", "baseline", "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["planner"], "baseline");
    assert!(v["plan_time_us"].is_u64() && v["feasible"] == true, "{v}");
    assert!(v.get("predicted_collisions").is_none(), "{v}");
    // Generated shapes: the same bytes twice, valid, planned.
    for family in ["boxes", "polygons", "mixed"] {
        let args = ["gen", "--seed", "3", "--obstacles", "9", "--shapes", family];
        let (a, b) = (run(&args), run(&args));
        assert!(a.status.success(), "{family}: {}", stderr(&a));
        assert_eq!(a.stdout, b.stdout, "{family}: not deterministic");
        let p = d.join(format!("gen-{family}.json"));
        std::fs::write(&p, &a.stdout).unwrap();
        let o = run(&["validate", p.to_str().unwrap()]);
        assert!(
            stdout(&o).starts_with(&format!("ok: gen-paper-s3-n9-{family} (10 objects")),
            "{}",
            stdout(&o)
        );
        let o = run(&["plan", p.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stdout(&o).contains("min-rearrange  relocate "),
            "{}",
            stdout(&o)
        );
    }
}

/// Shape faults name the field, in one line.
#[test]
fn shape_faults_name_the_field() {
    let d = tmpdir("shape-faults");
    let o = run(&[
        "gen",
        "--seed",
        "3",
        "--obstacles",
        "9",
        "--shapes",
        "ellipses",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o)
        .contains("unknown shapes 'ellipses' (expected one of: discs, boxes, polygons, mixed)"));
    expect_bad(
        &d,
        "clockwise",
        &edit(
            |v| v["objects"][2] = json!({ "id": "p", "pos": [0.12, 0.3], "shape": { "polygon": { "vertices": [[0, 0], [0, 0.02], [0.02, 0]] } } }),
        ),
        "objects[2].shape.polygon.vertices (object 'p') run clockwise; list them counter-clockwise",
    );
    expect_bad(
        &d,
        "box-overlap",
        &edit(|v| {
            v["objects"][1] = json!({ "id": "b", "pos": [0.25, 0.28], "shape": { "box": { "size": [0.1, 0.02] } } })
        }),
        "objects 'target' and 'b' overlap physically (by 0.0",
    );
    expect_bad(
        &d,
        "radius-and-shape",
        &edit(|v| v["objects"][1]["shape"] = json!({ "disc": { "radius": 0.02 } })),
        "object 'o1' has both \"radius\" and \"shape\"",
    );
    expect_bad(
        &d,
        "unknown-shape",
        &edit(|v| {
            v["objects"][1] = json!({ "id": "x", "pos": [0.25, 0.2], "shape": { "ellipse": {} } })
        }),
        "invalid scene JSON: objects[1].shape: unknown variant `ellipse`",
    );
}

#[test]
fn gen_is_deterministic_and_matches_committed_scenes() {
    for (seed, n, file) in [("1", "9", "gen-s1-n9.json"), ("5", "30", "gen-s5-n30.json")] {
        let args = ["gen", "--preset", "ring", "--seed", seed, "--obstacles", n];
        let (a, b) = (run(&args), run(&args));
        assert!(a.status.success());
        assert_eq!(a.stdout, b.stdout);
        let committed = std::fs::read(root().join("scenes").join(file)).unwrap();
        assert_eq!(
            a.stdout, committed,
            "{file} drifted: regenerate with declutter gen --preset ring --seed {seed} --obstacles {n}"
        );
    }
    let args = "gen --preset paper --seed 2 --obstacles 9 --shapes mixed";
    let o = run(&args.split(' ').collect::<Vec<_>>());
    let committed = std::fs::read(root().join("scenes/gen-paper-s2-n9-mixed.json")).unwrap();
    assert_eq!(
        o.stdout, committed,
        "drifted: regenerate with declutter {args}"
    );
}

#[test]
fn gen_writes_atomically_and_reports_unwritable_paths() {
    let d = tmpdir("gen");
    let out = d.join("s.json");
    let o = run(&[
        "gen",
        "--seed",
        "3",
        "--obstacles",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = run(&["validate", out.to_str().unwrap()]);
    assert!(v.status.success());
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "temporary file left behind: {names:?}");
    let bad = d.join("no/such/dir/s.json");
    let o = run(&[
        "gen",
        "--seed",
        "3",
        "--obstacles",
        "12",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
    assert!(!bad.exists());
    // Impossible parameters: exit 2, clear message.
    let o = run(&[
        "gen",
        "--seed",
        "3",
        "--obstacles",
        "2000",
        "--preset",
        "ring",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot generate scene"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn schema_command_matches_committed_schema() {
    let o = run(&["schema"]);
    assert!(o.status.success());
    let committed = std::fs::read_to_string(root().join("scenes/scene.schema.json")).unwrap();
    assert_eq!(
        stdout(&o),
        committed,
        "regenerate with: cargo run -- schema > scenes/scene.schema.json"
    );
}

#[test]
fn run_prints_table_two_rows_and_is_deterministic_across_processes() {
    let a = run(&[
        "run",
        &scene("gen-s1-n9.json"),
        "--planner",
        "all",
        "--json",
    ]);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = run(&[
        "run",
        &scene("gen-s1-n9.json"),
        "--planner",
        "all",
        "--json",
    ]);
    let (va, vb): (Value, Value) = (
        serde_json::from_str(&stdout(&a)).unwrap(),
        serde_json::from_str(&stdout(&b)).unwrap(),
    );
    let arr = va.as_array().unwrap();
    assert_eq!(arr.len(), PLANNERS);
    for (x, y) in arr.iter().zip(vb.as_array().unwrap()) {
        assert_eq!(
            x["metrics"], y["metrics"],
            "metrics differ between processes"
        );
        assert_eq!(x["events"], y["events"]);
        for k in [
            "relocated",
            "collisions",
            "a_plus_b",
            "task_time",
            "success",
            "digest",
            "travel",
        ] {
            assert!(x["metrics"].get(k).is_some(), "missing metrics.{k}");
        }
        assert!(x["plan_time_us"].is_u64());
        assert_eq!(x["metrics"]["success"], true);
    }
    let t = run(&["run", &scene("paper-fig1-shelf.json"), "--planner", "all"]);
    let s = stdout(&t);
    assert!(
        s.contains("min-rearrange") && s.contains("baseline") && s.contains("A+B"),
        "{s}"
    );
}

#[test]
fn run_rejects_bad_configs_with_exit_2() {
    let d = tmpdir("cfg");
    let bad = d.join("c.json");
    std::fs::write(&bad, r#"{ "grasp_tim": 1 }"#).unwrap();
    let o = run(&[
        "run",
        &scene("gen-s1-n9.json"),
        "--config",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown field `grasp_tim`"),
        "{}",
        stderr(&o)
    );
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    let toml = d.join("c.toml");
    std::fs::write(&toml, "grasp_time = 1.0\nrelease_time = 1.0\n").unwrap();
    let o = run(&[
        "run",
        &scene("gen-s1-n9.json"),
        "--config",
        toml.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["metrics"]["task_time"].as_f64().unwrap() < 50.0);
    let o = run(&[
        "run",
        &scene("gen-s1-n9.json"),
        "--config",
        d.join("missing.toml").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn run_motion_modes_and_replanning() {
    let fig2 = scene("paper-fig2.json");
    let o = run(&["run", &fig2, "--motion", "sideways"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown motion 'sideways'"),
        "{}",
        stderr(&o)
    );
    // The default is routed motion; `--motion paper` reproduces the paper's experiment
    // (two collisions on Fig. 2, both while fetching the target); the motion and `--replan` are
    // reported in the metrics, with B split by stage.
    let o = run(&["run", &fig2, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["metrics"]["motion"], "routed");
    assert_eq!(v["metrics"]["collisions"], 0);
    let o = run(&["run", &fig2, "--motion", "paper", "--json"]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["metrics"]["motion"], "paper");
    assert_eq!(v["metrics"]["collisions"], 2);
    assert_eq!(v["metrics"]["collisions_by_stage"]["final_fetch"], 2);
    let o = run(&["run", &fig2, "--replan", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let m = &v["metrics"];
    assert_eq!(m["motion"], "routed");
    assert_eq!(m["replans"], m["relocated"]);
    let by = &m["collisions_by_stage"];
    let sum: u64 = ["approach", "carry_out", "final_fetch"]
        .iter()
        .map(|k| by[*k].as_u64().unwrap())
        .sum();
    assert_eq!(sum, m["collisions"].as_u64().unwrap());
    let replans = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "replan")
        .count();
    assert_eq!(json!(replans), m["replans"]);
    // The table shows the motion and the stages.
    let o = run(&["run", &fig2, "--planner", "all", "--motion", "routed"]);
    let s = stdout(&o);
    assert!(s.contains("B in/out/fetch"), "{s}");
    assert!(
        s.lines().filter(|l| l.contains(" routed ")).count() == PLANNERS,
        "{s}"
    );
}

/// A fresh directory (`tmpdir(tag)`) with a recording of every planner on `gen-s2-n9`
/// (`run --planner all --mcap DIR`), which must succeed.
fn record_every_planner(tag: &str) -> std::path::PathBuf {
    let d = tmpdir(tag);
    let o = run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--planner",
        "all",
        "--mcap",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    d
}

#[test]
fn run_records_mcap_and_replay_summarises_it() {
    let d = record_every_planner("mcap");
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = declutter::plan::PlannerKind::ALL
        .iter()
        .map(|k| format!("gen-s2-n9-{}.mcap", k.name()))
        .collect();
    want.sort();
    assert_eq!(names, want);
    let f = d.join("gen-s2-n9-baseline.mcap");
    let r = run(&["replay", f.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let s = stdout(&r);
    for needle in [
        "planner: baseline",
        "seed: 2",
        "/scene",
        "foxglove.SceneUpdate",
        "/events",
        "foxglove.Log",
        "/metrics",
        "final metrics: A = 2",
    ] {
        assert!(s.contains(needle), "missing '{needle}' in:\n{s}");
    }
    // A single planner writes the named file; recording twice gives the same bytes.
    let one = d.join("one.mcap");
    let two = d.join("two.mcap");
    assert!(run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--mcap",
        one.to_str().unwrap()
    ])
    .status
    .success());
    assert!(run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--mcap",
        two.to_str().unwrap()
    ])
    .status
    .success());
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    // Unwritable path: exit 2, nothing written.
    let bad = d.join("no/such/dir/x.mcap");
    let o = run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--mcap",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot create"), "{}", stderr(&o));
    // A directory where one planner's file goes: one line naming the path once.
    let o = run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--mcap",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.matches(d.to_str().unwrap()).count(), 1, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // Not an MCAP file.
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    let o = run(&["replay", junk.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn clearance_option_reaches_the_planner_and_is_validated() {
    let fig2 = scene("paper-fig2.json");
    for bad in ["-0.001", "nan", "inf", "wide"] {
        let o = run(&["plan", &fig2, "--clearance", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(stderr(&o).contains("--clearance"), "{bad}: {}", stderr(&o));
    }
    // 0 gives the paper's tangent path; the default keeps 3 mm where it can.
    let o = run(&["plan", &fig2, "--clearance", "0", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tangent: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(tangent["clearance"], json!(0.0));
    let o = run(&["plan", &fig2, "--json"]);
    let wide: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(wide["clearance"], json!(0.003));
    assert!(wide["path_length"].as_f64() > tangent["path_length"].as_f64());
    // `run --clearance` sets the routed moves' clearance too.
    let o = run(&["run", &fig2, "--clearance", "0.001", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["metrics"]["min_clearance"].as_f64().unwrap() <= 0.001);
}

#[test]
fn experiment_writes_rows_and_a_summary_and_refuses_bad_arguments() {
    let d = tmpdir("experiment");
    let out = d.join("run");
    let o = run(&[
        "experiment",
        "--seeds",
        "0..6",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("paper Table IIb"), "{}", stdout(&o));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 * PLANNERS);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["planners"][0]["episodes"], 6);
    assert!(out.join("summary.md").exists());
    // Run again: everything is there already, the files do not change.
    let o = run(&[
        "experiment",
        "--seeds",
        "0..6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("episodes.csv")).unwrap(),
        csv
    );
    // Other arguments into the same directory, and bad arguments: exit 2, nothing written.
    let o = run(&[
        "experiment",
        "--seeds",
        "0..7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("other arguments (seed_end)"),
        "{}",
        stderr(&o)
    );
    let fresh = d.join("fresh");
    for bad in [
        &["--seeds", "5..5"][..],
        &["--seeds", "9..3"],
        &["--shard", "0/2"],
        &["--shard", "3/2"],
        &["--planners", "nope"],
        &["--preset", "nope"],
    ] {
        let mut args = vec!["experiment", "--out", fresh.to_str().unwrap()];
        args.extend_from_slice(bad);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert_eq!(stderr(&o).trim().lines().count().min(1), 1);
        assert!(!fresh.exists(), "{bad:?} wrote something");
    }
    // The rows name their preset; plan times are filled in only when asked for.
    let rows = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    let first: Value = serde_json::from_str(rows.lines().next().unwrap()).unwrap();
    assert_eq!(first["preset"], "paper");
    assert_eq!(first["plan_time_us"], Value::Null);
    let timed = d.join("timed");
    let o = run(&[
        "experiment",
        "--seeds",
        "0..2",
        "--preset",
        "ring",
        "--time-plans",
        "--out",
        timed.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = std::fs::read_to_string(timed.join("episodes.jsonl")).unwrap();
    for line in rows.lines() {
        let r: Value = serde_json::from_str(line).unwrap();
        assert_eq!(r["preset"], "ring");
        assert!(
            r["plan_time_us"].as_f64().is_some_and(|t| t > 0.0),
            "{line}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn gen_presets_are_named_and_checked() {
    let paper = run(&["gen", "--seed", "4", "--obstacles", "9"]);
    assert!(paper.status.success(), "{}", stderr(&paper));
    let doc: Value = serde_json::from_str(&stdout(&paper)).unwrap();
    assert_eq!(doc["name"], "gen-paper-s4-n9");
    assert_eq!(doc["table"]["width"], json!(0.173));
    let explicit = run(&[
        "gen",
        "--seed",
        "4",
        "--obstacles",
        "9",
        "--preset",
        "paper",
    ]);
    assert_eq!(explicit.stdout, paper.stdout);
    let o = run(&[
        "gen",
        "--seed",
        "4",
        "--obstacles",
        "9",
        "--preset",
        "dense",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown preset 'dense' (expected one of: paper, ring)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn render_writes_the_committed_figure_and_refuses_bad_arguments() {
    let d = tmpdir("render");
    let out = d.join("fig2.svg");
    let o = run(&[
        "render",
        &scene("paper-fig2.json"),
        "--planner",
        "all",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(root().join("docs/figures/paper-fig2.svg")).unwrap(),
        "regenerate with: declutter render scenes/paper-fig2.json --planner all -o docs/figures/paper-fig2.svg"
    );
    // An unknown planner or an unwritable path: exit 2, one line, no file.
    let bad = d.join("no/such/dir/fig.svg");
    for (args, want) in [
        (
            vec!["--planner", "magic", "-o", out.to_str().unwrap()],
            "invalid value 'magic'",
        ),
        (vec!["-o", bad.to_str().unwrap()], "cannot write"),
    ] {
        let fig2 = scene("paper-fig2.json");
        let mut all = vec!["render", fig2.as_str()];
        all.extend(args);
        let o = run(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}");
        assert!(stderr(&o).contains(want), "{}", stderr(&o));
    }
    assert!(!bad.exists());
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "left behind: {names:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sweep_planner_writes_a_csv_and_a_plot() {
    let d = tmpdir("sweep-planner");
    let o = run(&[
        "sweep-planner",
        "--sizes",
        "10,20",
        "--reps",
        "2",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("planner-times.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * PLANNERS, "{csv}");
    let svg = std::fs::read_to_string(d.join("planner-times.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("paper, Table I"));
    for bad in [
        &["--sizes", "10,x"][..],
        &["--sizes", "0"],
        &["--reps", "0"],
    ] {
        let mut args = vec!["sweep-planner", "--out", d.to_str().unwrap()];
        args.extend_from_slice(bad);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_missing_scene_file_names_its_cause_once() {
    let o = run(&["validate", "/nonexistent/scene.json"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(e.contains("/nonexistent/scene.json"), "{e}");
    assert_eq!(e.matches("os error 2").count(), 1, "{e}");
}

#[test]
fn strict_runs_exit_3_when_an_episode_fails() {
    let d = tmpdir("strict");
    let cfg = d.join("short.json");
    std::fs::write(&cfg, r#"{ "time_limit": { "fixed": 5 } }"#).unwrap();
    let s = scene("gen-s1-n9.json");
    let base = ["run", s.as_str(), "--config", cfg.to_str().unwrap()];
    let o = run(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("FAILED"), "{}", stdout(&o));
    let o = run(&[&base[..], &["--strict"]].concat());
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stdout(&o).contains("FAILED"), "the table is still printed");
    assert!(
        stderr(&o).contains("--strict: 1 of 1 episodes failed"),
        "{}",
        stderr(&o)
    );
    let ok = run(&["run", s.as_str(), "--strict"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let out = d.join("exp");
    let o = run(&[
        "experiment",
        "--seeds",
        "0..2",
        "--config",
        cfg.to_str().unwrap(),
        "--strict",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        out.join("summary.md").exists(),
        "the files are still written"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn gen_table_auto_grows_the_ring_table_and_full_tables_say_so() {
    let o = run(&[
        "gen",
        "--preset",
        "ring",
        "--seed",
        "1",
        "--obstacles",
        "200",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`gen --table auto`"), "{}", stderr(&o));
    let o = run(&[
        "gen",
        "--preset",
        "ring",
        "--seed",
        "1",
        "--obstacles",
        "200",
        "--table",
        "auto",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(doc["table"]["width"].as_f64().unwrap() > 1.0);
}

#[test]
fn a_planner_that_cannot_plan_does_not_stop_the_others() {
    let d = tmpdir("too-large");
    let s = d.join("big.json");
    let o = run(&[
        "gen",
        "--preset",
        "ring",
        "--table",
        "auto",
        "--seed",
        "2",
        "--obstacles",
        "2000",
        "--out",
        s.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["plan", s.to_str().unwrap(), "--planner", "all"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = stdout(&o);
    for k in ["min-rearrange", "baseline"] {
        assert!(
            out.lines()
                .any(|l| l.starts_with(k) && l.contains("relocate")),
            "{out}"
        );
    }
    let err = stderr(&o);
    assert!(
        err.contains("exact          no plan: ") && err.contains("past its budget"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_experiment_killed_with_sigkill_resumes_to_the_uninterrupted_files() {
    let d = tmpdir("sigkill");
    let (cut, whole) = (d.join("cut"), d.join("whole"));
    let args = |out: &std::path::Path| -> Vec<String> {
        [
            "experiment",
            "--seeds",
            "0..100",
            "--planners",
            "min-rearrange,baseline",
            "--jobs",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let mut child = bin()
        .args(args(&cut))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for some rows (and not all of them), then SIGKILL.
    let rows = || {
        std::fs::read_to_string(cut.join("episodes.jsonl"))
            .map(|s| s.lines().count())
            .unwrap_or(0)
    };
    let start = std::time::Instant::now();
    while rows() < 64 && start.elapsed() < std::time::Duration::from_secs(120) {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run finished before the kill: the test proves nothing"
    );
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(
        status.signal(),
        Some(9),
        "not killed by SIGKILL: {status:?}"
    );
    let at_kill = rows();
    assert!(at_kill >= 64, "no rows were written before the kill");
    assert!(at_kill < 200, "every row was written before the kill");
    assert!(
        !cut.join("summary.json").exists(),
        "the killed run wrote its summary: it had finished"
    );
    let resumed = bin().args(args(&cut)).output().unwrap();
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let fresh = bin().args(args(&whole)).output().unwrap();
    assert!(fresh.status.success(), "{}", stderr(&fresh));
    for f in [
        "episodes.csv",
        "episodes.jsonl",
        "manifest.json",
        "summary.json",
    ] {
        assert_eq!(
            std::fs::read(cut.join(f)).unwrap(),
            std::fs::read(whole.join(f)).unwrap(),
            "{f} differs after a kill at {at_kill} rows"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Run the binary with its files limited to `kib` KiB each (`ulimit -f`, with SIGXFSZ
/// ignored so that a write past the limit fails with EFBIG, as on a full disk).
fn run_with_file_limit(kib: u64, args: &[&str]) -> Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!("trap '' XFSZ; ulimit -f {kib}; exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_declutter"))
        .args(args)
        .output()
        .expect("bash runs")
}

/// The names in `dir`, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_full_disk_leaves_no_partial_file_and_prints_one_line() {
    let d = tmpdir("full");
    let (s9, fig2) = (scene("gen-s1-n9.json"), scene("paper-fig2.json"));
    let out = |name: &str| d.join(name).display().to_string();
    let (scene_out, mcap_out, svg_out) = (out("big.json"), out("run.mcap"), out("fig.svg"));
    let cases: [Vec<&str>; 3] = [
        vec![
            "gen",
            "--seed",
            "1",
            "--obstacles",
            "400",
            "--table",
            "auto",
            "--out",
            &scene_out,
        ],
        vec!["run", &s9, "--planner", "baseline", "--mcap", &mcap_out],
        vec!["render", &fig2, "--planner", "all", "-o", &svg_out],
    ];
    for args in &cases {
        let o = run_with_file_limit(4, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains("cannot") && e.contains("File too large"), "{e}");
        assert!(names_in(&d).is_empty(), "{args:?} left {:?}", names_in(&d));
        // With room, the same command writes its file.
        assert!(run(args).status.success(), "{args:?}");
        assert_eq!(names_in(&d).len(), 1, "{:?}", names_in(&d));
        for n in names_in(&d) {
            std::fs::remove_file(d.join(n)).unwrap();
        }
    }
    // An experiment that runs out of room stops with one line; run again with room it
    // resumes, and its files equal an uninterrupted run's.
    let (cut, whole) = (out("cut"), out("whole"));
    let exp = |dir: &str| {
        vec![
            "experiment",
            "--seeds",
            "0..40",
            "--planners",
            "baseline",
            "--out",
            dir.to_string().leak(),
        ]
    };
    let o = run_with_file_limit(4, &exp(&cut));
    assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(e.contains("File too large"), "{e}");
    assert!(run(&exp(&cut)).status.success());
    assert!(run(&exp(&whole)).status.success());
    for f in [
        "episodes.csv",
        "episodes.jsonl",
        "summary.json",
        "summary.md",
        "manifest.json",
    ] {
        let (a, b) = (Path::new(&cut).join(f), Path::new(&whole).join(f));
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "{f} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_closed_stdout_ends_every_printing_command_quietly() {
    let (fig2, s9) = (scene("paper-fig2.json"), scene("gen-s1-n9.json"));
    let d = tmpdir("pipe");
    let rec = d.join("r.mcap");
    let rec_s = rec.to_str().unwrap();
    assert!(run(&["run", &s9, "--mcap", rec_s]).status.success());
    let commands: [&[&str]; 9] = [
        &["plan", &fig2, "--json"],
        &["plan", &fig2, "--planner", "all"],
        &["run", &s9],
        &[
            "gen",
            "--preset",
            "ring",
            "--seed",
            "1",
            "--obstacles",
            "30",
        ],
        &["schema"],
        &["layout"],
        &["validate", &fig2],
        &["replay", rec_s],
        &[
            "sweep-planner",
            "--sizes",
            "10",
            "--reps",
            "1",
            "--out",
            d.to_str().unwrap(),
        ],
    ];
    for args in commands {
        // The reader is gone before the command writes: every write fails with EPIPE.
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader);
        let o = bin()
            .args(args)
            .stdout(writer)
            .output()
            .expect("binary runs");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(o.stderr.is_empty(), "{args:?}: {}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn verify_finds_fresh_recordings_identical_and_says_when_one_differs() {
    use declutter::plan::Planner;
    let d = record_every_planner("verify");
    let files: Vec<String> = ["min-rearrange", "baseline", "exact", "resilient"]
        .iter()
        .map(|k| d.join(format!("gen-s2-n9-{k}.mcap")).display().to_string())
        .collect();
    let mut args = vec!["verify"];
    args.extend(files.iter().map(String::as_str));
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.matches(": identical (").count(), PLANNERS, "{out}");

    // Recorded without digests: cannot be verified (exit 2, one line).
    let none = d.join("none");
    std::fs::create_dir_all(&none).unwrap();
    let o = run(&[
        "run",
        &scene("gen-s2-n9.json"),
        "--digest-every",
        "0",
        "--mcap",
        none.join("x.mcap").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["verify", none.join("x.mcap").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("has no state digests"),
        "{}",
        stderr(&o)
    );
    assert_eq!(stderr(&o).trim().lines().count(), 1);

    // A recording whose stored config is not the one that ran: exit 1, where and what.
    let s = declutter::geom::Scene::from_path(scene("gen-s2-n9.json")).unwrap();
    let plan = declutter::plan::PlannerKind::Baseline.plan(&s).unwrap();
    let ran = declutter::sim::SimConfig::default();
    let stored = declutter::sim::SimConfig {
        grasp_time: ran.grasp_time + 0.5,
        ..ran.clone()
    };
    let path = d.join("edited.mcap");
    let opts = declutter::record::RecordOptions::default();
    let mut rec = declutter::record::Recorder::create(&path, &s, &plan, &stored, opts).unwrap();
    let ep = declutter::sim::run_episode(&s, &plan, &ran, &mut rec);
    rec.finish(&ep).unwrap();
    let o = run(&["verify", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("differs at step"), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("1 of 1 recordings differ"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn experiment_writes_an_ompl_log_and_export_a_planner_arena_database() {
    let d = tmpdir("arena");
    let exp = d.join("exp");
    let log = d.join("exp.log");
    let o = run(&[
        "experiment",
        "--seeds",
        "0..3",
        "--planners",
        "min-rearrange,exact",
        "--out",
        exp.to_str().unwrap(),
        "--ompl-log",
        log.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.starts_with("declutter version ") && text.contains("\n2 planners\n"));
    assert!(exp.join("machine.json").exists());
    let db = d.join("arena.db");
    let o = run(&[
        "export",
        exp.to_str().unwrap(),
        "--sqlite",
        db.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("1 experiments, 6 runs"),
        "{}",
        stdout(&o)
    );
    // A directory that holds no experiment: one line, exit 2, no database.
    let bad = d.join("bad.db");
    let o = run(&[
        "export",
        d.join("none").to_str().unwrap(),
        "--sqlite",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("manifest.json"), "{}", stderr(&o));
    assert_eq!(stderr(&o).trim().lines().count(), 1);
    assert!(!bad.exists());
}

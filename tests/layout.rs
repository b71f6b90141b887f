//! The Foxglove layout: the committed file is what `declutter layout` prints, and the
//! camera of the committed layout and of each scene's fitted layout shows that table whole
//! (its view bounds checked against the table and walls for panels of several shapes).

mod common;

use common::{committed_scene_files, load_scene, root, tmpdir};
use declutter::record::layout::{Camera, GENERIC_VIEW, MIN_ASPECT};
use declutter::record::view::View;
use declutter::sim::SimConfig;
use serde_json::Value;
use std::process::Command;

fn declutter(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_declutter"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The 3D panel's camera and display frame in a layout.
fn camera_of(layout: &Value) -> (f64, &str, bool) {
    let panel = &layout["configById"]["3D!declutter"];
    let cam = &panel["cameraState"];
    assert_eq!(cam["targetOffset"], serde_json::json!([0, 0, 0]));
    assert_eq!(cam["thetaOffset"], 0);
    (
        cam["distance"].as_f64().unwrap(),
        panel["followTf"].as_str().unwrap(),
        cam["perspective"].as_bool().unwrap(),
    )
}

/// The width and depth of what a recording of `name` frames: table, walls, home, bin, legend.
fn footprint(name: &str) -> (f64, f64) {
    let b = View::new(&load_scene(name), &SimConfig::default()).bounds;
    (b.width(), b.depth())
}

/// Whether a top-down view `distance` tall, centred on the view, shows it whole in panels
/// of every shape from [`MIN_ASPECT`] to 2.5.
fn holds(distance: f64, footprint: (f64, f64)) -> bool {
    [MIN_ASPECT, 1.3, 1.8, 2.5].iter().all(|&aspect| {
        let (hw, hh) = Camera { distance }.half_extent(aspect);
        footprint.0 / 2.0 <= hw && footprint.1 / 2.0 <= hh
    })
}

#[test]
fn the_committed_layout_is_the_generated_one_and_frames_every_committed_scene() {
    let out = declutter(&["layout"]);
    assert!(out.status.success());
    let committed = std::fs::read_to_string(root().join("foxglove/declutter-layout.json"))
        .expect("the committed layout");
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        committed,
        "regenerate with: cargo run --release -- layout --out foxglove/declutter-layout.json"
    );
    let layout: Value = serde_json::from_str(&committed).unwrap();
    let (distance, frame, perspective) = camera_of(&layout);
    assert_eq!(
        (distance, frame, perspective),
        (GENERIC_VIEW, "view_centre", false)
    );
    // Frame axes and labels are hidden.
    let panel = &layout["configById"]["3D!declutter"];
    assert_eq!(panel["scene"]["transforms"]["showLabel"], false);
    for f in ["frame:table", "frame:view_centre"] {
        assert_eq!(panel["transforms"][f]["visible"], false, "{f}");
    }
    for topic in ["/table", "/scene", "/gripper", "/plan"] {
        assert_eq!(panel["topics"][topic]["visible"], true, "{topic}");
    }
    for name in committed_scene_files() {
        assert!(
            holds(distance, footprint(&name)),
            "{name} does not fit the committed view"
        );
    }
}

#[test]
fn a_fitted_layout_frames_its_table() {
    let dir = tmpdir("layout");
    for name in committed_scene_files() {
        let out = dir.join(format!("{name}.layout.json"));
        let scene = root().join("scenes").join(&name);
        let o = declutter(&[
            "layout",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let layout: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let (distance, frame, _) = camera_of(&layout);
        assert_eq!(frame, "view_centre");
        let fp = footprint(&name);
        assert!(
            holds(distance, fp),
            "{name}: the view misses part of the table"
        );
        // Not lost in the panel: at the narrowest panel the table spans most of the view.
        let (hw, hh) = Camera { distance }.half_extent(MIN_ASPECT);
        let fill = (fp.0 / (2.0 * hw)).max(fp.1 / (2.0 * hh));
        assert!(
            fill > 0.8,
            "{name}: the view fills only {fill:.2} of the panel"
        );
        eprintln!("{name}: {fp:?}, distance {distance:.3}");
    }
    // A missing scene is a clear error with exit code 2 and no file.
    let out = dir.join("none.json");
    let o = declutter(&[
        "layout",
        "no-such-scene.json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_layout_for_a_recording_frames_its_scene_and_gives_the_plot_headroom() {
    let dir = tmpdir("layout-rec");
    let rec = dir.join("shelf.mcap");
    let scene = root().join("scenes/paper-fig1-shelf.json");
    let o = declutter(&[
        "run",
        scene.to_str().unwrap(),
        "--mcap",
        rec.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ep: Value = serde_json::from_slice(&o.stdout).unwrap();
    let a_plus_b = ep["metrics"]["a_plus_b"]
        .as_u64()
        .or_else(|| ep[0]["metrics"]["a_plus_b"].as_u64())
        .expect("a_plus_b in run --json");
    let by_rec = declutter(&["layout", "--recording", rec.to_str().unwrap()]);
    assert!(
        by_rec.status.success(),
        "{}",
        String::from_utf8_lossy(&by_rec.stderr)
    );
    let by_rec: Value = serde_json::from_slice(&by_rec.stdout).unwrap();
    let by_scene: Value =
        serde_json::from_slice(&declutter(&["layout", scene.to_str().unwrap()]).stdout).unwrap();
    assert_eq!(camera_of(&by_rec), camera_of(&by_scene));
    let max = by_rec["configById"]["Plot!declutter"]["maxYValue"]
        .as_f64()
        .expect("a fixed top");
    assert!(
        max >= a_plus_b as f64 + 1.0 && max == max.round(),
        "{max} for A+B {a_plus_b}"
    );
    // Without a recording the top is Lichtblick's automatic one.
    assert!(by_scene["configById"]["Plot!declutter"]
        .get("maxYValue")
        .is_none());
    // Not a recording: one line, exit 2.
    let o = declutter(&["layout", "--recording", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

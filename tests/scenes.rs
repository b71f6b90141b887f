//! Every committed scene validates, and the planners make the expected relocations on it.
//!
//! If a deliberate change moves these, check the new plans by eye (`declutter plan SCENE
//! --planner all`) and update the table.

#![allow(clippy::needless_range_loop)]

mod common;

use common::{committed_scene_files, load_scene as load};
use declutter::plan::{Planner, PlannerKind};

/// (scene, min-rearrange relocations, baseline relocations)
const EXPECTED: &[(&str, &[&str], &[&str])] = &[
    // Fig. 1: the shelf. Shortest path relocates 4, the minimum-hop path 2.
    (
        "paper-fig1-shelf.json",
        &["c0r4", "c1r4"],
        &["c2r0", "c2r1", "c2r2", "c2r3"],
    ),
    // Fig. 2: 1 m x 1 m, 4 cm dilation, walls left and right; baseline 5, min-rearrange 2.
    (
        "paper-fig2.json",
        &["o13", "o3"],
        &["o25", "o4", "o18", "o1", "o3"],
    ),
    ("gen-s1-n9.json", &["o1"], &["o8", "o6"]),
    ("gen-s2-n9.json", &["o1"], &["o4", "o5"]),
    ("gen-s3-n9.json", &["o5"], &["o1", "o2"]),
    ("gen-s5-n30.json", &["o7"], &["o10", "o5", "o3"]),
    // Boxes, polygons and discs: `gen --preset paper --seed 2 --obstacles 9 --shapes mixed`.
    (
        "gen-paper-s2-n9-mixed.json",
        &["o6", "o2"],
        &["o7", "o6", "o2"],
    ),
    (
        "gen-s11-n100.json",
        &["o39", "o2", "o8"],
        &["o90", "o31", "o2", "o8", "o1"],
    ),
];

#[test]
fn committed_scenes_plan_as_expected() {
    for &(name, mr, bl) in EXPECTED {
        let scene = load(name);
        let p = PlannerKind::MinRearrange.plan(&scene).unwrap();
        assert_eq!(p.relocation_ids(&scene), mr, "{name}: min-rearrange");
        assert!(
            p.check(&scene).feasible(),
            "{name}: min-rearrange plan infeasible"
        );
        let b = PlannerKind::Baseline.plan(&scene).unwrap();
        assert_eq!(b.relocation_ids(&scene), bl, "{name}: baseline");
        assert!(
            b.check(&scene).feasible(),
            "{name}: baseline plan infeasible"
        );
        assert!(
            b.relocations.len() >= p.relocations.len(),
            "{name}: baseline relocates fewer"
        );
    }
}

#[test]
fn every_scene_file_is_listed_and_valid() {
    let files = committed_scene_files();
    let mut listed: Vec<String> = EXPECTED.iter().map(|e| e.0.to_string()).collect();
    listed.sort();
    assert_eq!(
        files, listed,
        "every scene in scenes/ needs a row in EXPECTED"
    );
    for f in &files {
        load(f);
    }
}

#[test]
fn fig2_has_walls_left_and_right() {
    let s = load("paper-fig2.json");
    use declutter::geom::Side;
    assert!(s.is_open(Side::Bottom) && s.is_open(Side::Top));
    assert!(!s.is_open(Side::Left) && !s.is_open(Side::Right));
    assert_eq!((s.width(), s.depth(), s.gripper_radius()), (1.0, 1.0, 0.04));
}

//! Routed motion and replanning: every move planned in the perceived state, with
//! clearance, and the planner run again after each relocation.

use declutter_geom::{generate, GenParams, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{run_episode, EventKind, Metrics, Motion, NoObserver, SimConfig};

fn committed(name: &str) -> Scene {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    Scene::from_path(&p).expect("committed scene")
}

fn run(s: &Scene, k: PlannerKind, motion: Motion, replan: bool) -> (Metrics, Vec<EventKind>) {
    let cfg = SimConfig {
        motion,
        replan,
        ..SimConfig::default()
    };
    let ep = run_episode(s, &k.plan(s).unwrap(), &cfg, &mut NoObserver);
    (ep.metrics, ep.events.into_iter().map(|e| e.kind).collect())
}

#[test]
fn routed_motion_removes_the_carry_out_collisions_of_fig2() {
    // Paper motion: min-rearrange's three collisions on Fig. 2 all happen while carrying an
    // object out along the path planned for the gripper alone.
    let s = committed("paper-fig2.json");
    let (paper, _) = run(&s, PlannerKind::MinRearrange, Motion::Paper, false);
    assert_eq!((paper.relocated, paper.collisions), (2, 3));
    assert_eq!(paper.collisions_by_stage.approach, 1);
    assert_eq!(paper.collisions_by_stage.final_fetch, 2);
    assert_eq!(paper.min_clearance, None);
    let (routed, _) = run(&s, PlannerKind::MinRearrange, Motion::Routed, false);
    assert!(routed.success, "{:?}", routed.failure);
    assert_eq!((routed.relocated, routed.collisions), (2, 0));
    assert_eq!(routed.motion, Motion::Routed);
    assert_eq!(routed.unrouted_moves, 0);
    let (baseline, _) = run(&s, PlannerKind::Baseline, Motion::Routed, false);
    assert!(routed.a_plus_b < baseline.a_plus_b);
}

#[test]
fn the_stages_add_up_to_b() {
    for seed in 0..12u64 {
        let s = Scene::new(generate(&GenParams::paper(seed, 9)).unwrap()).unwrap();
        for motion in [Motion::Paper, Motion::Routed] {
            let (m, events) = run(&s, PlannerKind::MinRearrange, motion, false);
            let by = m.collisions_by_stage;
            assert_eq!(by.approach + by.carry_out + by.final_fetch, m.collisions);
            let logged = events
                .iter()
                .filter(|e| matches!(e, EventKind::Collision { .. }))
                .count();
            assert_eq!(logged, m.collisions, "seed {seed}");
        }
    }
}

#[test]
fn routed_moves_keep_the_clearance_when_there_is_room() {
    // One obstacle in front of the target, plenty of room round it: every move keeps the
    // full clearance, nothing is touched.
    let s = Scene::from_json(
        r#"{ "name": "room", "table": { "width": 0.6, "depth": 0.6, "open": ["bottom"] },
             "gripper": { "radius": 0.02, "home": [0.3, -0.05] },
             "objects": [ { "id": "t", "pos": [0.3, 0.4], "radius": 0.02, "target": true },
                          { "id": "o", "pos": [0.3, 0.3], "radius": 0.02 },
                          { "id": "side", "pos": [0.2, 0.35], "radius": 0.02 } ] }"#,
    )
    .unwrap();
    for k in PlannerKind::ALL {
        let (m, _) = run(&s, k, Motion::Routed, false);
        assert!(m.success, "{k}: {:?}", m.failure);
        assert_eq!(m.collisions, 0, "{k}");
        assert_eq!(m.min_clearance, Some(SimConfig::default().clearance), "{k}");
    }
}

#[test]
fn routed_baseline_succeeds_and_collides_no_more_than_paper_motion() {
    let (mut paper_b, mut routed_b) = (0, 0);
    for seed in 0..30u64 {
        let s = Scene::new(generate(&GenParams::paper(seed, 9)).unwrap()).unwrap();
        let (p, _) = run(&s, PlannerKind::Baseline, Motion::Paper, false);
        let (r, _) = run(&s, PlannerKind::Baseline, Motion::Routed, false);
        assert!(r.success, "seed {seed}: {:?}", r.failure);
        paper_b += p.collisions;
        routed_b += r.collisions;
    }
    assert!(
        routed_b <= paper_b,
        "routed B {routed_b} > paper B {paper_b}"
    );
}

#[test]
fn replanning_runs_after_every_relocation_and_says_whether_the_plan_changed() {
    let mut changed_seen = 0;
    for seed in 0..20u64 {
        let s = Scene::new(generate(&GenParams::paper(seed, 12)).unwrap()).unwrap();
        for motion in [Motion::Paper, Motion::Routed] {
            let (m, events) = run(&s, PlannerKind::MinRearrange, motion, true);
            let replans: Vec<bool> = events
                .iter()
                .filter_map(|e| match e {
                    EventKind::Replan { changed, .. } => Some(*changed),
                    _ => None,
                })
                .collect();
            assert_eq!(replans.len(), m.replans, "seed {seed}");
            let done = m.relocated;
            assert!(
                m.replans == done || (!m.success && m.replans + 1 >= done),
                "seed {seed}: {} replans after {done} relocations",
                m.replans
            );
            assert_eq!(replans.iter().filter(|&&c| c).count(), m.plan_changes);
            changed_seen += m.plan_changes;
        }
        // Without replanning nothing is replanned.
        let (m, _) = run(&s, PlannerKind::MinRearrange, Motion::Paper, false);
        assert_eq!((m.replans, m.plan_changes), (0, 0));
    }
    assert!(
        changed_seen > 0,
        "no replan ever changed the plan: the test checks little"
    );
}

#[test]
fn routed_episodes_are_deterministic() {
    let s = Scene::new(generate(&GenParams::paper(154, 9)).unwrap()).unwrap();
    let a = run(&s, PlannerKind::MinRearrange, Motion::Routed, true);
    let b = run(&s, PlannerKind::MinRearrange, Motion::Routed, true);
    assert_eq!(a.0, b.0);
}

/// `declutter gen --seed 154 --obstacles 9`: with paper motion min-rearrange pushes `o1`
/// ahead of the gripper and stops 1.7 cm short; closed-loop routed motion re-approaches the
/// pushed object and finishes.
#[test]
fn issue_9_seed_154_succeeds_with_routed_motion() {
    let s = Scene::new(generate(&GenParams::paper(154, 9)).unwrap()).unwrap();
    let (paper, _) = run(&s, PlannerKind::MinRearrange, Motion::Paper, false);
    assert!(!paper.success);
    assert!(paper
        .failure
        .unwrap()
        .to_string()
        .contains("stopped 0.017 m short"));
    for replan in [false, true] {
        let (routed, _) = run(&s, PlannerKind::MinRearrange, Motion::Routed, replan);
        assert!(routed.success, "replan {replan}: {:?}", routed.failure);
    }
}

//! An episode driven object by object ([`Retrieval`]) through a plan's relocations is the
//! plan's episode ([`run_episode`]): same events, counts, times and final poses.

use declutter_geom::{generate, GenParams, ObjIdx, Preset, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{
    run_episode, Control, Cycle, Error, FailureKind, Grip, NoObserver, Retrieval, SimConfig,
};
use nalgebra::{Point2, Vector2};

#[test]
fn a_plan_driven_by_hand_is_the_plans_episode() {
    let mut compared = 0;
    for seed in 0..14u64 {
        let preset = [Preset::Paper, Preset::Ring][seed as usize % 2];
        let scene = Scene::new(generate(&GenParams::new(preset, seed, 9)).unwrap()).unwrap();
        for k in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
            let plan = k.plan(&scene).unwrap();
            let cfg = SimConfig::default();
            let want = run_episode(&scene, &plan, &cfg, &mut NoObserver);
            let mut task = Retrieval::new(scene.clone(), cfg);
            for o in plan.relocations.iter().chain([&scene.target()]) {
                if task.is_over() {
                    break;
                }
                task.retrieve(*o).unwrap();
            }
            let mut got = task.finish().unwrap();
            assert_eq!(got.metrics.planner, None);
            got.metrics.planner = Some(k);
            if want.metrics.failure.as_ref().map(|f| f.kind()) == Some(FailureKind::TimeLimit) {
                continue; // the limits differ by design
            }
            assert_eq!(got, want, "{preset} seed {seed} {k}");
            compared += 1;
        }
    }
    assert!(compared >= 20, "only {compared} episodes compared");
}

#[test]
fn a_driven_episode_refuses_gone_objects_and_ends_unfinished() {
    let scene = Scene::new(generate(&GenParams::paper(1, 9)).unwrap()).unwrap();
    let plan = PlannerKind::MinRearrange.plan(&scene).unwrap();
    let mut task = Retrieval::new(scene.clone(), SimConfig::default());
    let first = plan.relocations[0];
    assert_eq!(task.retrieve(first).unwrap(), Cycle::Relocated);
    let t = task.time();
    assert!(t > 0.0 && task.progress().relocated == 1);
    // The relocated object is gone, an index past the end is no object: nothing moves.
    assert!(matches!(
        task.retrieve(first),
        Err(Error::NotOnTable { .. })
    ));
    assert!(matches!(
        task.retrieve(ObjIdx(99)),
        Err(Error::NotOnTable { index: 99 })
    ));
    assert_eq!(task.time(), t);
    let (perceived, original) = task.perceived().unwrap();
    assert_eq!(perceived.len(), scene.len() - 1);
    assert!(!original.contains(&first));
    let episode = task.finish().unwrap();
    assert!(!episode.metrics.success);
    assert_eq!(
        episode.metrics.failure.map(|f| f.kind()),
        Some(FailureKind::Unfinished)
    );
}

/// A scripted driver: head for `goal` at full speed, one control period at a time, until
/// within `reach` of it.
fn drive_to(task: &mut Retrieval, goal: Point2<f64>, reach: f64) {
    for _ in 0..2000 {
        let g = task.world().gripper();
        let d = goal - g;
        if d.norm() <= reach {
            return;
        }
        let v = d / 0.1; // clamped to the gripper's speed by the simulator
        assert_eq!(task.control(v, Grip::Hold, 0.1).unwrap(), Control::Moved);
    }
    panic!("never reached {goal:?}");
}

#[test]
fn a_gripper_driven_by_commands_fetches_a_free_target_into_the_bin() {
    let scene = Scene::from_json(
        r#"{ "name": "drive", "table": { "width": 0.4, "depth": 0.4, "open": ["bottom"] },
             "gripper": { "radius": 0.02, "home": [0.2, -0.05] },
             "objects": [ { "id": "o", "pos": [0.1, 0.3], "radius": 0.02 },
                          { "id": "t", "pos": [0.25, 0.2], "radius": 0.02, "target": true } ] }"#,
    )
    .unwrap();
    let cfg = SimConfig::default();
    let bin = cfg.bin_position(&scene);
    let mut task = Retrieval::new(scene.clone(), cfg);
    // Grasping nothing only moves.
    assert_eq!(
        task.control(Vector2::zeros(), Grip::Grasp, 0.1).unwrap(),
        Control::Moved
    );
    // Up to the target from below, grasp it, carry it to the bin, release it.
    let t = scene.centre(scene.target());
    drive_to(&mut task, t - Vector2::new(0.0, 0.04), 0.002);
    let c = task.control(Vector2::zeros(), Grip::Grasp, 0.1).unwrap();
    assert_eq!(c, Control::Grasped(scene.target()));
    assert_eq!(task.held(), Some(scene.target()));
    drive_to(&mut task, bin, 0.005);
    let c = task.control(Vector2::zeros(), Grip::Release, 0.1).unwrap();
    assert_eq!(c, Control::Retrieved);
    assert!(matches!(
        task.control(Vector2::zeros(), Grip::Hold, 0.1),
        Err(Error::EpisodeOver)
    ));
    let m = task.finish().unwrap().metrics;
    assert!(matches!(task.finish(), Err(Error::Finished)));
    assert!(m.success && m.relocated == 0 && m.collisions == 0, "{m:?}");
}

#[test]
fn a_release_away_from_the_bin_puts_the_object_down_where_it_is() {
    let scene = Scene::from_json(
        r#"{ "name": "put-down", "table": { "width": 0.4, "depth": 0.4, "open": ["bottom"] },
             "gripper": { "radius": 0.02, "home": [0.2, -0.05] },
             "objects": [ { "id": "o", "pos": [0.2, 0.1], "radius": 0.02 },
                          { "id": "t", "pos": [0.2, 0.3], "radius": 0.02, "target": true } ] }"#,
    )
    .unwrap();
    let mut task = Retrieval::new(scene.clone(), SimConfig::default());
    let o = ObjIdx(0);
    drive_to(&mut task, scene.centre(o) - Vector2::new(0.0, 0.04), 0.002);
    assert_eq!(
        task.control(Vector2::zeros(), Grip::Grasp, 0.1).unwrap(),
        Control::Grasped(o)
    );
    // Carry it sideways and put it down on the table.
    drive_to(&mut task, Point2::new(0.08, 0.06), 0.002);
    assert_eq!(
        task.control(Vector2::zeros(), Grip::Release, 0.1).unwrap(),
        Control::PutDown(o)
    );
    assert_eq!(task.held(), None);
    let at = task.world().position(o).unwrap();
    assert!(
        (at - Point2::new(0.08, 0.1)).norm() < 0.01,
        "put down at {at:?}"
    );
    // A retrieval cycle is refused once the gripper was driven.
    assert!(matches!(task.retrieve(o), Err(Error::Driven)));
    let ep = task.finish().unwrap();
    assert_eq!(ep.metrics.relocated, 0);
    assert!(ep
        .events
        .iter()
        .any(|e| matches!(e.kind, declutter_sim::EventKind::PutDown { object } if object == o)));
}

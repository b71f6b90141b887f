//! The same scene, plan and config give the same digest, run after run.

use declutter_geom::{generate, GenParams, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{run_episode, NoObserver, SimConfig};

#[test]
fn repeated_runs_are_bit_identical() {
    let cfg = SimConfig::default();
    for seed in [1u64, 2, 3] {
        let s = Scene::new(generate(&GenParams::ring(seed, 9)).unwrap()).unwrap();
        for k in PlannerKind::ALL {
            let plan = k.plan(&s).unwrap();
            let a = run_episode(&s, &plan, &cfg, &mut NoObserver);
            let b = run_episode(&s, &plan, &cfg, &mut NoObserver);
            assert_eq!(a, b, "seed {seed} {}", k.name());
        }
    }
}

#[test]
fn config_changes_change_the_digest() {
    let s = Scene::new(generate(&GenParams::ring(4, 9)).unwrap()).unwrap();
    let plan = PlannerKind::Baseline.plan(&s).unwrap();
    let a = run_episode(&s, &plan, &SimConfig::default(), &mut NoObserver);
    let cfg = SimConfig {
        grasp_time: 5.0,
        ..SimConfig::default()
    };
    let b = run_episode(&s, &plan, &cfg, &mut NoObserver);
    assert_ne!(a.metrics.digest, b.metrics.digest);
    assert!(b.metrics.task_time < a.metrics.task_time);
}

#[test]
fn config_files_parse_and_reject_bad_input() {
    let c = SimConfig::from_json(r#"{ "grasp_time": 3.5 }"#).unwrap();
    assert_eq!(c.grasp_time, 3.5);
    assert_eq!(c.dt, SimConfig::default().dt);
    let t = SimConfig::from_toml("release_time = 2.0\ngripper_speed = 0.2\n").unwrap();
    assert_eq!((t.release_time, t.gripper_speed), (2.0, 0.2));
    let e = SimConfig::from_json(r#"{ "grasp": 3.5 }"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `grasp`"), "{e}");
    let e = SimConfig::from_json(r#"{ "dt": -1 }"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("dt must be a finite number > 0"), "{e}");
    let e = SimConfig::from_toml("dt = ").unwrap_err().to_string();
    assert!(e.starts_with("invalid simulation config"), "{e}");
    assert!(!e.contains('\n'));
}

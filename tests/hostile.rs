//! Hostile but valid scenes: every planner plans them (or gives up with a clear error past
//! its budget), plans are finite and replay as feasible (MINREARRANGE's may not: its chain is
//! a proxy), and executing them neither panics nor produces a non-finite number.

use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Error, Plan, Planner, PlannerKind};
use declutter::sim::{run_episode, FailureKind, NoObserver, SimConfig};

fn scene(
    table: (f64, f64),
    open: &str,
    g: f64,
    home: (f64, f64),
    objects: &[(f64, f64, f64)],
) -> Scene {
    let objs: Vec<String> = objects
        .iter()
        .enumerate()
        .map(|(i, (x, y, r))| {
            let (id, t) = if i == 0 {
                ("t".to_string(), true)
            } else {
                (format!("o{i}"), false)
            };
            format!(r#"{{"id":"{id}","pos":[{x},{y}],"radius":{r},"target":{t}}}"#)
        })
        .collect();
    let json = format!(
        r#"{{"name":"hostile","table":{{"width":{},"depth":{},"open":[{open}]}},"gripper":{{"radius":{g},"home":[{},{}]}},"objects":[{}]}}"#,
        table.0,
        table.1,
        home.0,
        home.1,
        objs.join(",")
    );
    Scene::from_json(&json).unwrap_or_else(|e| panic!("{e}: {json}"))
}

/// Every planner's plan of `s` is sound (finite, feasible when replayed) or the planner gave
/// up within its budget; the plans, by planner.
fn sound_plans(name: &str, s: &Scene) -> Vec<(PlannerKind, Plan)> {
    let mut plans = Vec::new();
    for k in PlannerKind::ALL {
        let plan = match k.plan(s) {
            Ok(p) => p,
            Err(Error::SearchLimit { .. }) => continue,
            Err(e) => panic!("{name}: {} failed: {e}", k.name()),
        };
        assert!(
            plan.path.iter().all(|p| p.x.is_finite() && p.y.is_finite()),
            "{name} {k}"
        );
        assert!(
            plan.path_length.is_finite() && plan.clearance.is_finite(),
            "{name} {k}"
        );
        // Min-rearrange's too: its chain is repaired, greedily where the exact repair is
        // past its budget (the 10⁴-object scene).
        assert!(
            plan.check(s).feasible(),
            "{name}: {} plan infeasible",
            k.name()
        );
        plans.push((k, plan));
    }
    plans
}

/// [`sound_plans`], each then executed: every episode's numbers are finite. The planners
/// whose episode did not retrieve the target, for the caller to compare with what it
/// expects.
fn failed_episodes(name: &str, s: &Scene) -> Vec<PlannerKind> {
    let mut failed = Vec::new();
    for (k, plan) in sound_plans(name, s) {
        let m = run_episode(s, &plan, &SimConfig::default(), &mut NoObserver).metrics;
        assert!(
            m.task_time.is_finite() && m.travel.is_finite(),
            "{name} {k}"
        );
        assert!(m.min_clearance.is_none_or(f64::is_finite), "{name} {k}");
        if !m.success {
            eprintln!("{name}: {k} failed: {:?}", m.failure);
            failed.push(k);
        }
    }
    failed
}

const BOTTOM: &str = r#""bottom""#;

#[test]
fn a_target_already_free_is_fetched_without_relocations() {
    let s = scene(
        (0.5, 0.5),
        BOTTOM,
        0.02,
        (0.25, -0.05),
        &[(0.25, 0.25, 0.02), (0.1, 0.4, 0.02)],
    );
    for k in PlannerKind::ALL {
        assert!(k.plan(&s).unwrap().relocations.is_empty(), "{}", k.name());
    }
    assert_eq!(failed_episodes("free", &s), []);
}

#[test]
fn objects_touching_each_other_and_the_walls_exactly() {
    // Decimal centres exactly a radii sum apart, and discs flush with the side walls.
    let s = scene(
        (0.2, 0.3),
        BOTTOM,
        0.02,
        (0.1, -0.05),
        &[
            (0.1, 0.2, 0.02),
            (0.06, 0.2, 0.02),
            (0.14, 0.2, 0.02),
            (0.1, 0.16, 0.02),
            (0.02, 0.2, 0.02),
            (0.18, 0.2, 0.02),
            (0.1, 0.28, 0.02),
        ],
    );
    assert_eq!(failed_episodes("touching", &s), []);
}

#[test]
fn cocircular_and_collinear_centroids() {
    let (c, r) = (0.25, 0.07);
    let d = r / 2f64.sqrt();
    let ring = [
        (c, c, 0.02),
        (c + r, c, 0.02),
        (c - r, c, 0.02),
        (c, c + r, 0.02),
        (c, c - r, 0.02),
        (c + d, c + d, 0.02),
        (c - d, c - d, 0.02),
        (c - d, c + d, 0.02),
        (c + d, c - d, 0.02),
    ];
    assert_eq!(
        failed_episodes(
            "cocircular",
            &scene((0.5, 0.5), BOTTOM, 0.02, (0.25, -0.05), &ring)
        ),
        []
    );
    let line: Vec<(f64, f64, f64)> = (0..7)
        .map(|i| (0.25, 0.05 + 0.045 * i as f64, 0.02))
        .collect();
    let mut line = line;
    line.swap(0, 6); // the target at the far end
    assert_eq!(
        failed_episodes(
            "collinear",
            &scene((0.5, 0.4), BOTTOM, 0.02, (0.25, -0.05), &line)
        ),
        []
    );
}

#[test]
fn every_object_on_the_frontier_and_every_side_open() {
    let spread = [
        (0.15, 0.15, 0.02),
        (0.15, 0.21, 0.025),
        (0.15, 0.09, 0.025),
        (0.09, 0.15, 0.025),
        (0.21, 0.15, 0.025),
    ];
    let all = r#""bottom","top","left","right""#;
    assert_eq!(
        failed_episodes(
            "all open",
            &scene((0.3, 0.3), all, 0.02, (0.15, -0.05), &spread)
        ),
        []
    );
}

#[test]
fn huge_tiny_and_far_away() {
    let far = scene(
        (0.5, 0.5),
        BOTTOM,
        0.02,
        (0.25, -100.0),
        &[(0.25, 0.25, 0.02), (0.25, 0.2, 0.028)],
    );
    // The time limit scales with the way to `home` (a fixed 900 s would end every episode
    // on the way in; `declutter run` with `home` 1 km away succeeds too, in 15 s).
    assert_eq!(failed_episodes("home 100 m away", &far), []);
    let tiny = scene(
        (0.001, 0.001),
        BOTTOM,
        1e-5,
        (0.0005, -1e-4),
        &[(0.0005, 0.0005, 1e-5), (0.0005, 0.00047, 1e-5)],
    );
    assert_eq!(failed_episodes("1 mm table", &tiny), []);
    let huge = scene(
        (1000.0, 1000.0),
        BOTTOM,
        20.0,
        (500.0, -50.0),
        &[(500.0, 500.0, 20.0), (500.0, 450.0, 25.0)],
    );
    sound_plans("1 km table", &huge);
}

#[test]
fn ten_thousand_objects_plan_or_give_up_within_budget() {
    let s = Scene::new(generate(&GenParams::ring_scaled(3, 10_000)).unwrap()).unwrap();
    sound_plans("N = 10^4", &s);
}

/// 10⁴ and 10⁵ objects: the fast planners plan (the others give up within budget, as
/// above), and the plans run — for a few simulated seconds only: the physics of 10⁴ bodies
/// costs about 2 ms a step and of 10⁵ about 50 ms (rapier reconciles every contact pair
/// each step, asleep or not), so a whole episode there takes hours (the README says so).
/// The run must end on its time limit with everything finite and nothing lost.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "heavy in a debug build (40 s): .ci/run runs it in release"
)]
fn huge_scenes_plan_and_run_without_panic() {
    let short = SimConfig {
        time_limit: declutter::sim::TimeLimit::Fixed(2.0),
        ..SimConfig::default()
    };
    for n in [10_000usize, 100_000] {
        let s = Scene::new(generate(&GenParams::ring_scaled(1, n)).unwrap()).unwrap();
        for k in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
            let plan = k.plan(&s).unwrap_or_else(|e| panic!("N = {n} {k}: {e}"));
            assert!(!plan.relocations.is_empty() && plan.path_length.is_finite());
            let m = run_episode(&s, &plan, &short, &mut NoObserver).metrics;
            assert!(
                !m.success && m.task_time.is_finite() && m.travel.is_finite(),
                "{n} {k}"
            );
            assert_eq!(
                m.failure.map(|f| f.kind()),
                Some(FailureKind::TimeLimit),
                "N = {n} {k}"
            );
        }
    }
}

/// A target that no relocation can free exists now that walls are physical: in a pocket
/// narrower than the gripper (a 3 cm wide shelf for a 2 cm gripper), every planner says so
/// with [`Error::Unfreeable`], one line naming the target. Generated scenes of both presets
/// never are such a scene: with every obstacle removed their targets are reachable. A table
/// with every side closed is still bad input.
#[test]
fn a_target_no_relocation_can_free_is_a_finding_of_every_planner() {
    use declutter::geom::{reachability, CSpace, Preset, Removed};
    let closed = r#"{"name":"c","table":{"width":0.5,"depth":0.5,"open":[]},
        "gripper":{"radius":0.02,"home":[0.25,-0.05]},
        "objects":[{"id":"t","pos":[0.25,0.25],"radius":0.02,"target":true}]}"#;
    let e = Scene::from_json(closed).unwrap_err().to_string();
    assert!(e.contains("table.open"), "{e}");
    let pocket = scene(
        (0.03, 0.3),
        BOTTOM,
        0.02,
        (0.015, -0.1),
        &[(0.015, 0.2, 0.01), (0.015, 0.1, 0.01)],
    );
    for k in PlannerKind::ALL {
        match k.plan(&pocket) {
            Err(Error::Unfreeable(id)) => assert_eq!(id, "t"),
            other => panic!("{k}: {other:?}"),
        }
        let text = k.plan(&pocket).unwrap_err().to_string();
        assert!(!text.contains('\n') && text.contains("'t'"), "{text}");
    }
    let mut scenes: Vec<Scene> = Vec::new();
    for seed in 0..30u64 {
        for preset in [Preset::Paper, Preset::Ring] {
            scenes.push(
                Scene::new(generate(&GenParams::new(preset, seed, 9 + seed as usize)).unwrap())
                    .unwrap(),
            );
        }
    }
    for s in &scenes {
        let cs = CSpace::new(s);
        let all: Removed = s.indices().filter(|&i| i != s.target()).collect();
        assert!(
            reachability(&cs, &all).is_reachable(s.target()),
            "{}",
            s.name()
        );
    }
}

/// C-space discs exactly tangent: obstacles whose gaps are exactly the gripper's diameter
/// (decimal centres 8 cm apart, radii 2 cm, gripper 2 cm), a ring of them round the target
/// and a row across the table: the gaps are exactly as wide as the gripper, which grazes
/// (does not enter) both sides.
#[test]
fn tangent_cspace_discs() {
    let mut objs = vec![(0.25, 0.25, 0.02)];
    for (x, y) in [(0.33, 0.25), (0.17, 0.25), (0.25, 0.33), (0.25, 0.17)] {
        objs.push((x, y, 0.02));
    }
    for k in 0..6 {
        objs.push((0.01 + 0.02 + 0.08 * f64::from(k), 0.08, 0.02));
    }
    let s = scene((0.5, 0.5), BOTTOM, 0.02, (0.25, -0.05), &objs);
    assert_eq!(failed_episodes("tangent", &s), []);
}

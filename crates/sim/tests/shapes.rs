//! Episodes on boxes and convex polygons: physical (nothing reaches into a wall or another
//! body beyond the named tolerances — debug builds assert it after every step, and the
//! reported maxima are checked here), complete (every object accounted for), routed and
//! deterministic.

use declutter_geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
use declutter_geom::{generate, GenParams, Scene, ShapeFamily};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{run_episode, Motion, NoObserver, SimConfig};

fn shaped(seed: u64, family: ShapeFamily) -> Scene {
    let mut params = GenParams::paper(seed, 9);
    params.shapes = family;
    Scene::new(generate(&params).unwrap()).unwrap()
}

#[test]
fn box_and_polygon_episodes_stay_physical_and_mostly_succeed() {
    let (mut runs, mut successes) = (0, 0);
    for family in [
        ShapeFamily::Boxes,
        ShapeFamily::Polygons,
        ShapeFamily::Mixed,
    ] {
        for seed in 0..6u64 {
            let scene = shaped(seed, family);
            assert!(scene.has_shapes());
            for kind in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
                let plan = kind.plan(&scene).unwrap();
                let e = run_episode(&scene, &plan, &SimConfig::default(), &mut NoObserver);
                let m = &e.metrics;
                let what = format!("{family:?} seed {seed} {kind}");
                assert!(
                    m.penetration.within_tolerances(),
                    "{what}: {:?}",
                    m.penetration
                );
                if let Some(w) = &m.penetration.wall {
                    assert!(w.depth <= WALL_PENETRATION_TOL, "{what}: {w}");
                }
                if let Some(b) = &m.penetration.bodies {
                    assert!(b.depth <= BODY_OVERLAP_TOL, "{what}: {b}");
                }
                assert_eq!(m.motion, Motion::Routed, "{what}");
                assert_eq!(m.a_plus_b, m.relocated + m.collisions, "{what}");
                if m.success {
                    assert_eq!(m.relocated, plan.relocations.len(), "{what}");
                } else {
                    assert!(m.failure.is_some(), "{what}");
                }
                runs += 1;
                successes += usize::from(m.success);
            }
        }
    }
    // Measured: 33 of 36 (the rest jam while carrying: the held object presses a kept one
    // that cannot give way).
    assert!(successes * 10 >= runs * 8, "{successes} of {runs}");
}

#[test]
fn a_shaped_episode_is_the_same_twice_and_paper_motion_runs_routed() {
    let scene = shaped(3, ShapeFamily::Mixed);
    let plan = PlannerKind::MinRearrange.plan(&scene).unwrap();
    let paper = SimConfig {
        motion: Motion::Paper,
        ..SimConfig::default()
    };
    let a = run_episode(&scene, &plan, &SimConfig::default(), &mut NoObserver);
    let b = run_episode(&scene, &plan, &paper, &mut NoObserver);
    assert_eq!(a.metrics.digest, b.metrics.digest);
    assert_eq!(b.metrics.motion, Motion::Routed);
    assert_eq!(a.events, b.events);
}

/// At scale (release builds, as CI runs it: `cargo test --release -p declutter-sim --test
/// shapes`): every planner on seeds 0..100 of each family, nothing into a wall beyond 1 mm
/// (`WALL_PENETRATION_TOL`) nor between bodies beyond `BODY_OVERLAP_TOL`, and each planner
/// succeeding on at least 80 % (measured 87–99 %). Debug builds run 3 seeds.
#[test]
fn at_scale_shaped_episodes_stay_out_of_the_walls() {
    let seeds: u64 = if cfg!(debug_assertions) { 3 } else { 100 };
    let families = [
        ShapeFamily::Boxes,
        ShapeFamily::Polygons,
        ShapeFamily::Mixed,
    ];
    let per_family = |family: ShapeFamily| {
        let mut successes = [0u64; PlannerKind::ALL.len()];
        for seed in 0..seeds {
            let scene = shaped(seed, family);
            for (k, kind) in PlannerKind::ALL.into_iter().enumerate() {
                let plan = kind.plan(&scene).unwrap();
                let m = run_episode(&scene, &plan, &SimConfig::default(), &mut NoObserver).metrics;
                let what = format!("{family:?} seed {seed} {kind}");
                if let Some(w) = &m.penetration.wall {
                    assert!(w.depth <= WALL_PENETRATION_TOL, "{what}: {w}");
                }
                if let Some(b) = &m.penetration.bodies {
                    assert!(b.depth <= BODY_OVERLAP_TOL, "{what}: {b}");
                }
                successes[k] += u64::from(m.success);
            }
        }
        successes
    };
    let all: Vec<[u64; 4]> = std::thread::scope(|s| {
        let handles: Vec<_> = families.map(|f| s.spawn(move || per_family(f))).into();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    if seeds >= 100 {
        for (family, successes) in families.iter().zip(all) {
            for (kind, n) in PlannerKind::ALL.iter().zip(successes) {
                assert!(n * 10 >= seeds * 8, "{family:?} {kind}: {n} of {seeds}");
            }
        }
    }
}

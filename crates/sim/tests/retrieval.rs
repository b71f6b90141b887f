//! An episode driven object by object ([`Retrieval`]) through a plan's relocations is the
//! plan's episode ([`run_episode`]): same events, counts, times and final poses.

use declutter_geom::{generate, GenParams, ObjIdx, Preset, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{run_episode, Cycle, Error, FailureKind, NoObserver, Retrieval, SimConfig};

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
            let mut got = task.finish();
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
    assert!(matches!(task.retrieve(first), Err(Error::NotOnTable { .. })));
    assert!(matches!(
        task.retrieve(ObjIdx(99)),
        Err(Error::NotOnTable { index: 99 })
    ));
    assert_eq!(task.time(), t);
    let (perceived, original) = task.perceived().unwrap();
    assert_eq!(perceived.len(), scene.len() - 1);
    assert!(!original.contains(&first));
    let episode = task.finish();
    assert!(!episode.metrics.success);
    assert_eq!(
        episode.metrics.failure.map(|f| f.kind()),
        Some(FailureKind::Unfinished)
    );
}

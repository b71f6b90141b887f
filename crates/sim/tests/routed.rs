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
    // Paper motion: min-rearrange's two collisions on Fig. 2 happen while the target is
    // fetched along the plan's centroid path and carried back along it.
    let s = committed("paper-fig2.json");
    let (paper, _) = run(&s, PlannerKind::MinRearrange, Motion::Paper, false);
    assert_eq!((paper.relocated, paper.collisions), (2, 2));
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
        let s = Scene::new(generate(&GenParams::ring(seed, 9)).unwrap()).unwrap();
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
        let s = Scene::new(generate(&GenParams::ring(seed, 9)).unwrap()).unwrap();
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
    // Dense scenes, where objects pushed by earlier moves change later plans.
    for seed in 40..46u64 {
        let s = Scene::new(generate(&GenParams::ring(seed, 30)).unwrap()).unwrap();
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
    let s = Scene::new(generate(&GenParams::ring(154, 9)).unwrap()).unwrap();
    let a = run(&s, PlannerKind::MinRearrange, Motion::Routed, true);
    let b = run(&s, PlannerKind::MinRearrange, Motion::Routed, true);
    assert_eq!(a.0, b.0);
}

/// `declutter gen --seed 154 --obstacles 9`: min-rearrange used to push `o1` ahead of the
/// gripper and stop 1.7 cm short — the gripper dragged objects it no longer touched (stale
/// recycled contacts in Rapier, now off). Both motions finish, with and without replanning.
#[test]
fn issue_9_seed_154_succeeds() {
    let s = Scene::new(generate(&GenParams::ring(154, 9)).unwrap()).unwrap();
    for (motion, replan) in [
        (Motion::Paper, false),
        (Motion::Routed, false),
        (Motion::Routed, true),
    ] {
        let (m, _) = run(&s, PlannerKind::MinRearrange, motion, replan);
        assert!(m.success, "{motion:?} replan {replan}: {:?}", m.failure);
        assert_eq!(m.reapproaches, 0, "{motion:?}");
    }
}

/// `declutter gen --seed 72 --obstacles 30`: the paper's min-rearrange plan (unrepaired)
/// leaves no gripper-sized way to the target (its approach has no route and falls back to
/// the plan's path), so the gripper pushes the target while it comes; the closed loop goes
/// after its perceived pose and grasps it instead of stopping short.
#[test]
fn a_pushed_object_is_re_approached_and_grasped() {
    let s = Scene::new(generate(&GenParams::ring(72, 30)).unwrap()).unwrap();
    let plan = declutter_plan::MinRearrange::PAPER.plan(&s).unwrap();
    assert!(
        !plan.check(&s).feasible(),
        "the scenario needs the infeasible paper plan"
    );
    let ep = run_episode(&s, &plan, &SimConfig::default(), &mut NoObserver);
    let m = ep.metrics;
    let events: Vec<EventKind> = ep.events.into_iter().map(|e| e.kind).collect();
    assert!(m.success, "{:?}", m.failure);
    assert!(m.reapproaches >= 1, "nothing was re-approached");
    assert!(m.unrouted_moves >= 1);
    let target = s.target();
    assert!(events
        .iter()
        .any(|e| matches!(e, EventKind::Grasp { object } if *object == target)));
}

/// Records, from the simulated trajectory, the deepest overlap of the gripper or the
/// carried object with any other object on the table.
#[derive(Default)]
struct Overlap {
    held: Option<declutter_geom::ObjIdx>,
    deepest: f64,
}

impl declutter_sim::Observer for Overlap {
    fn on_step(&mut self, _t: f64, w: &declutter_sim::TableWorld) {
        let mut movers = vec![(w.gripper(), w.gripper_radius())];
        movers.extend(
            self.held
                .and_then(|h| w.position(h).map(|p| (p, w.radius(h)))),
        );
        for k in 0..w.len() {
            let i = declutter_geom::ObjIdx(k as u32);
            let Some(p) = w.position(i).filter(|_| Some(i) != self.held) else {
                continue;
            };
            for (q, r) in &movers {
                let overlap = r + w.radius(i) - (p - q).norm();
                self.deepest = self.deepest.max(overlap);
            }
        }
    }

    fn on_event(&mut self, e: &declutter_sim::Event, _: &declutter_sim::Progress) {
        match e.kind {
            EventKind::Grasp { object } => self.held = Some(object),
            EventKind::Release { .. } => self.held = None,
            _ => {}
        }
    }
}

/// The property behind routed motion: whenever every move of an episode found a route that
/// keeps a non-negative clearance, neither the gripper nor the object it carries ever
/// overlaps another object by more than the contact tolerance — checked step by step from
/// the simulated trajectory, for every planner, on seeded scenes of two densities — and
/// such an episode collides with nothing.
#[test]
fn routed_motion_never_overlaps_a_kept_object_where_it_kept_clearance() {
    let cfg = SimConfig::default();
    let (mut checked, mut episodes) = (0, 0);
    for (n, seeds) in [(9, 0..24u64), (30, 0..6u64)] {
        for seed in seeds {
            let s = Scene::new(generate(&GenParams::ring(seed, n)).unwrap()).unwrap();
            for k in PlannerKind::ALL {
                let mut obs = Overlap::default();
                let m = run_episode(&s, &k.plan(&s).unwrap(), &cfg, &mut obs).metrics;
                episodes += 1;
                if m.unrouted_moves > 0 || m.min_clearance.is_some_and(|c| c < 0.0) {
                    continue;
                }
                checked += 1;
                assert!(
                    obs.deepest <= cfg.contact_tolerance,
                    "N {n} seed {seed} {k}: overlap {} m",
                    obs.deepest
                );
                assert_eq!(m.collisions, 0, "N {n} seed {seed} {k}");
            }
        }
    }
    assert!(
        checked * 4 >= episodes * 3,
        "only {checked} of {episodes} episodes kept their clearance: the test checks little"
    );
}

/// Watches that nothing starts moving at a distance: an object at rest that moves must be
/// within [`START_GAP`] of the gripper or of a body that moved in that step or the one
/// before (the held object, or an object pushed along).
struct StartsByContact {
    last: Vec<Option<nalgebra::Point2<f64>>>,
    moving: Vec<bool>,
    starts: usize,
    at_a_distance: Vec<String>,
}

/// How close (m) the gripper or a moving body must be to an object that starts to move.
const START_GAP: f64 = 5e-4;

impl declutter_sim::Observer for StartsByContact {
    fn on_step(&mut self, t: f64, w: &declutter_sim::TableWorld) {
        use declutter_geom::ObjIdx;
        let n = w.len();
        let now: Vec<Option<nalgebra::Point2<f64>>> =
            (0..n).map(|k| w.position(ObjIdx(k as u32))).collect();
        let moved: Vec<bool> = (0..n)
            .map(|k| match (now[k], self.last[k]) {
                (Some(p), Some(q)) => (p - q).norm() > 1e-7,
                _ => false,
            })
            .collect();
        for k in (0..n).filter(|&k| moved[k] && !self.moving[k]) {
            self.starts += 1;
            let (p, r) = (now[k].expect("moved"), w.radius(ObjIdx(k as u32)));
            let gripper = (p - w.gripper()).norm() - r - w.gripper_radius();
            let pushed = (0..n)
                .filter(|&j| j != k && (moved[j] || self.moving[j]))
                .any(|j| {
                    now[j].is_some_and(|q| {
                        (p - q).norm() - r - w.radius(ObjIdx(j as u32)) <= START_GAP
                    })
                });
            if gripper > START_GAP && !pushed {
                self.at_a_distance.push(format!(
                    "o{k} at t = {t:.3} s, the gripper {:.2} mm away",
                    gripper * 1e3
                ));
            }
        }
        self.last = now;
        self.moving = moved;
    }
}

/// Ring seed 154 (noted in an earlier release: an object there seemed to start moving while
/// the gripper was 2.9 mm away). Checked step by step, in that release and this one, with
/// Rapier's 1 m length unit and with the world's 1 cm one: every object that starts to move
/// is within 0.5 mm of the gripper or of a body moving then — the held object, or a
/// neighbour pushed along; what moved at a gripper gap of millimetres was pushed by those.
/// Over every planner's episode, in both motions.
#[test]
fn nothing_starts_moving_at_a_distance_on_ring_seed_154() {
    let s = Scene::new(generate(&GenParams::ring(154, 9)).unwrap()).unwrap();
    let mut starts = 0;
    for k in PlannerKind::ALL {
        for motion in [Motion::Routed, Motion::Paper] {
            let cfg = SimConfig {
                motion,
                ..SimConfig::default()
            };
            let mut w = StartsByContact {
                last: vec![None; s.len()],
                moving: vec![false; s.len()],
                starts: 0,
                at_a_distance: Vec::new(),
            };
            run_episode(&s, &k.plan(&s).unwrap(), &cfg, &mut w);
            assert!(
                w.at_a_distance.is_empty(),
                "{k} {motion:?}: {:?}",
                w.at_a_distance
            );
            starts += w.starts;
        }
    }
    assert!(
        starts > 20,
        "only {starts} objects started moving: the test checks little"
    );
}

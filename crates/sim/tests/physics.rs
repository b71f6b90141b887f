//! Physics sanity: friction stopping distance, grasped objects stay attached and are towed
//! along the gripper's path, no tunnelling.

use declutter_geom::{ObjIdx, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_sim::{
    run_episode, Event, EventKind, Motion, NoObserver, Observer, SimConfig, TableWorld,
};
use nalgebra::Vector2;

/// The default config with the paper's motion (the plan's polyline and its reverse).
fn paper() -> SimConfig {
    SimConfig {
        motion: Motion::Paper,
        ..SimConfig::default()
    }
}

fn scene(objects: &str, open: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{ "name": "t", "table": {{ "width": 1.0, "depth": 1.0, "open": [{open}] }},
             "gripper": {{ "radius": 0.02, "home": [0.5, -0.05] }}, "objects": [{objects}] }}"#
    ))
    .unwrap()
}

#[test]
fn a_pushed_object_stops_where_coulomb_friction_says() {
    // v0²/(2 μ g) with μ = 0.4: 0.5 m/s → 31.9 mm. Tolerance: 3 % plus one step's travel
    // (the velocity-level model removes μ·g·dt per step, so the discrete stop is within a
    // step of the continuous one) plus f32 rounding.
    let cfg = SimConfig::default();
    for v0 in [0.2, 0.5, 1.0] {
        let s = scene(
            r#"{ "id": "t", "pos": [0.3, 0.5], "radius": 0.02, "target": true }"#,
            r#""bottom""#,
        );
        let mut w = TableWorld::new(&s, &cfg);
        w.set_velocity(ObjIdx(0), Vector2::new(v0, 0.0));
        for _ in 0..600 {
            w.step();
        }
        let moved = w.position(ObjIdx(0)).unwrap().x - 0.3;
        let want = v0 * v0 / (2.0 * cfg.table_friction * cfg.gravity);
        assert!(
            (moved - want).abs() <= 0.03 * want + v0 * cfg.dt + 1e-4,
            "v0 {v0}: moved {moved}, want {want}"
        );
    }
}

#[test]
fn nothing_tunnels_through_walls() {
    let cfg = SimConfig::default();
    let s = scene(
        r#"{ "id": "t", "pos": [0.5, 0.5], "radius": 0.02, "target": true }"#,
        r#""bottom""#,
    );
    for v in [
        Vector2::new(5.0, 0.0),
        Vector2::new(-5.0, 0.0),
        Vector2::new(0.0, 5.0),
        Vector2::new(3.0, 3.0),
    ] {
        let mut w = TableWorld::new(&s, &cfg);
        w.set_velocity(ObjIdx(0), v);
        for _ in 0..300 {
            w.step();
            let p = w.position(ObjIdx(0)).expect("a wall keeps it on the table");
            assert!(
                p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0,
                "escaped to {p:?}"
            );
        }
    }
    // Through the open bottom it falls off.
    let mut w = TableWorld::new(&s, &cfg);
    w.set_velocity(ObjIdx(0), Vector2::new(0.0, -5.0));
    let mut fell = false;
    for _ in 0..300 {
        fell |= !w.step().is_empty();
    }
    assert!(fell && !w.alive(ObjIdx(0)));
}

/// Records the distance between the gripper and the held object while carrying.
#[derive(Default)]
struct Carry {
    holding: bool,
    gaps: Vec<f64>,
    held_id: usize,
}

impl Observer for Carry {
    fn on_step(&mut self, _t: f64, w: &TableWorld) {
        if self.holding {
            if let Some(p) = w.position(ObjIdx(self.held_id as u32)) {
                self.gaps.push((p - w.gripper()).norm());
            }
        }
    }
    fn on_event(&mut self, e: &Event, _: &declutter_sim::Progress) {
        match &e.kind {
            EventKind::Grasp { .. } => self.holding = true,
            EventKind::Release { .. } => self.holding = false,
            _ => {}
        }
    }
}

#[test]
fn a_grasped_object_stays_attached_through_the_carry() {
    let s = scene(
        r#"{ "id": "t", "pos": [0.5, 0.6], "radius": 0.025, "target": true },
           { "id": "o", "pos": [0.5, 0.4], "radius": 0.025 }"#,
        r#""bottom""#,
    );
    let plan = PlannerKind::Baseline.plan(&s).unwrap();
    assert_eq!(plan.relocation_ids(&s), ["o"]);
    let mut obs = Carry {
        held_id: 1,
        ..Carry::default()
    };
    let ep = run_episode(&s, &plan, &SimConfig::default(), &mut obs);
    assert!(ep.metrics.success, "{:?}", ep.metrics.failure);
    assert_eq!(ep.metrics.relocated, 1);
    assert!(obs.gaps.len() > 100, "carry too short: {}", obs.gaps.len());
    let first = obs.gaps[0];
    assert!((first - 0.045).abs() < 0.002, "grasped at {first}");
    for g in &obs.gaps {
        assert!(
            (g - first).abs() < 1e-4,
            "held object drifted: {g} vs {first}"
        );
    }
}

#[test]
fn a_clear_path_costs_no_collisions_and_calibrated_time() {
    let s = scene(
        r#"{ "id": "t", "pos": [0.5, 0.3], "radius": 0.025, "target": true }"#,
        r#""bottom""#,
    );
    let plan = PlannerKind::MinRearrange.plan(&s).unwrap();
    // Paper motion: the calibration below is for the plan's straight legs.
    let ep = run_episode(&s, &plan, &paper(), &mut NoObserver);
    let m = &ep.metrics;
    assert!(m.success);
    assert_eq!((m.relocated, m.collisions, m.pushed_off), (0, 0, 0));
    // Approach 0.305 m (3.05 s + 0.5 s of ramps), grasp 11 s, carry 0.305 m back out and
    // 0.25 m on to the bin in one move (5.55 s + 0.5 s), release 9 s: 29.6 s.
    assert!(
        (m.task_time - 29.6).abs() < 0.1,
        "task time {}",
        m.task_time
    );
    let kinds: Vec<&str> = ep
        .events
        .iter()
        .map(|e| match e.kind {
            EventKind::Grasp { .. } => "grasp",
            EventKind::Release { .. } => "release",
            EventKind::Success => "success",
            _ => "other",
        })
        .collect();
    assert_eq!(kinds, ["grasp", "release", "success"]);
}

/// One carry: the gripper's and the held object's positions at every step.
type Carried = (Vec<nalgebra::Point2<f64>>, Vec<nalgebra::Point2<f64>>);

/// Records every carry.
struct Tow {
    held: Option<ObjIdx>,
    carries: Vec<Carried>,
}

impl Observer for Tow {
    fn on_step(&mut self, _t: f64, w: &TableWorld) {
        if let (Some(h), Some(c)) = (self.held, self.carries.last_mut()) {
            if let Some(p) = w.position(h) {
                c.0.push(w.gripper());
                c.1.push(p);
            }
        }
    }
    fn on_event(&mut self, e: &Event, _: &declutter_sim::Progress) {
        match &e.kind {
            EventKind::Grasp { object } => {
                self.held = Some(*object);
                self.carries.push((Vec::new(), Vec::new()));
            }
            EventKind::Release { .. } => self.held = None,
            _ => {}
        }
    }
}

fn dist_to_polyline(p: nalgebra::Point2<f64>, pts: &[nalgebra::Point2<f64>]) -> f64 {
    pts.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let t = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (w[0] + d * t - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_carried_object_is_towed_along_the_grippers_own_path() {
    // The shelf of Fig. 1: min-rearrange's path bends round obstacles, so the way out has
    // corners where a fixed grasp offset would swing the object wide.
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/paper-fig1-shelf.json"),
    )
    .unwrap();
    let s = Scene::from_json(&text).unwrap();
    let plan = PlannerKind::MinRearrange.plan(&s).unwrap();
    let mut obs = Tow {
        held: None,
        carries: Vec::new(),
    };
    // Paper motion: the object follows the gripper's path from the grasp on (routed motion
    // first translates the pair together, off that path, for its extraction step).
    let ep = run_episode(&s, &plan, &paper(), &mut obs);
    assert!(ep.metrics.success, "{:?}", ep.metrics.failure);
    let carries = obs.carries;
    assert_eq!(carries.len(), plan.relocations.len() + 1);
    let mut bent = 0;
    for (grip, obj) in &carries {
        assert!(grip.len() > 100);
        let first_gap = (obj[0] - grip[0]).norm();
        let mut trail = vec![obj[0]];
        for (k, (g, p)) in grip.iter().zip(obj).enumerate() {
            trail.push(*g);
            let off = dist_to_polyline(*p, &trail);
            assert!(
                off < 5e-4,
                "carry step {k}: object {off} m off the gripper's path"
            );
            let gap = (p - g).norm();
            assert!(
                gap <= first_gap + 1e-4,
                "object stretched away: {gap} > {first_gap}"
            );
            if gap < first_gap - 1e-3 {
                bent += 1;
            }
        }
    }
    assert!(
        bent > 0,
        "no carry went round a corner; the test proves nothing"
    );
}

/// The gripper circles a resting disc at a few millimetres' gap (as a routed move does round
/// a kept object at the clearance) and must not move it: nothing touches it. (Rapier's
/// default contact recycling kept a stale contact for such a pair and dragged the disc
/// along at up to 0.8 mm a step; `TableWorld` turns it off.)
#[test]
fn a_gripper_passing_at_a_gap_does_not_move_an_object() {
    let cfg = SimConfig::default();
    let s = scene(
        r#"{ "id": "t", "pos": [0.5, 0.5], "radius": 0.02, "target": true }"#,
        r#""bottom""#,
    );
    let c = nalgebra::Point2::new(0.5, 0.5);
    for gap in [0.001, 0.003, 0.006] {
        let mut w = TableWorld::new(&s, &cfg);
        let r = 0.02 + 0.02 + gap;
        // Come in radially to the gap, then go half way round at 0.1 m/s.
        for k in 0..=30 {
            let d = 0.05 - (0.05 - r) * f64::from(k) / 30.0;
            w.move_gripper(c + Vector2::new(-d, 0.0));
            w.step();
        }
        let steps = (std::f64::consts::PI * r / (0.1 * cfg.dt)).ceil() as u32;
        for k in 0..=steps {
            let a = std::f64::consts::PI * (1.0 - f64::from(k) / f64::from(steps));
            w.move_gripper(c + Vector2::new(a.cos(), a.sin()) * r);
            w.step();
        }
        let moved = (w.position(ObjIdx(0)).unwrap() - c).norm();
        assert!(moved < 1e-6, "gap {gap}: the disc moved {moved} m");
    }
}

/// Checks the counts it is handed with each event against the events so far.
#[derive(Default)]
struct TallyCheck {
    target: Option<ObjIdx>,
    last: declutter_sim::Progress,
    stages: Vec<(declutter_sim::Stage, Option<ObjIdx>)>,
    events: usize,
}

impl Observer for TallyCheck {
    fn on_event(&mut self, e: &Event, progress: &declutter_sim::Progress) {
        let mut want = self.last;
        (want.stage, want.object) = (progress.stage, progress.object);
        match &e.kind {
            EventKind::Release { object } if Some(*object) != self.target => want.relocated += 1,
            EventKind::Collision { stage, .. } => {
                want.collisions += 1;
                *want.by_stage.get_mut(*stage) += 1;
            }
            _ => {}
        }
        assert_eq!(*progress, want, "after {e:?}");
        self.last = *progress;
        self.stages.push((progress.stage, progress.object));
        self.events += 1;
    }
}

#[test]
fn observers_get_the_executors_counts_and_they_end_as_the_metrics() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
    let mut collided = 0;
    for name in ["paper-fig2", "gen-s5-n30", "gen-s1-n9", "paper-fig1-shelf"] {
        let s = Scene::from_json(&std::fs::read_to_string(format!("{dir}{name}.json")).unwrap())
            .unwrap();
        for (kind, cfg) in [
            (PlannerKind::MinRearrange, SimConfig::default()),
            (PlannerKind::Baseline, paper()),
        ] {
            let plan = kind.plan(&s).unwrap();
            let mut obs = TallyCheck {
                target: Some(s.target()),
                ..TallyCheck::default()
            };
            let ep = run_episode(&s, &plan, &cfg, &mut obs);
            let m = &ep.metrics;
            assert!(obs.events > 0, "{name} {kind}");
            assert_eq!(
                (obs.last.relocated, obs.last.collisions, obs.last.by_stage),
                (m.relocated, m.collisions, m.collisions_by_stage),
                "{name} {kind}"
            );
            assert_eq!(obs.last.a_plus_b(), m.a_plus_b);
            collided += m.collisions;
        }
    }
    assert!(
        collided > 0,
        "no episode collided: the stage counts went unchecked"
    );
}

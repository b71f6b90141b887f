//! Executing a plan in the tabletop world and accounting for collisions.
//!
//! For each relocation in order, then the target: move from `home` along the plan's path to
//! contact with the object at its *current* pose, dwell for the grasp, attach it (it becomes
//! kinematic and rides with the gripper), carry it back out along the reversed approach and
//! on to the bin, dwell for the release, drop it (it leaves the physics), and go back home.
//!
//! A collision is counted as in the paper: a contact episode between the gripper (or the
//! object it carries) and any other object that displaces that object by more than
//! `collision_threshold` between the contact's start and its end. The object being
//! approached or carried is not a collision partner.

use crate::config::SimConfig;
use crate::episode::{Episode, Event, EventKind, Fnv, Metrics};
use crate::motion::Mover;
use crate::world::TableWorld;
use declutter_geom::{ObjIdx, Scene, Side};
use declutter_plan::Plan;
use nalgebra::{Point2, Vector2};

/// Watches an episode as it runs; the simulator never knows what it is for.
pub trait Observer {
    /// Called after every physics step.
    fn on_step(&mut self, _t: f64, _world: &TableWorld) {}
    /// Called for every event, as it happens.
    fn on_event(&mut self, _event: &Event) {}
}

/// An observer that does nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Where relocated objects go: `bin_offset` beyond `home`, away from the open side it faces.
pub fn bin_position(scene: &Scene, cfg: &SimConfig) -> Point2<f64> {
    let h = scene.home();
    let (w, d) = (scene.width(), scene.depth());
    let beyond = [
        (Side::Bottom, h.y < 0.0),
        (Side::Right, h.x > w),
        (Side::Top, h.y > d),
        (Side::Left, h.x < 0.0),
    ];
    let side = beyond
        .iter()
        .find(|(s, b)| *b && scene.is_open(*s))
        .map_or(Side::Bottom, |x| x.0);
    let n = match side {
        Side::Bottom => Vector2::new(0.0, -1.0),
        Side::Right => Vector2::new(1.0, 0.0),
        Side::Top => Vector2::new(0.0, 1.0),
        Side::Left => Vector2::new(-1.0, 0.0),
    };
    h + n * cfg.bin_offset
}

/// The prefix of `path` up to the first point where a disc of radius `reach` around it
/// touches `c`; if the path never gets that close, the prefix to its closest point and then
/// straight to contact.
pub fn approach_path(path: &[Point2<f64>], c: Point2<f64>, reach: f64) -> Vec<Point2<f64>> {
    let mut out = vec![path[0]];
    if (path[0] - c).norm() <= reach {
        return out;
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = b - a;
        let f = a - c;
        let (aa, bb, cc) = (
            d.norm_squared(),
            f.dot(&d),
            f.norm_squared() - reach * reach,
        );
        let disc = bb * bb - aa * cc;
        if aa > 0.0 && disc >= 0.0 {
            let t = (-bb - disc.sqrt()) / aa;
            if (0.0..=1.0).contains(&t) {
                out.push(a + d * t);
                return out;
            }
        }
        out.push(b);
    }
    // Never within reach: back up to the closest point, then go straight in.
    let mut best = (f64::INFINITY, 0usize, path[0]);
    for (k, w) in path.windows(2).enumerate() {
        let d = w[1] - w[0];
        let t = if d.norm_squared() > 0.0 {
            ((c - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = w[0] + d * t;
        let dist = (q - c).norm();
        if dist < best.0 {
            best = (dist, k, q);
        }
    }
    let mut out: Vec<Point2<f64>> = path[..=best.1].to_vec();
    out.push(best.2);
    let v = best.2 - c;
    let n = v.norm();
    let contact = if n > 0.0 { c + v * (reach / n) } else { c };
    out.push(contact);
    out
}

struct Run<'a> {
    scene: &'a Scene,
    cfg: &'a SimConfig,
    world: TableWorld,
    t: f64,
    steps: u64,
    travel: f64,
    events: Vec<Event>,
    /// Contact start positions, per object.
    contact: Vec<Option<Point2<f64>>>,
    /// Objects that are neither collision partners now (being fetched or carried).
    busy: Option<ObjIdx>,
    held: Option<(ObjIdx, Vector2<f64>)>,
    collisions: usize,
    disturbed: Vec<bool>,
    pushed_off: usize,
}

impl Run<'_> {
    fn event(&mut self, kind: EventKind, obs: &mut dyn Observer) {
        let e = Event { t: self.t, kind };
        obs.on_event(&e);
        self.events.push(e);
    }

    fn over_time(&self) -> bool {
        self.t > self.cfg.time_limit
    }

    /// One physics step with the gripper commanded to `p`.
    fn step(&mut self, p: Point2<f64>, obs: &mut dyn Observer) {
        let before = self.world.gripper();
        self.world.move_gripper(p);
        if let Some((h, off)) = self.held {
            self.world.move_held(h, p + off);
        }
        let fell = self.world.step();
        self.t += self.cfg.dt;
        self.steps += 1;
        self.travel += (self.world.gripper() - before).norm();
        for i in fell {
            self.pushed_off += 1;
            let id = self.scene.id(i).to_string();
            if let Some(start) = self.contact[i.index()].take() {
                // Pushed off while in contact: the contact moved it far.
                let _ = start;
                self.count_collision(i, f64::INFINITY, obs);
            }
            self.event(EventKind::PushedOff { id }, obs);
        }
        self.account(obs);
        obs.on_step(self.t, &self.world);
    }

    fn count_collision(&mut self, i: ObjIdx, displacement: f64, obs: &mut dyn Observer) {
        if displacement > self.cfg.collision_threshold {
            self.collisions += 1;
            self.disturbed[i.index()] = true;
            let id = self.scene.id(i).to_string();
            self.event(
                EventKind::Collision {
                    id,
                    displacement: if displacement.is_finite() {
                        displacement
                    } else {
                        -1.0
                    },
                },
                obs,
            );
        }
    }

    /// Open and close contact episodes.
    fn account(&mut self, obs: &mut dyn Observer) {
        let g = self.world.gripper();
        let gr = self.world.gripper_radius();
        let held = self
            .held
            .and_then(|(h, _)| self.world.position(h).map(|p| (p, self.world.radius(h))));
        let (on, off) = (self.cfg.contact_tolerance, self.cfg.contact_release);
        for k in 0..self.world.len() {
            let i = ObjIdx(k as u32);
            if Some(i) == self.busy || self.held.map(|h| h.0) == Some(i) {
                continue;
            }
            let Some(p) = self.world.position(i) else {
                continue;
            };
            let r = self.world.radius(i);
            let gap = ((p - g).norm() - gr - r)
                .min(held.map_or(f64::INFINITY, |(hp, hr)| (p - hp).norm() - hr - r));
            match (self.contact[k], gap) {
                (None, gap) if gap <= on => self.contact[k] = Some(p),
                (Some(start), gap) if gap > off => {
                    self.contact[k] = None;
                    self.count_collision(i, (p - start).norm(), obs);
                }
                _ => {}
            }
        }
    }

    /// Move along `path`; `false` if the time limit ran out.
    fn travel_along(&mut self, path: Vec<Point2<f64>>, obs: &mut dyn Observer) -> bool {
        self.tow_along(path, None, obs)
    }

    /// Move along `path` towing the held object along `trail`: when the gripper has
    /// travelled `s` along `path`, the object is at arc length `s` of `trail`, which starts
    /// at the object and runs through the gripper's start onto `path`. So the object goes
    /// exactly where the gripper went (the wrist turns the grasp into each new direction)
    /// instead of swinging wide at every corner at a fixed offset.
    fn tow_along(
        &mut self,
        path: Vec<Point2<f64>>,
        trail: Option<&Mover>,
        obs: &mut dyn Observer,
    ) -> bool {
        let mut m = Mover::new(path, self.cfg.gripper_speed, self.cfg.gripper_accel);
        while !m.done() {
            let p = m.advance(self.cfg.dt);
            if let (Some(trail), Some((h, _))) = (trail, self.held) {
                self.held = Some((h, trail.position_at(m.travelled()) - p));
            }
            self.step(p, obs);
            if self.over_time() {
                return false;
            }
        }
        true
    }

    /// Stay put for `secs`; `false` if the time limit ran out.
    fn dwell(&mut self, secs: f64, obs: &mut dyn Observer) -> bool {
        let p = self.world.gripper();
        let n = (secs / self.cfg.dt).round() as u64;
        for _ in 0..n {
            self.step(p, obs);
            if self.over_time() {
                return false;
            }
        }
        true
    }
}

/// Execute `plan` on `scene` and measure it. Deterministic: the same scene, plan and config
/// give the same [`Episode`], bit for bit.
pub fn run_episode(scene: &Scene, plan: &Plan, cfg: &SimConfig, obs: &mut dyn Observer) -> Episode {
    let n = scene.len();
    let mut run = Run {
        scene,
        cfg,
        world: TableWorld::new(scene, cfg),
        t: 0.0,
        steps: 0,
        travel: 0.0,
        events: Vec::new(),
        contact: vec![None; n],
        busy: None,
        held: None,
        collisions: 0,
        disturbed: vec![false; n],
        pushed_off: 0,
    };
    let home = scene.home();
    let bin = bin_position(scene, cfg);
    let target = scene.target();
    let mut order = plan.relocations.clone();
    order.push(target);
    let mut relocated = 0;
    let mut failure: Option<String> = None;
    let g = scene.gripper_radius();
    for &o in &order {
        let id = scene.id(o).to_string();
        let Some(c) = run.world.position(o) else {
            failure = Some(format!("object '{id}' is no longer on the table"));
            break;
        };
        run.busy = Some(o);
        let approach = approach_path(&plan.path, c, g + run.world.radius(o));
        if !run.travel_along(approach.clone(), obs) {
            failure = Some(format!(
                "time limit of {} s reached while approaching '{id}'",
                cfg.time_limit
            ));
            break;
        }
        // The object may have been pushed while the gripper came: close in on its current
        // pose (up to three straight corrective moves) until they touch.
        let reach = g + run.world.radius(o);
        let mut approach = approach;
        let mut lost = false;
        for _ in 0..3 {
            let Some(c) = run.world.position(o) else {
                lost = true;
                break;
            };
            let gp = run.world.gripper();
            if (c - gp).norm() - reach <= cfg.contact_tolerance {
                break;
            }
            let v = gp - c;
            let contact = c + v * (reach / v.norm().max(1e-12));
            approach.push(contact);
            if !run.travel_along(vec![gp, contact], obs) {
                break;
            }
        }
        if run.over_time() {
            failure = Some(format!(
                "time limit of {} s reached while approaching '{id}'",
                cfg.time_limit
            ));
            break;
        }
        let Some(c) = run.world.position(o).filter(|_| !lost) else {
            failure = Some(format!(
                "object '{id}' fell off the table during the approach"
            ));
            break;
        };
        let gap = (c - run.world.gripper()).norm() - reach;
        if gap > 0.01 {
            failure = Some(format!(
                "gripper cannot reach '{id}' (stopped {gap:.3} m short)"
            ));
            break;
        }
        if !run.dwell(cfg.grasp_time, obs) {
            failure = Some(format!(
                "time limit of {} s reached while grasping '{id}'",
                cfg.time_limit
            ));
            break;
        }
        let Some(c) = run.world.position(o) else {
            failure = Some(format!("object '{id}' fell off the table during the grasp"));
            break;
        };
        run.world.grasp(o);
        run.held = Some((o, c - run.world.gripper()));
        run.event(EventKind::Grasp { id: id.clone() }, obs);
        let mut out: Vec<Point2<f64>> = vec![run.world.gripper()];
        out.extend(approach.iter().rev().skip(1));
        out.push(bin);
        let trail = Mover::new(
            std::iter::once(c).chain(out.iter().copied()).collect(),
            cfg.gripper_speed,
            cfg.gripper_accel,
        );
        if !run.tow_along(out, Some(&trail), obs) || !run.dwell(cfg.release_time, obs) {
            failure = Some(format!(
                "time limit of {} s reached while carrying '{id}'",
                cfg.time_limit
            ));
            break;
        }
        run.world.remove(o);
        run.held = None;
        run.busy = None;
        run.event(EventKind::Release { id: id.clone() }, obs);
        if o == target {
            run.event(EventKind::Success, obs);
            break;
        }
        relocated += 1;
        if !run.travel_along(vec![bin, home], obs) {
            failure = Some(format!(
                "time limit of {} s reached returning home",
                cfg.time_limit
            ));
            break;
        }
    }
    // Close contacts still open at the end.
    for k in 0..n {
        if let (Some(start), Some(p)) = (run.contact[k], run.world.position(ObjIdx(k as u32))) {
            run.contact[k] = None;
            run.count_collision(ObjIdx(k as u32), (p - start).norm(), obs);
        }
    }
    if let Some(reason) = &failure {
        run.event(
            EventKind::Failure {
                reason: reason.clone(),
            },
            obs,
        );
    }
    let success = failure.is_none();
    let mut h = Fnv::default();
    for i in scene.indices() {
        match run.world.pose(i) {
            Some((p, a)) => {
                h.u64(1);
                h.f64(p.x);
                h.f64(p.y);
                h.f64(a);
            }
            None => h.u64(0),
        }
    }
    for v in [
        relocated as u64,
        run.collisions as u64,
        run.pushed_off as u64,
        run.steps,
        u64::from(success),
    ] {
        h.u64(v);
    }
    h.f64(run.t);
    h.f64(run.travel);
    let metrics = Metrics {
        planner: plan.planner.to_string(),
        relocated,
        collisions: run.collisions,
        a_plus_b: relocated + run.collisions,
        disturbed: run.disturbed.iter().filter(|&&d| d).count(),
        pushed_off: run.pushed_off,
        task_time: run.t,
        travel: run.travel,
        success,
        failure,
        steps: run.steps,
        digest: format!("{:016x}", h.finish()),
    };
    Episode {
        metrics,
        events: run.events,
    }
}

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
use crate::failure::{Failure, Phase};
use crate::legs::{approach_path, bin_position};
use crate::motion::Mover;
use crate::world::TableWorld;
use declutter_geom::{ObjIdx, Scene};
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

/// Most straight corrective moves after an approach, closing in on an object that moved.
const CORRECTIONS: usize = 3;

/// How far (m) the gripper may stop short of an object and still grasp it.
const GRASP_REACH: f64 = 0.01;

/// Guard against dividing by a zero distance when closing in on an object.
const MIN_DISTANCE: f64 = 1e-12;

/// One episode in progress: the world, the clock and the accounting.
struct Run<'a> {
    scene: &'a Scene,
    plan: &'a Plan,
    cfg: &'a SimConfig,
    obs: &'a mut dyn Observer,
    world: TableWorld,
    bin: Point2<f64>,
    t: f64,
    steps: u64,
    travel: f64,
    events: Vec<Event>,
    /// Contact start positions, per object.
    contact: Vec<Option<Point2<f64>>>,
    /// The object being fetched or carried (not a collision partner).
    busy: Option<ObjIdx>,
    /// The carried object and its offset from the gripper.
    held: Option<(ObjIdx, Vector2<f64>)>,
    relocated: usize,
    collisions: usize,
    disturbed: Vec<bool>,
    pushed_off: usize,
}

/// Execute `plan` on `scene` and measure it. Deterministic: the same scene, plan and config
/// give the same [`Episode`], bit for bit.
///
/// For each relocation in order, then the target, the phases of [`Phase`]: approach,
/// grasp, carry out, release and (unless it was the target) return home. The first phase
/// that fails ends the episode with a [`Failure`].
pub fn run_episode(scene: &Scene, plan: &Plan, cfg: &SimConfig, obs: &mut dyn Observer) -> Episode {
    let mut run = Run::new(scene, plan, cfg, obs);
    let outcome = run.retrieve_all();
    run.finish(outcome)
}

impl<'a> Run<'a> {
    fn new(
        scene: &'a Scene,
        plan: &'a Plan,
        cfg: &'a SimConfig,
        obs: &'a mut dyn Observer,
    ) -> Self {
        let n = scene.len();
        Run {
            scene,
            plan,
            cfg,
            obs,
            world: TableWorld::new(scene, cfg),
            bin: bin_position(scene, cfg),
            t: 0.0,
            steps: 0,
            travel: 0.0,
            events: Vec::new(),
            contact: vec![None; n],
            busy: None,
            held: None,
            relocated: 0,
            collisions: 0,
            disturbed: vec![false; n],
            pushed_off: 0,
        }
    }

    /// Every relocation in order, then the target.
    fn retrieve_all(&mut self) -> Result<(), Failure> {
        let target = self.scene.target();
        let order: Vec<ObjIdx> = self
            .plan
            .relocations
            .iter()
            .copied()
            .chain([target])
            .collect();
        for o in order {
            let approach = self.approach(o)?;
            let c = self.grasp(o)?;
            self.carry_out(o, c, &approach)?;
            self.release(o)?;
            if o == target {
                self.event(EventKind::Success);
                return Ok(());
            }
            self.relocated += 1;
            self.return_home()?;
        }
        Ok(())
    }

    fn id(&self, o: ObjIdx) -> String {
        self.scene.id(o).to_string()
    }

    fn time_limit(&self, phase: Phase, o: Option<ObjIdx>) -> Failure {
        Failure::TimeLimit {
            limit: self.cfg.time_limit,
            phase,
            id: o.map(|o| self.id(o)),
        }
    }

    /// Move from `home` along the plan's path to contact with `o` at its current pose, then
    /// close in on it if it was pushed meanwhile. Returns the path travelled.
    fn approach(&mut self, o: ObjIdx) -> Result<Vec<Point2<f64>>, Failure> {
        let c = (self.world.position(o)).ok_or_else(|| Failure::NotOnTable { id: self.id(o) })?;
        self.busy = Some(o);
        let reach = self.scene.gripper_radius() + self.world.radius(o);
        let mut approach = approach_path(&self.plan.path, c, reach);
        if !self.travel_along(approach.clone()) {
            return Err(self.time_limit(Phase::Approach, Some(o)));
        }
        let lost = self.close_in(o, reach, &mut approach);
        if self.over_time() {
            return Err(self.time_limit(Phase::Approach, Some(o)));
        }
        let Some(c) = self.world.position(o).filter(|_| !lost) else {
            return Err(Failure::FellOff {
                id: self.id(o),
                phase: Phase::Approach,
            });
        };
        let gap = (c - self.world.gripper()).norm() - reach;
        if gap > GRASP_REACH {
            return Err(Failure::ShortOf {
                id: self.id(o),
                gap,
            });
        }
        Ok(approach)
    }

    /// The object may have been pushed while the gripper came: close in on its current
    /// pose (up to [`CORRECTIONS`] straight moves, each appended to `approach`) until they
    /// touch. Returns whether the object left the table meanwhile.
    fn close_in(&mut self, o: ObjIdx, reach: f64, approach: &mut Vec<Point2<f64>>) -> bool {
        for _ in 0..CORRECTIONS {
            let Some(c) = self.world.position(o) else {
                return true;
            };
            let gp = self.world.gripper();
            if (c - gp).norm() - reach <= self.cfg.contact_tolerance {
                break;
            }
            let v = gp - c;
            let contact = c + v * (reach / v.norm().max(MIN_DISTANCE));
            approach.push(contact);
            if !self.travel_along(vec![gp, contact]) {
                break;
            }
        }
        false
    }

    /// Dwell in contact for the grasp time, then attach `o`. Returns where it was grasped.
    fn grasp(&mut self, o: ObjIdx) -> Result<Point2<f64>, Failure> {
        if !self.dwell(self.cfg.grasp_time) {
            return Err(self.time_limit(Phase::Grasp, Some(o)));
        }
        let Some(c) = self.world.position(o) else {
            return Err(Failure::FellOff {
                id: self.id(o),
                phase: Phase::Grasp,
            });
        };
        self.world.grasp(o);
        self.held = Some((o, c - self.world.gripper()));
        self.event(EventKind::Grasp { object: o });
        Ok(c)
    }

    /// Carry `o` (grasped at `c`) back out along the reversed approach and on to the bin,
    /// towed along the gripper's own path.
    fn carry_out(
        &mut self,
        o: ObjIdx,
        c: Point2<f64>,
        approach: &[Point2<f64>],
    ) -> Result<(), Failure> {
        let mut out: Vec<Point2<f64>> = vec![self.world.gripper()];
        out.extend(approach.iter().rev().skip(1));
        out.push(self.bin);
        let trail = Mover::new(
            std::iter::once(c).chain(out.iter().copied()).collect(),
            self.cfg.gripper_speed,
            self.cfg.gripper_accel,
        );
        if !self.tow_along(out, Some(&trail)) {
            return Err(self.time_limit(Phase::CarryOut, Some(o)));
        }
        Ok(())
    }

    /// Dwell at the bin for the release time, then drop `o` (it leaves the physics).
    fn release(&mut self, o: ObjIdx) -> Result<(), Failure> {
        if !self.dwell(self.cfg.release_time) {
            return Err(self.time_limit(Phase::Release, Some(o)));
        }
        self.world.remove(o);
        self.held = None;
        self.busy = None;
        self.event(EventKind::Release { object: o });
        Ok(())
    }

    /// Go from the bin back to `home`.
    fn return_home(&mut self) -> Result<(), Failure> {
        if !self.travel_along(vec![self.bin, self.scene.home()]) {
            return Err(self.time_limit(Phase::ReturnHome, None));
        }
        Ok(())
    }

    fn event(&mut self, kind: EventKind) {
        let e = Event { t: self.t, kind };
        self.obs.on_event(&e);
        self.events.push(e);
    }

    fn over_time(&self) -> bool {
        self.t > self.cfg.time_limit
    }

    /// One physics step with the gripper commanded to `p`.
    fn step(&mut self, p: Point2<f64>) {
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
            if self.contact[i.index()].take().is_some() {
                // Pushed off while in contact: the contact moved it without bound.
                self.count_collision(i, None);
            }
            self.event(EventKind::PushedOff { object: i });
        }
        self.account();
        self.obs.on_step(self.t, &self.world);
    }

    /// Count a contact that displaced `i` by `displacement` (`None`: off the table) if that
    /// is more than the collision threshold.
    fn count_collision(&mut self, i: ObjIdx, displacement: Option<f64>) {
        if displacement.is_none_or(|d| d > self.cfg.collision_threshold) {
            self.collisions += 1;
            self.disturbed[i.index()] = true;
            self.event(EventKind::Collision {
                object: i,
                displacement,
            });
        }
    }

    /// Open and close contact episodes.
    fn account(&mut self) {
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
                    self.count_collision(i, Some((p - start).norm()));
                }
                _ => {}
            }
        }
    }

    /// Move along `path`; `false` if the time limit ran out.
    fn travel_along(&mut self, path: Vec<Point2<f64>>) -> bool {
        self.tow_along(path, None)
    }

    /// Move along `path` towing the held object along `trail`: when the gripper has
    /// travelled `s` along `path`, the object is at arc length `s` of `trail`, which starts
    /// at the object and runs through the gripper's start onto `path`. So the object goes
    /// exactly where the gripper went (the wrist turns the grasp into each new direction)
    /// instead of swinging wide at every corner at a fixed offset.
    fn tow_along(&mut self, path: Vec<Point2<f64>>, trail: Option<&Mover>) -> bool {
        let mut m = Mover::new(path, self.cfg.gripper_speed, self.cfg.gripper_accel);
        while !m.done() {
            let p = m.advance(self.cfg.dt);
            if let (Some(trail), Some((h, _))) = (trail, self.held) {
                self.held = Some((h, trail.position_at(m.travelled()) - p));
            }
            self.step(p);
            if self.over_time() {
                return false;
            }
        }
        true
    }

    /// Stay put for `secs`; `false` if the time limit ran out.
    fn dwell(&mut self, secs: f64) -> bool {
        let p = self.world.gripper();
        let n = (secs / self.cfg.dt).round() as u64;
        for _ in 0..n {
            self.step(p);
            if self.over_time() {
                return false;
            }
        }
        true
    }

    /// Close the contacts still open, log the failure if any, and measure the episode.
    fn finish(mut self, outcome: Result<(), Failure>) -> Episode {
        for k in 0..self.scene.len() {
            let i = ObjIdx(k as u32);
            if let (Some(start), Some(p)) = (self.contact[k], self.world.position(i)) {
                self.contact[k] = None;
                self.count_collision(i, Some((p - start).norm()));
            }
        }
        let failure = outcome.err();
        if let Some(f) = &failure {
            self.event(EventKind::Failure { failure: f.clone() });
        }
        let success = failure.is_none();
        let metrics = Metrics {
            planner: self.plan.planner,
            relocated: self.relocated,
            collisions: self.collisions,
            a_plus_b: self.relocated + self.collisions,
            disturbed: self.disturbed.iter().filter(|&&d| d).count(),
            pushed_off: self.pushed_off,
            task_time: self.t,
            travel: self.travel,
            success,
            failure,
            steps: self.steps,
            digest: format!("{:016x}", self.digest(success)),
        };
        Episode {
            metrics,
            events: self.events,
        }
    }

    /// FNV-1a of every final pose's bits and the counts.
    fn digest(&self, success: bool) -> u64 {
        let mut h = Fnv::default();
        for i in self.scene.indices() {
            match self.world.pose(i) {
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
            self.relocated as u64,
            self.collisions as u64,
            self.pushed_off as u64,
            self.steps,
            u64::from(success),
        ] {
            h.u64(v);
        }
        h.f64(self.t);
        h.f64(self.travel);
        h.finish()
    }
}

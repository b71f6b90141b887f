//! Executing a plan in the tabletop world and accounting for collisions.
//!
//! For each relocation in order, then the target: move from `home` to contact with the
//! object at its *current* pose, dwell for the grasp, attach it (it becomes kinematic and
//! rides with the gripper), carry it out to the bin, dwell for the release, drop it (it
//! leaves the physics), and go back home. How the gripper moves is the [`Motion`]: along the
//! plan's path and its reverse (paper), or routed in the perceived state (`moves.rs`). With
//! `replan`, the planner runs again after each relocation.
//!
//! No move enters a wall: every pose the executor commands keeps the gripper, and the object
//! it holds, out of the walls grown by their radii (a pose inside is moved to the band's
//! edge, [`declutter_geom::internals::WallSpace::push_out`]; where that cannot be done the episode fails
//! with [`Failure::IntoWall`]). After every step the deepest penetration into a wall and
//! overlap of two bodies are measured (`penetration.rs`), and the gripper or held object
//! starting to touch a wall is an event.
//!
//! Steps in which nothing can interact coast: Rapier is not stepped, everything else a step
//! does that could matter is (`coast.rs`).
//!
//! A collision is counted as in the paper: a contact episode between the gripper (or the
//! object it carries) and any other object that displaces that object by more than
//! `collision_threshold` between the contact's start and its end. The object being
//! approached or carried is not a collision partner.

mod drive;

pub use drive::{Control, Grip};

use crate::coast::{Room, COAST_MARGIN};
use crate::config::{Motion, SimConfig};
use crate::episode::{Episode, Event, EventKind, Metrics, Progress};
use crate::failure::{Failure, Phase};
use crate::legs::{approach_path, bin_position};
use crate::motion::Mover;
use crate::moves;
use crate::penetration::{self, Maxima};
use crate::push::{push_limit, JAM_TIME, NO_PROGRESS, SQUEEZED};
use crate::shaped_moves;
use crate::world::{Body, TableWorld};
use declutter_geom::{Digest, Fnv1a, ObjIdx, Outline, Scene, Side, Walls};
use declutter_plan::{Plan, PlanOptions, Planner, PlannerKind, Stage};
use nalgebra::{Point2, Vector2};
use std::borrow::Cow;

/// Watches an episode as it runs; the simulator never knows what it is for.
pub trait Observer {
    /// Called after every step, simulated or coasted (fast-forward, `coast.rs`: the world
    /// then shows the kinematic poses the step would have left and every object where it
    /// rests), so an observer sampling at its own rate sees the true state at every time.
    fn on_step(&mut self, _t: f64, _world: &TableWorld) {}
    /// Called for every event, as it happens, with the episode so far just after it (the
    /// executor's own counts: a release into the bin has counted its obstacle, a collision
    /// itself).
    fn on_event(&mut self, _event: &Event, _progress: &Progress) {}
    /// Called when an approach or an obstacle's carry-out begins — the changes of
    /// [`Progress::stage`] and [`Progress::object`] that no event marks — with the episode
    /// so far.
    fn on_progress(&mut self, _t: f64, _progress: &Progress) {}
    /// Called once at the end, after the last event (the final release and the success, or
    /// the failure), with the final world: the state after the last step may not be it
    /// (a release takes the object out of the world without a step).
    fn on_finish(&mut self, _t: f64, _world: &TableWorld) {}
}

/// An observer that does nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Most straight corrective moves after a paper-motion approach, closing in on an object
/// that moved.
const CORRECTIONS: usize = 3;

/// Most re-routed corrective moves in routed motion (closed loop: each move is planned to
/// the object's pose as perceived then).
const CLOSED_LOOP_CORRECTIONS: usize = 10;

/// How many times a routed carry-out that jams is planned again from where it stopped.
const JAM_REROUTES: usize = 2;

/// How far (m) the gripper may stop short of an object and still grasp it.
const GRASP_REACH: f64 = 0.01;

/// Guard against dividing by a zero distance when closing in on an object.
const MIN_DISTANCE: f64 = 1e-12;

/// Where a coasting step leaves the gripper and the held object, and whether neither moves.
#[derive(Debug, Clone, Copy)]
struct CoastStep {
    gripper: Point2<f64>,
    held: Option<(ObjIdx, Point2<f64>)>,
    still: bool,
}

/// What the gripper holds, and at which offset (its coordinates' bits): what the walls'
/// C-space of a step depends on.
type HeldKey = Option<(ObjIdx, u64, u64)>;

/// One episode in progress: the world, the clock and the accounting.
pub(crate) struct Run<'a, O: Observer + ?Sized> {
    scene: Cow<'a, Scene>,
    /// The planner whose plan is executed (and runs again with `replan`); `None` for an
    /// episode driven object by object ([`crate::retrieval::Retrieval`]).
    planner: Option<PlannerKind>,
    cfg: Cow<'a, SimConfig>,
    obs: &'a mut O,
    pub(crate) world: TableWorld,
    bin: Point2<f64>,
    /// The episode's time limit (s), scaled with the plan.
    pub(crate) limit: f64,
    pub(crate) t: f64,
    steps: u64,
    travel: f64,
    events: Vec<Event>,
    /// Contact start positions and the stage they started in, per object.
    contact: Vec<Option<(Point2<f64>, Stage)>>,
    /// A, B and B by stage so far, the stage and the object being fetched or carried.
    pub(crate) progress: Progress,
    /// Smallest clearance kept by a routed move, m.
    min_clearance: Option<f64>,
    /// Routed moves that found no path and fell back to the plan's path.
    unrouted: usize,
    reapproaches: usize,
    /// The current plan's path (the plan's, or the last replan's; for a driven episode
    /// just `home`, so a paper-motion approach is straight from it).
    path: Vec<Point2<f64>>,
    replans: usize,
    plan_changes: usize,
    /// The carried object and its offset from the gripper.
    held: Option<(ObjIdx, Vector2<f64>)>,
    /// Objects dropped into the bin (the relocated ones and, at the end, the target).
    in_bin: usize,
    disturbed: Vec<bool>,
    pushed_off: usize,
    walls: Walls,
    /// The deepest penetrations so far.
    depths: Maxima,
    /// The wall the gripper (`[0]`) and the held object (`[1]`) touch, if any.
    wall_touch: [Option<Side>; 2],
    /// The wall a commanded pose could not be kept out of (the move stops, the episode
    /// fails with [`Failure::IntoWall`]).
    walled: Option<Side>,
    /// How long (s) the push limit has held the gripper without progress, and by what.
    stalled: (f64, Option<ObjIdx>),
    /// The object the gripper stalled against for [`JAM_TIME`] (the move stops, the
    /// episode fails with [`Failure::Jammed`]).
    jammed: Option<ObjIdx>,
    /// How far each object is pressed into another object or a wall after the last step.
    squeeze: Vec<f64>,
    /// The walls' C-space of what the gripper moves, for the held object and its offset
    /// (by bits) it was made for: made again only when those change.
    wall_space: Option<(HeldKey, declutter_geom::internals::WallSpace)>,
    /// The objects that can move this step (scratch for the measurement).
    moving: Vec<ObjIdx>,
    /// Where the gripper was at the last measurement.
    measured_at: Option<Point2<f64>>,
    /// The room the gripper coasts in, while nothing else changes (`coast.rs`).
    room: Option<Room>,
    /// Whether the last step coasted standing still (nothing moved, nothing can).
    resting: bool,
}

/// Execute `plan` on `scene` and measure it. Deterministic: the same scene, plan and config
/// give the same [`Episode`], bit for bit.
///
/// For each relocation in order, then the target, the phases of [`Phase`]: approach,
/// grasp, carry out, release and (unless it was the target) return home. The first phase
/// that fails ends the episode with a [`Failure`].
///
/// ```
/// use declutter_geom::{generate, GenParams, Scene};
/// use declutter_plan::{MinRearrange, Planner};
/// use declutter_sim::{run_episode, NoObserver, SimConfig};
///
/// let scene = Scene::new(generate(&GenParams::paper(1, 9)).unwrap()).unwrap();
/// let plan = MinRearrange::default().plan(&scene).unwrap();
/// let episode = run_episode(&scene, &plan, &SimConfig::default(), &mut NoObserver);
/// let m = &episode.metrics;
/// assert_eq!(m.a_plus_b, m.relocated + m.collisions);
/// // The same inputs give the same episode, bit for bit.
/// let again = run_episode(&scene, &plan, &SimConfig::default(), &mut NoObserver);
/// assert_eq!(again.metrics.digest, m.digest);
/// ```
pub fn run_episode(scene: &Scene, plan: &Plan, cfg: &SimConfig, obs: &mut dyn Observer) -> Episode {
    let limit = cfg.episode_time_limit(scene, plan);
    let mut run = Run::new(Cow::Borrowed(scene), Cow::Borrowed(cfg), limit, obs);
    run.planner = Some(plan.planner);
    run.path.clone_from(&plan.path);
    let outcome = run.retrieve_all(plan.relocations.clone());
    run.finish(outcome)
}

impl<'a, O: Observer + ?Sized> Run<'a, O> {
    pub(crate) fn new(
        scene: Cow<'a, Scene>,
        cfg: Cow<'a, SimConfig>,
        limit: f64,
        obs: &'a mut O,
    ) -> Self {
        let n = scene.len();
        Run {
            world: TableWorld::new(&scene, &cfg),
            bin: bin_position(&scene, &cfg),
            walls: scene.walls(),
            path: vec![scene.home()],
            planner: None,
            scene,
            cfg,
            obs,
            limit,
            t: 0.0,
            steps: 0,
            travel: 0.0,
            events: Vec::new(),
            contact: vec![None; n],
            progress: Progress::default(),
            min_clearance: None,
            unrouted: 0,
            reapproaches: 0,
            replans: 0,
            plan_changes: 0,
            held: None,
            in_bin: 0,
            disturbed: vec![false; n],
            pushed_off: 0,
            depths: Maxima::default(),
            wall_touch: [None; 2],
            walled: None,
            stalled: (0.0, None),
            jammed: None,
            squeeze: vec![0.0; n],
            wall_space: None,
            moving: Vec::with_capacity(n),
            measured_at: None,
            room: None,
            resting: false,
        }
    }

    /// Every relocation in order, then the target.
    /// With `replan`, the planner runs again on the perceived state after each relocation
    /// and the episode continues with the new plan's first relocation.
    fn retrieve_all(&mut self, mut pending: Vec<ObjIdx>) -> Result<(), Failure> {
        let target = self.scene.target();
        loop {
            let o = pending.first().copied().unwrap_or(target);
            self.retrieve(o)?;
            if o == target {
                return Ok(());
            }
            pending.remove(0);
            if self.cfg.replan && !self.scene.has_shapes() {
                self.replan(&mut pending);
            }
        }
    }

    /// One relocation cycle of `o`: approach, grasp, carry out, release and (unless `o` is
    /// the target, whose release is the success) return home.
    pub(crate) fn retrieve(&mut self, o: ObjIdx) -> Result<(), Failure> {
        let approach = self.approach(o)?;
        let c = self.grasp(o)?;
        self.carry_out(o, c, &approach)?;
        self.release(o)?;
        if o == self.scene.target() {
            self.event(EventKind::Success);
            return Ok(());
        }
        self.return_home()
    }

    /// Run the planner on the perceived state (relocated and pushed-off objects gone,
    /// pushed objects where they are) and make its relocations the pending ones. A planner
    /// error keeps the current plan.
    fn replan(&mut self, pending: &mut Vec<ObjIdx>) {
        let Some(planner) = self.planner else {
            return;
        };
        let Some((perceived, original)) = self.perceived() else {
            return;
        };
        self.replans += 1;
        let opts = PlanOptions {
            clearance: self.cfg.clearance,
        };
        let fresh = planner.plan_with(&perceived, &opts).ok().map(|p| {
            let relocations: Vec<ObjIdx> =
                p.relocations.iter().map(|j| original[j.index()]).collect();
            (relocations, p.path)
        });
        let changed = match fresh {
            Some((relocations, path)) => {
                let changed = relocations != *pending;
                *pending = relocations;
                self.path = path;
                changed
            }
            None => false,
        };
        self.plan_changes += usize::from(changed);
        self.event(EventKind::Replan {
            changed,
            remaining: pending.len(),
        });
    }

    /// The object the gripper holds, if any.
    pub(crate) fn held_object(&self) -> Option<ObjIdx> {
        self.held.map(|(o, _)| o)
    }

    /// The scene the episode runs on.
    pub(crate) fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene as perceived now (relocated and pushed-off objects gone, pushed ones where
    /// they are) and, per perceived object, its index in the scene; `None` once the target
    /// is off the table.
    pub(crate) fn perceived(&self) -> Option<(Scene, Vec<ObjIdx>)> {
        let poses: Vec<Option<(Point2<f64>, f64)>> =
            self.scene.indices().map(|i| self.world.turned(i)).collect();
        self.scene.perceived(&poses)
    }

    fn id(&self, o: ObjIdx) -> String {
        self.scene.id(o).to_string()
    }

    /// Why a move in `phase` stopped early: no wall-free way, or the time limit.
    fn stopped(&self, phase: Phase, o: Option<ObjIdx>) -> Failure {
        let id = o.map(|o| self.id(o));
        match (self.walled, self.jammed) {
            (Some(side), _) => Failure::IntoWall { id, phase, side },
            (None, Some(j)) => Failure::Jammed {
                id,
                phase,
                against: self.id(j),
            },
            (None, None) => self.time_limit(phase, o),
        }
    }

    /// Whether the current move must stop: out of time, no wall-free way, or jammed.
    fn halted(&self) -> bool {
        self.over_time() || self.walled.is_some() || self.jammed.is_some()
    }

    fn time_limit(&self, phase: Phase, o: Option<ObjIdx>) -> Failure {
        Failure::TimeLimit {
            limit: self.limit,
            phase,
            id: o.map(|o| self.id(o)),
        }
    }

    /// Move from `home` to contact with `o` at its current pose — along the plan's path
    /// (paper motion) or a route in the perceived state that stops on contact (routed) —,
    /// then close in on it if it was pushed meanwhile. Returns the path travelled.
    fn approach(&mut self, o: ObjIdx) -> Result<Vec<Point2<f64>>, Failure> {
        let c = (self.world.position(o)).ok_or_else(|| Failure::NotOnTable { id: self.id(o) })?;
        self.progress.object = Some(o);
        self.progress.stage = if o == self.scene.target() {
            Stage::FinalFetch
        } else {
            Stage::Approach
        };
        self.obs.on_progress(self.t, &self.progress);
        let reach = self.scene.gripper_radius() + self.world.radius(o);
        let routed = self.routed();
        let planned = approach_path(&self.path, c, reach);
        let mut approach = if routed {
            let m = self.routed_approach(o, self.world.gripper());
            self.routed_or(m, planned)
        } else {
            planned
        };
        if !self.move_along(approach.clone(), None, routed.then_some(o)) {
            return Err(self.stopped(Phase::Approach, Some(o)));
        }
        let lost = self.close_in(o, reach, &mut approach);
        if self.halted() {
            return Err(self.stopped(Phase::Approach, Some(o)));
        }
        let Some(c) = self.world.position(o).filter(|_| !lost) else {
            return Err(Failure::FellOff {
                id: self.id(o),
                phase: Phase::Approach,
            });
        };
        let gap = match self.world.is_disc(o) {
            true => (c - self.world.gripper()).norm() - reach,
            false => self.shape_gap(o).unwrap_or(f64::INFINITY),
        };
        if gap > GRASP_REACH {
            return Err(Failure::ShortOf {
                id: self.id(o),
                gap,
            });
        }
        Ok(approach)
    }

    /// Whether moves are routed: as configured, and always on a scene with boxes or
    /// polygons (the paper's motion — the plan's path and its reverse, towed — is defined
    /// for discs; a shaped scene runs routed whatever [`SimConfig::motion`] says, and its
    /// metrics say so).
    fn routed(&self) -> bool {
        self.cfg.motion == Motion::Routed || self.scene.has_shapes()
    }

    /// The motion the episode runs ([`Run::routed`]).
    fn motion(&self) -> Motion {
        if self.routed() {
            Motion::Routed
        } else {
            Motion::Paper
        }
    }

    /// The routed approach to `o` from `from`: among discs (`moves.rs`) or shapes
    /// (`shaped_moves.rs`).
    fn routed_approach(&self, o: ObjIdx, from: Point2<f64>) -> Option<moves::RoutedMove> {
        let (scene, world, c) = (&*self.scene, &self.world, self.cfg.clearance);
        match scene.has_shapes() {
            false => moves::approach(scene, world, o, from, c),
            true => shaped_moves::approach(scene, world, o, from, c),
        }
    }

    /// The gap (m) between the gripper and the box or polygon `o` as they lie, exactly
    /// (negative: overlap); `None` once `o` is off the table.
    fn shape_gap(&self, o: ObjIdx) -> Option<f64> {
        self.world
            .overlap(Body::Gripper, Body::Object(o))
            .map(|d| -d)
    }

    /// The routed move's points, noting the clearance it keeps.
    fn follow(&mut self, m: moves::RoutedMove) -> Vec<Point2<f64>> {
        self.min_clearance = Some(
            self.min_clearance
                .map_or(m.clearance, |c| c.min(m.clearance)),
        );
        m.points
    }

    /// The routed move's points (noting its clearance), or `fallback` when there was none.
    fn routed_or(
        &mut self,
        m: Option<moves::RoutedMove>,
        fallback: Vec<Point2<f64>>,
    ) -> Vec<Point2<f64>> {
        match m {
            Some(m) => self.follow(m),
            None => {
                self.unrouted += 1;
                fallback
            }
        }
    }

    /// The object may have been pushed while the gripper came: close in on its current
    /// pose (each move appended to `approach`) until they touch — up to [`CORRECTIONS`]
    /// straight moves in paper motion; in routed motion up to [`CLOSED_LOOP_CORRECTIONS`]
    /// routes to the perceived pose that stop on contact, straight only where no route
    /// exists. Returns whether the object left the table meanwhile.
    fn close_in(&mut self, o: ObjIdx, reach: f64, approach: &mut Vec<Point2<f64>>) -> bool {
        let routed = self.routed();
        let tries = if routed {
            CLOSED_LOOP_CORRECTIONS
        } else {
            CORRECTIONS
        };
        for _ in 0..tries {
            let Some(c) = self.world.position(o) else {
                return true;
            };
            let gp = self.world.gripper();
            let touching = match self.world.is_disc(o) {
                true => (c - gp).norm() - reach <= self.cfg.contact_tolerance,
                false => self.touching(o),
            };
            if touching {
                break;
            }
            let v = gp - c;
            let contact = match self.world.is_disc(o) {
                true => c + v * (reach / v.norm().max(MIN_DISTANCE)),
                false => self.shape_contact(o, gp, c),
            };
            let path = if routed {
                let m = self.routed_approach(o, gp);
                self.routed_or(m, vec![gp, contact])
            } else {
                vec![gp, contact]
            };
            self.reapproaches += 1;
            approach.extend(path.iter().skip(1).copied());
            if !self.move_along(path, None, routed.then_some(o)) {
                break;
            }
        }
        false
    }

    /// Where the gripper going straight from `gp` towards the centre `c` of the box or
    /// polygon `o` first touches it (`gp` itself if it touches it already).
    fn shape_contact(&self, o: ObjIdx, gp: Point2<f64>, c: Point2<f64>) -> Point2<f64> {
        let g = Outline::Disc(self.world.gripper_radius());
        let Some((p, outline)) = self.world.placed(o) else {
            return gp;
        };
        let cobs = declutter_geom::CObstacle::between(&outline, p, &g, nalgebra::Vector2::zeros());
        let t = cobs.segment_entry(&gp, &c).unwrap_or(1.0);
        gp + (c - gp) * t
    }

    /// Dwell in contact for the grasp time, then attach `o`. Returns where it was grasped.
    fn grasp(&mut self, o: ObjIdx) -> Result<Point2<f64>, Failure> {
        if !self.dwell(self.cfg.grasp_time) {
            return Err(self.stopped(Phase::Grasp, Some(o)));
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

    /// Carry `o` (grasped at `c`) out to the bin: along the reversed approach towing the
    /// object along the gripper's own trail (paper motion), or (routed) rigidly, first a
    /// short extraction away from what the pair touches and then a route in the C-space of
    /// the translating pair (the reversed approach, towed, where none exists). A routed
    /// carry-out that jams is planned again from where it stopped, in the state it finds
    /// (up to [`JAM_REROUTES`] times).
    fn carry_out(
        &mut self,
        o: ObjIdx,
        c: Point2<f64>,
        approach: &[Point2<f64>],
    ) -> Result<(), Failure> {
        if o != self.scene.target() {
            self.progress.stage = Stage::CarryOut;
            self.obs.on_progress(self.t, &self.progress);
        }
        let mut moved = if self.routed() {
            self.routed_carry(o, c)
        } else {
            None
        };
        for _ in 0..JAM_REROUTES {
            if moved != Some(false) || self.jammed.is_none() || self.over_time() {
                break;
            }
            let Some(c) = self.world.position(o) else {
                break;
            };
            (self.jammed, self.stalled) = (None, (0.0, None));
            moved = self.routed_carry(o, c);
        }
        let moved = match moved {
            Some(moved) => moved,
            None => {
                // Paper motion, or no route for the pair: the reversed approach, towed.
                if self.routed() {
                    self.unrouted += 1;
                }
                let gp = self.world.gripper();
                let mut reversed: Vec<Point2<f64>> = vec![gp];
                reversed.extend(approach.iter().rev().skip(1));
                reversed.push(self.bin);
                let trail =
                    self.mover(std::iter::once(c).chain(reversed.iter().copied()).collect());
                self.move_along(reversed, Some(&trail), None)
            }
        };
        if !moved {
            return Err(self.stopped(Phase::CarryOut, Some(o)));
        }
        Ok(())
    }

    /// The routed carry-out of the held `o` (at `c`) from where the gripper is: whether the
    /// move completed, or `None` when the pair has no route.
    fn routed_carry(&mut self, o: ObjIdx, c: Point2<f64>) -> Option<bool> {
        let gp = self.world.gripper();
        let (scene, world, bin, clearance) =
            (&*self.scene, &self.world, self.bin, self.cfg.clearance);
        let (step, m) = if scene.has_shapes() {
            let step = shaped_moves::extraction(scene, world, o, gp, c - gp);
            let from = gp + step.unwrap_or_else(nalgebra::Vector2::zeros);
            (
                step,
                shaped_moves::carry_out(scene, world, o, from, c - gp, bin, clearance),
            )
        } else {
            let step = moves::extraction(scene, world, o, gp, c);
            let from = gp + step.unwrap_or_else(nalgebra::Vector2::zeros);
            (
                step,
                moves::carry_out(scene, world, o, from, c - gp, bin, clearance),
            )
        };
        let m = m?;
        // The pair moves together by `step`; then the gripper follows the route and the
        // object either keeps the grasp offset or goes along the gripper's trail.
        let points = self.follow(m.route);
        let lead = step.map(|_| gp).into_iter();
        let out: Vec<Point2<f64>> = lead.chain(points.iter().copied()).collect();
        Some(match m.hold {
            moves::Hold::Rigid => self.move_along(out, None, None),
            moves::Hold::Towed => {
                // The object: its own extraction step, then into the route's start.
                let lead = std::iter::once(c).chain(step.map(|st| c + st));
                let trail = self.mover(lead.chain(points).collect());
                self.move_along(out, Some(&trail), None)
            }
        })
    }

    /// Dwell at the bin for the release time, then drop `o` (it leaves the physics).
    fn release(&mut self, o: ObjIdx) -> Result<(), Failure> {
        if !self.dwell(self.cfg.release_time) {
            return Err(self.stopped(Phase::Release, Some(o)));
        }
        self.world.remove(o);
        self.in_bin += 1;
        self.held = None;
        self.progress.object = None;
        if o != self.scene.target() {
            self.progress.relocated += 1;
        }
        self.event(EventKind::Release { object: o });
        Ok(())
    }

    /// Go from the bin back to `home`.
    fn return_home(&mut self) -> Result<(), Failure> {
        if !self.move_along(vec![self.bin, self.scene.home()], None, None) {
            return Err(self.stopped(Phase::ReturnHome, None));
        }
        Ok(())
    }

    fn event(&mut self, kind: EventKind) {
        let e = Event { t: self.t, kind };
        self.obs.on_event(&e, &self.progress);
        self.events.push(e);
    }

    fn over_time(&self) -> bool {
        self.t > self.limit
    }

    /// `p` for the gripper (holding the object at its offset, if any) moved out of the
    /// walls grown by their radii; `None` when no nearby pose is out of them.
    fn out_of_walls(&mut self, p: Point2<f64>) -> Option<Point2<f64>> {
        let g = self.world.gripper_radius();
        let key = self
            .held
            .map(|(h, off)| (h, off.x.to_bits(), off.y.to_bits()));
        if self.wall_space.as_ref().is_none_or(|(k, _)| *k != key) {
            let space = match self.held {
                Some((h, off)) if self.world.is_disc(h) => {
                    self.walls.pair_space(g, self.world.radius(h), off)
                }
                Some((h, off)) => {
                    let outline = self.world.placed(h).map(|(_, o)| o.into_owned());
                    let outline = outline.unwrap_or_else(|| self.world.outline(h).clone());
                    let held = self.walls.outline_space(&outline, off);
                    self.walls.space(g).intersect(&held)
                }
                None => self.walls.space(g),
            };
            self.wall_space = Some((key, space));
        }
        let (_, space) = self.wall_space.as_ref().expect("just set");
        space.push_out(&p)
    }

    /// One physics step with the gripper commanded to `p` (kept out of the walls; where it
    /// cannot be, the gripper stays and [`Run::walled`] says which wall), and the fraction
    /// of the move the push limit let it make.
    fn step(&mut self, p: Point2<f64>) -> f64 {
        self.resting = false;
        let before = self.world.gripper();
        let p = match self.out_of_walls(p) {
            Some(q) => q,
            None => {
                self.walled = Some(self.nearest_wall(p));
                before
            }
        };
        if let Some(step) = self.coastable(before, p) {
            self.coast(before, step);
            return 1.0;
        }
        let (p, held_at, made) = self.limit_push(before, p);
        self.world.move_gripper(p);
        if let (Some((h, _)), Some(at)) = (self.held, held_at) {
            self.world.move_held(h, at);
        }
        let fell = self.world.step();
        self.t += self.cfg.dt;
        self.steps += 1;
        self.travel += (self.world.gripper() - before).norm();
        for i in fell {
            self.pushed_off += 1;
            if let Some((_, stage)) = self.contact[i.index()].take() {
                // Pushed off while in contact: the contact moved it without bound.
                self.count_collision(i, None, stage);
            }
            self.event(EventKind::PushedOff { object: i });
        }
        self.account();
        self.world.moving_objects(&mut self.moving);
        self.measure_penetration();
        #[cfg(debug_assertions)]
        self.sanity_check();
        self.obs.on_step(self.t, &self.world);
        made
    }

    /// Whether the step commanding the gripper to `p` (out of the walls) can coast
    /// (`coast.rs`), and if so where it leaves the gripper and the held object: the poses the
    /// push limit would allow, the whole move (`before + (p − before) · 1`).
    fn coastable(&mut self, before: Point2<f64>, p: Point2<f64>) -> Option<CoastStep> {
        if !self.cfg.fast_forward || self.world.unstepped() {
            return None;
        }
        let held = match self.held {
            Some((h, off)) => {
                let now = self.world.position(h)?;
                Some((h, now, now + (p + off - now)))
            }
            None => None,
        };
        let step = CoastStep {
            gripper: before + (p - before),
            held: held.map(|(h, _, at)| (h, at)),
            still: false,
        };
        if !self.room.is_some_and(|r| r.current(&self.world)) {
            self.room = None;
            if !self.world.all_asleep() {
                return None;
            }
        }
        // Standing still (in Rapier's f32 poses), a kinematic body sleeps after one step, and
        // Rapier's broad phase has then seen where it stands: that step is stepped.
        if self
            .world
            .idles_awake(step.gripper, held.map(|(_, _, at)| at))
        {
            return None;
        }
        if step.gripper == before && held.is_none_or(|(_, now, at)| now == at) {
            return Some(CoastStep {
                still: true,
                ..step
            });
        }
        let to = held.map(|(_, _, at)| at);
        if self.room.is_some_and(|r| r.covers(step.gripper, to)) {
            return Some(step);
        }
        if self.world.coasting_paired() {
            return None;
        }
        let margin = COAST_MARGIN.max(self.cfg.contact_release);
        let room = Room::measure(
            &self.world,
            before,
            held.map(|(h, now, _)| (h, now)),
            margin,
        );
        self.room = Some(room);
        room.covers(step.gripper, to).then_some(step)
    }

    /// A coasting step from `before` (see [`Run::coastable`]): the kinematic poses set, the
    /// clock, the travel and the measurement advanced as a simulated step would, Rapier not
    /// stepped.
    fn coast(&mut self, before: Point2<f64>, step: CoastStep) {
        self.resting = step.still;
        self.world.coast(step.gripper, step.held);
        self.stalled = (0.0, None);
        self.t += self.cfg.dt;
        self.steps += 1;
        self.travel += (self.world.gripper() - before).norm();
        self.moving.clear();
        self.moving.extend(step.held.map(|(h, _)| h));
        self.measure_penetration();
        #[cfg(debug_assertions)]
        self.sanity_check();
        self.obs.on_step(self.t, &self.world);
    }

    /// The move of this step (the gripper from `before` to `p`, the held object to its
    /// offset from `p`) cut short where it would press deeper than the push depth into an
    /// object ([`push_limit`]); returns the gripper's and the held object's commanded
    /// positions and the fraction of the move allowed, and counts a step held back without
    /// progress towards [`JAM_TIME`].
    fn limit_push(
        &mut self,
        before: Point2<f64>,
        p: Point2<f64>,
    ) -> (Point2<f64>, Option<Point2<f64>>, f64) {
        let world = &self.world;
        let held = self
            .held
            .and_then(|(h, off)| world.position(h).map(|now| (h, now, p + off)));
        let squeeze = &self.squeeze;
        let others = |skip: Option<ObjIdx>| {
            (0..world.len() as u32)
                .map(ObjIdx)
                .filter(move |&i| Some(i) != skip)
                .filter_map(move |i| {
                    let squeezed = squeeze[i.index()] > SQUEEZED;
                    world
                        .placed(i)
                        .map(|(c, outline)| (i, c, outline, squeezed))
                })
        };
        let skip = held.map(|h| h.0);
        let gripper = Outline::Disc(world.gripper_radius());
        let (mut t, mut by) = push_limit(before, p, &gripper, others(skip));
        if let Some((h, now, to)) = held {
            let (_, outline) = world.placed(h).expect("the held object is on the table");
            let (th, bh) = push_limit(now, to, &outline, others(Some(h)));
            if th < t {
                (t, by) = (th, bh);
            }
        }
        let q = before + (p - before) * t;
        let held_at = held.map(|(_, now, to)| now + (to - now) * t);
        if t < 1.0 && (q - before).norm() < NO_PROGRESS {
            self.stalled = (self.stalled.0 + self.cfg.dt, by);
            if self.stalled.0 >= JAM_TIME {
                self.jammed = by;
            }
        } else {
            self.stalled = (0.0, None);
        }
        (q, held_at, t)
    }

    /// The wall nearest `p` (for a failure's reason).
    fn nearest_wall(&self, p: Point2<f64>) -> Side {
        self.walls.contact(&p, 0.0).map_or(Side::Bottom, |c| c.side)
    }

    /// Fold this step's deepest penetrations into the maxima (asserting the tolerances in
    /// debug builds) — of the objects in `moving`, set by the caller —, and log the gripper
    /// or held object starting to touch a wall.
    fn measure_penetration(&mut self) {
        let held = self.held.map(|(h, _)| h);
        // Nothing moved since the last measurement (the gripper and what it holds stood
        // still, every object asleep): the depths are those measured then.
        let g = self.world.gripper();
        if self.measured_at == Some(g) && self.moving.iter().all(|&i| Some(i) == held) {
            return;
        }
        self.measured_at = Some(g);
        let depths =
            penetration::measure(&self.world, held, SQUEEZED, &mut self.squeeze, &self.moving);
        #[cfg(debug_assertions)]
        penetration::assert_within(&self.scene, self.t, &depths);
        self.depths.add(self.t, depths);
        let touch = self.cfg.contact_tolerance;
        for (k, wall) in [depths.gripper_wall, depths.held_wall]
            .into_iter()
            .enumerate()
        {
            let now = wall.filter(|w| w.1 >= -touch).map(|w| w.0);
            if let Some(side) = now.filter(|&s| Some(s) != self.wall_touch[k]) {
                self.event(EventKind::WallContact {
                    held: if k == 0 { None } else { held },
                    side,
                });
            }
            self.wall_touch[k] = now;
        }
    }

    /// The invariants of a step (checked after every step in debug builds): every object is
    /// on the table, held, in the bin or fallen off, and nowhere else; the held one is in
    /// the world; every pose is finite and within the world's bounds (the table, `home` and
    /// the bin, with a metre to spare).
    ///
    /// # Panics
    /// When an invariant is broken.
    #[cfg(debug_assertions)]
    fn sanity_check(&self) {
        let n = self.scene.len();
        let alive = self
            .scene
            .indices()
            .filter(|&i| self.world.alive(i))
            .count();
        assert_eq!(
            alive + self.in_bin + self.pushed_off,
            n,
            "objects lost: {alive} on the table or held, {} in the bin, {} fallen off, of {n}",
            self.in_bin,
            self.pushed_off
        );
        if let Some((h, _)) = self.held {
            assert!(self.world.alive(h), "the held object {h:?} left the world");
        }
        let home = self.scene.home();
        let lo_x = home.x.min(self.bin.x).min(0.0) - 1.0;
        let lo_y = home.y.min(self.bin.y).min(0.0) - 1.0;
        let hi_x = home.x.max(self.bin.x).max(self.scene.width()) + 1.0;
        let hi_y = home.y.max(self.bin.y).max(self.scene.depth()) + 1.0;
        let inside = |p: Point2<f64>| {
            p.x.is_finite()
                && p.y.is_finite()
                && (lo_x..=hi_x).contains(&p.x)
                && (lo_y..=hi_y).contains(&p.y)
        };
        assert!(
            inside(self.world.gripper()),
            "gripper at {}",
            self.world.gripper()
        );
        for i in self.scene.indices() {
            if let Some((p, a)) = self.world.pose(i) {
                assert!(
                    inside(p) && a.is_finite(),
                    "object {i:?} at {p}, heading {a}"
                );
            }
        }
    }

    /// Count a contact that began in `stage` and displaced `i` by `displacement` (`None`:
    /// off the table) if that is more than the collision threshold.
    fn count_collision(&mut self, i: ObjIdx, displacement: Option<f64>, stage: Stage) {
        if displacement.is_none_or(|d| d > self.cfg.collision_threshold) {
            self.progress.collisions += 1;
            *self.progress.by_stage.get_mut(stage) += 1;
            self.disturbed[i.index()] = true;
            self.event(EventKind::Collision {
                object: i,
                displacement,
                stage,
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
        let held_disc = self.held.is_none_or(|(h, _)| self.world.is_disc(h));
        let (on, off) = (self.cfg.contact_tolerance, self.cfg.contact_release);
        for k in 0..self.world.len() {
            let i = ObjIdx(k as u32);
            if Some(i) == self.progress.object || self.held.map(|h| h.0) == Some(i) {
                continue;
            }
            let Some(p) = self.world.position(i) else {
                continue;
            };
            let gap = if self.world.is_disc(i) && held_disc {
                let r = self.world.radius(i);
                ((p - g).norm() - gr - r)
                    .min(held.map_or(f64::INFINITY, |(hp, hr)| (p - hp).norm() - hr - r))
            } else {
                let to = |b: Body| {
                    self.world
                        .overlap(b, Body::Object(i))
                        .map_or(f64::INFINITY, |d| -d)
                };
                to(Body::Gripper).min(
                    self.held
                        .map_or(f64::INFINITY, |(h, _)| to(Body::Object(h))),
                )
            };
            match (self.contact[k], gap) {
                (None, gap) if gap <= on => self.contact[k] = Some((p, self.progress.stage)),
                (Some((start, stage)), gap) if gap > off => {
                    self.contact[k] = None;
                    self.count_collision(i, Some((p - start).norm()), stage);
                }
                _ => {}
            }
        }
    }

    /// A trapezoidal mover along `points` at the gripper's speed and acceleration.
    fn mover(&self, points: Vec<Point2<f64>>) -> Mover {
        Mover::new(points, self.cfg.gripper_speed, self.cfg.gripper_accel)
    }

    /// Move along `path` towing the held object along `trail` (if any): when the gripper has
    /// travelled `s` along `path`, the object is at arc length `s` of `trail`, which starts
    /// at the object and runs through the gripper's start onto `path`. So the object goes
    /// exactly where the gripper went (the wrist turns the grasp into each new direction)
    /// instead of swinging wide at every corner at a fixed offset. With `stop_at`, the move
    /// ends early once the gripper touches that object. `false` if the time limit ran out.
    fn move_along(
        &mut self,
        path: Vec<Point2<f64>>,
        trail: Option<&Mover>,
        stop_at: Option<ObjIdx>,
    ) -> bool {
        let mut m = Mover::new(path, self.cfg.gripper_speed, self.cfg.gripper_accel);
        while !m.done() {
            let from = m.travelled();
            let p = m.advance(self.cfg.dt);
            if let (Some(trail), Some((h, _))) = (trail, self.held) {
                self.held = Some((h, trail.position_at(m.travelled()) - p));
            }
            let made = self.step(p);
            if made < 1.0 {
                m.held_back(from, made);
            }
            if self.halted() {
                return false;
            }
            if stop_at.is_some_and(|o| self.touching(o)) {
                return true;
            }
        }
        true
    }

    /// Whether the gripper is within the contact tolerance of object `o`.
    fn touching(&self, o: ObjIdx) -> bool {
        if !self.world.is_disc(o) {
            return self
                .shape_gap(o)
                .is_some_and(|gap| gap <= self.cfg.contact_tolerance);
        }
        self.world.position(o).is_some_and(|c| {
            (c - self.world.gripper()).norm() - self.world.gripper_radius() - self.world.radius(o)
                <= self.cfg.contact_tolerance
        })
    }

    /// Stay put for `secs`; `false` if the time limit ran out.
    fn dwell(&mut self, secs: f64) -> bool {
        let p = self.world.gripper();
        let n = (secs / self.cfg.dt).round() as u64;
        for k in 0..n {
            self.step(p);
            if self.halted() {
                return false;
            }
            if self.resting {
                return self.rest(n - k - 1);
            }
        }
        true
    }

    /// The last `n` steps of a dwell whose step coasted standing still: the world is as it
    /// was and the command the same, so each would coast the same way, changing nothing but
    /// the clock, the step count and what the observer is told (and the measurement, the
    /// push limit and the accounting had nothing new to see). `false` if the time limit ran
    /// out.
    fn rest(&mut self, n: u64) -> bool {
        for _ in 0..n {
            self.t += self.cfg.dt;
            self.steps += 1;
            #[cfg(debug_assertions)]
            self.sanity_check();
            self.obs.on_step(self.t, &self.world);
            if self.halted() {
                return false;
            }
        }
        true
    }

    /// Close the contacts still open, log the failure if any, and measure the episode.
    pub(crate) fn finish(&mut self, outcome: Result<(), Failure>) -> Episode {
        for k in 0..self.scene.len() {
            let i = ObjIdx(k as u32);
            if let (Some((start, stage)), Some(p)) = (self.contact[k], self.world.position(i)) {
                self.contact[k] = None;
                self.count_collision(i, Some((p - start).norm()), stage);
            }
        }
        let failure = outcome.err();
        if let Some(f) = &failure {
            self.event(EventKind::Failure { failure: f.clone() });
        }
        self.obs.on_finish(self.t, &self.world);
        let success = failure.is_none();
        let metrics = Metrics {
            planner: self.planner,
            relocated: self.progress.relocated,
            collisions: self.progress.collisions,
            a_plus_b: self.progress.a_plus_b(),
            collisions_by_stage: self.progress.by_stage,
            motion: self.motion(),
            min_clearance: self.min_clearance,
            unrouted_moves: self.unrouted,
            reapproaches: self.reapproaches,
            replans: self.replans,
            plan_changes: self.plan_changes,
            disturbed: self.disturbed.iter().filter(|&&d| d).count(),
            pushed_off: self.pushed_off,
            task_time: self.t,
            travel: self.travel,
            success,
            failure,
            steps: self.steps,
            penetration: self.depths.named(&self.scene),
            digest: self.digest(success),
        };
        Episode {
            metrics,
            events: std::mem::take(&mut self.events),
        }
    }

    /// FNV-1a of every final pose's bits and the counts.
    fn digest(&self, success: bool) -> Digest {
        let mut h = Fnv1a::default();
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
            self.progress.relocated as u64,
            self.progress.collisions as u64,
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

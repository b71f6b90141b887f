//! An episode driven one retrieval at a time: the caller, not a plan, picks each object.
//!
//! This is the task-level decision of the paper (which obstacle to relocate next) handed
//! to a driver — a learning agent, a scripted policy, a planner called afresh each time.
//! Each [`Retrieval::retrieve`] runs one relocation cycle in the same executor, with the
//! same motion, physics and accounting as [`crate::run_episode`]: an episode driven through
//! a plan's relocations in order equals [`crate::run_episode`] of that plan wherever
//! neither reaches its time limit (tested). The limit is the one for relocating every
//! obstacle ([`SimConfig::task_time_limit`]), since no plan says how many there will be.
//!
//! One level lower, [`Retrieval::control`] drives the gripper itself — a velocity for a
//! control period, grasp, release (the motion-level environment; see the executor's
//! `drive` module for what it does against walls and jams).

use crate::config::SimConfig;
use crate::episode::{Episode, Progress};
use crate::error::{Error, Result};
use crate::executor::{Control, Grip, NoObserver, Run};
use crate::failure::Failure;
use crate::world::TableWorld;
use declutter_geom::{ObjIdx, Scene};
use nalgebra::{Point2, Vector2};
use std::borrow::Cow;

/// What one relocation cycle ended in.
#[derive(Debug, Clone, PartialEq)]
pub enum Cycle {
    /// The obstacle is in the bin and the gripper back home; the episode goes on.
    Relocated,
    /// The target is in the bin: the episode succeeded and is over.
    Retrieved,
    /// The cycle failed (the episode is over): time limit, jam, no wall-free way, ….
    Failed(Failure),
}

/// An episode in the tabletop world, driven object by object. Owns its scene and config,
/// so it can live as long as its driver (a Python environment, say).
///
/// ```
/// use declutter_geom::{generate, GenParams, Scene};
/// use declutter_plan::{MinRearrange, Planner};
/// use declutter_sim::{Cycle, Retrieval, SimConfig};
///
/// let scene = Scene::new(generate(&GenParams::paper(1, 9)).unwrap()).unwrap();
/// let plan = MinRearrange::default().plan(&scene).unwrap();
/// let mut task = Retrieval::new(scene.clone(), SimConfig::default());
/// for &o in &plan.relocations {
///     assert_eq!(task.retrieve(o).unwrap(), Cycle::Relocated);
/// }
/// assert_eq!(task.retrieve(scene.target()).unwrap(), Cycle::Retrieved);
/// let episode = task.finish().unwrap();
/// assert!(episode.metrics.success);
/// assert_eq!(episode.metrics.relocated, plan.relocations.len());
/// ```
pub struct Retrieval {
    run: Run<'static, NoObserver>,
    /// How the episode ended, once it has: `Ok` retrieved, `Err` the failure.
    over: Option<std::result::Result<(), Failure>>,
    /// Whether [`Retrieval::finish`] measured it.
    finished: bool,
    /// Whether the gripper has been driven by [`Retrieval::control`].
    driven: bool,
}

impl Retrieval {
    /// A fresh episode on `scene`: every object where the scene puts it, the gripper at
    /// `home`, the clock at 0.
    pub fn new(scene: Scene, cfg: SimConfig) -> Retrieval {
        let limit = cfg.task_time_limit(&scene);
        // `NoObserver` is zero-sized: leaking its box allocates nothing, and gives the run
        // the `'static` observer an owning episode needs.
        let obs: &'static mut NoObserver = Box::leak(Box::new(NoObserver));
        Retrieval {
            run: Run::new(Cow::Owned(scene), Cow::Owned(cfg), limit, obs),
            over: None,
            finished: false,
            driven: false,
        }
    }

    /// One relocation cycle of object `o` (an obstacle, or the target to fetch it):
    /// approach it at its current pose, grasp, carry it out to the bin, release, and —
    /// unless it was the target — return home.
    ///
    /// # Errors
    /// [`Error::EpisodeOver`] once the episode has ended; [`Error::NotOnTable`] for an
    /// object relocated or pushed off before (nothing moves then); [`Error::Driven`] after
    /// [`Retrieval::control`].
    pub fn retrieve(&mut self, o: ObjIdx) -> Result<Cycle> {
        if self.over.is_some() {
            return Err(Error::EpisodeOver);
        }
        if self.driven {
            return Err(Error::Driven);
        }
        if o.index() >= self.run.scene().len() || !self.run.world.alive(o) {
            return Err(Error::NotOnTable { index: o.index() });
        }
        let done = self.run.retrieve(o);
        let cycle = match &done {
            Ok(()) if o == self.run.scene().target() => Cycle::Retrieved,
            Ok(()) => return Ok(Cycle::Relocated),
            Err(f) => Cycle::Failed(f.clone()),
        };
        self.over = Some(done);
        Ok(cycle)
    }

    /// One command to the gripper: `grip` (grasp what it touches, release what it holds —
    /// each the dwell of the grasp or release), else move at `velocity` (m/s, clamped to
    /// the gripper's speed) for `period` s. An episode is driven one way or the other: after
    /// a command, [`Retrieval::retrieve`] is refused (its cycles start from home).
    ///
    /// # Errors
    /// [`Error::EpisodeOver`] once the episode has ended.
    pub fn control(&mut self, velocity: Vector2<f64>, grip: Grip, period: f64) -> Result<Control> {
        if self.over.is_some() {
            return Err(Error::EpisodeOver);
        }
        self.driven = true;
        let done = self.run.control(velocity, grip, period);
        match &done {
            Control::Retrieved => self.over = Some(Ok(())),
            Control::Failed(f) => self.over = Some(Err(f.clone())),
            _ => {}
        }
        Ok(done)
    }

    /// The route a planned approach would take now from where the gripper is to contact
    /// with `o` (routed motion: the shortest path in the perceived state keeping the
    /// config's clearance where it can), from the gripper's position; `None` when `o` is
    /// off the table or cannot be touched. For a driver that follows routes
    /// (`declutter.policies.planner` in the motion-level environment).
    pub fn approach_route(&self, o: ObjIdx) -> Option<Vec<Point2<f64>>> {
        self.run.approach_route(o)
    }

    /// The route a planned carry-out would take now for the held object from where the
    /// gripper is to the bin (the shortest path of the translating pair, keeping the
    /// clearance where it can; without the short extraction a planned carry-out starts
    /// with), from the gripper's position; `None` when nothing is held or the pair has no
    /// way out.
    pub fn carry_route(&self) -> Option<Vec<Point2<f64>>> {
        self.run.carry_route()
    }

    /// The object the gripper holds, if any.
    pub fn held(&self) -> Option<ObjIdx> {
        self.run.held_object()
    }

    /// Whether the episode has ended (the target retrieved, or a cycle failed).
    pub fn is_over(&self) -> bool {
        self.over.is_some()
    }

    /// A, B, B by stage so far.
    pub fn progress(&self) -> &Progress {
        &self.run.progress
    }

    /// Simulated time so far, s.
    pub fn time(&self) -> f64 {
        self.run.t
    }

    /// The episode's time limit, s ([`SimConfig::task_time_limit`]).
    pub fn time_limit(&self) -> f64 {
        self.run.limit
    }

    /// The world as it is now.
    pub fn world(&self) -> &TableWorld {
        &self.run.world
    }

    /// The scene the episode started from.
    pub fn scene(&self) -> &Scene {
        self.run.scene()
    }

    /// The scene as perceived now (relocated and pushed-off objects gone, pushed ones where
    /// they are) and, per perceived object, its index in [`Retrieval::scene`]; `None` once
    /// the target is off the table.
    pub fn perceived(&self) -> Option<(Scene, Vec<ObjIdx>)> {
        self.run.perceived()
    }

    /// End the episode and measure it. Ended before the target was retrieved, it is a
    /// failure, [`Failure::Unfinished`]. The world stays as it is, to be looked at.
    ///
    /// # Errors
    /// [`Error::Finished`] when it was measured before.
    pub fn finish(&mut self) -> Result<Episode> {
        if self.finished {
            return Err(Error::Finished);
        }
        self.finished = true;
        let relocated = self.run.progress.relocated;
        let outcome = self
            .over
            .clone()
            .unwrap_or(Err(Failure::Unfinished { relocated }));
        self.over = Some(outcome.clone());
        Ok(self.run.finish(outcome))
    }
}

//! The gripper driven by commands instead of a plan (the motion-level environment): move at
//! a commanded velocity for a control period, grasp what it touches, release into the bin
//! or put down on the table — in the same world, with the same walls, push limit,
//! fast-forward, collision accounting and measurements as a planned episode.
//!
//! A commanded velocity is held for the whole period with no acceleration profile (the
//! gripper is kinematic; a planned move ramps at `gripper_accel`), clamped to
//! `gripper_speed`. Pressing into a wall or a jam does not end the episode, as it does a
//! planned move: the gripper stays where the wall or the push limit keeps it and the next
//! command decides. Collisions are counted as in a planned episode, the stage being the
//! approach while nothing is held, the carry-out while an obstacle is, the final fetch
//! while the target is; only the held object is not a collision partner.

use super::{Observer, Run, GRASP_REACH};
use crate::episode::EventKind;
use crate::failure::{Failure, Phase};
use crate::legs::BIN_SIZE;
use crate::moves;
use declutter_geom::ObjIdx;
use declutter_plan::Stage;
use nalgebra::{Point2, Vector2};

/// The grasp channel of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grip {
    /// Only move.
    Hold,
    /// Grasp the object the gripper touches (within 1 cm), if it holds none: the grasp
    /// dwell, then it is attached. Otherwise only move.
    Grasp,
    /// Release the held object, if any: the release dwell, then into the bin when the
    /// gripper is over the bin's square ([`crate::BIN_SIZE`]), else put down on the table
    /// where it is. Otherwise only move.
    Release,
}

/// What one command did.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// The gripper moved (or stood) for the period.
    Moved,
    /// It grasped this object (the period was the grasp dwell).
    Grasped(ObjIdx),
    /// It put this object down on the table (the release dwell).
    PutDown(ObjIdx),
    /// It released this obstacle into the bin (the release dwell): one relocation.
    Binned(ObjIdx),
    /// It released the target into the bin: the episode succeeded and is over.
    Retrieved,
    /// The time limit ran out (the episode is over).
    Failed(Failure),
}

impl<O: Observer + ?Sized> Run<'_, O> {
    /// Carry out one command: `grip`, else a move at velocity `v` (m/s) for `period` s.
    pub(crate) fn control(&mut self, v: Vector2<f64>, grip: Grip, period: f64) -> Control {
        let done = match (grip, self.held) {
            (Grip::Grasp, None) => self.grasp_touched(),
            (Grip::Release, Some((o, _))) => Some(self.let_go(o)),
            _ => None,
        };
        let done = match done {
            Some(done) => done,
            None => self.drive(v, period).map(|()| Control::Moved),
        };
        done.unwrap_or_else(Control::Failed)
    }

    /// Move at `v` (clamped to the gripper's speed) for `period` (whole steps, at least
    /// one).
    fn drive(&mut self, v: Vector2<f64>, period: f64) -> Result<(), Failure> {
        let speed = self.cfg.gripper_speed;
        let norm = v.norm();
        let v = if norm > speed { v * (speed / norm) } else { v };
        let n = (period / self.cfg.dt).round().max(1.0) as u64;
        for _ in 0..n {
            let p = self.world.gripper() + v * self.cfg.dt;
            self.step(p);
            // Against a wall or a jam the gripper stays; the driver chooses what next.
            (self.walled, self.jammed, self.stalled) = (None, None, (0.0, None));
            if self.over_time() {
                return Err(self.time_limit(self.phase(), self.progress.object));
            }
        }
        Ok(())
    }

    /// [`crate::Retrieval::approach_route`].
    pub(crate) fn approach_route(&self, o: ObjIdx) -> Option<Vec<Point2<f64>>> {
        self.world.position(o)?;
        let from = self.world.gripper();
        moves::approach(&self.scene, &self.world, o, from, self.cfg.clearance).map(|m| m.points)
    }

    /// [`crate::Retrieval::carry_route`].
    pub(crate) fn carry_route(&self) -> Option<Vec<Point2<f64>>> {
        let (o, offset) = self.held?;
        let from = self.world.gripper();
        let m = moves::carry_out(
            &self.scene,
            &self.world,
            o,
            from,
            offset,
            self.bin,
            self.cfg.clearance,
        )?;
        Some(m.route.points)
    }

    /// The phase for a failure's text: carrying while something is held, else approaching.
    fn phase(&self) -> Phase {
        if self.held.is_some() {
            Phase::CarryOut
        } else {
            Phase::Approach
        }
    }

    /// Grasp the object nearest the gripper among those it touches (within
    /// [`GRASP_REACH`]); `None` when it touches none.
    fn grasp_touched(&mut self) -> Option<Result<Control, Failure>> {
        let g = self.world.gripper();
        let gr = self.world.gripper_radius();
        let o = self
            .scene
            .indices()
            .filter_map(|i| {
                let c = self.world.position(i)?;
                let gap = (c - g).norm() - gr - self.world.radius(i);
                (gap <= GRASP_REACH).then_some((gap, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, i)| i)?;
        let target = o == self.scene.target();
        self.progress.object = Some(o);
        self.progress.stage = if target {
            Stage::FinalFetch
        } else {
            Stage::Approach
        };
        self.obs.on_progress(self.t, &self.progress);
        Some(self.grasp(o).map(|_| {
            if !target {
                self.progress.stage = Stage::CarryOut;
                self.obs.on_progress(self.t, &self.progress);
            }
            Control::Grasped(o)
        }))
    }

    /// Release the held `o`: into the bin when over its square, else down on the table.
    fn let_go(&mut self, o: ObjIdx) -> Result<Control, Failure> {
        let off = self.world.gripper() - self.bin;
        let over_bin = off.x.abs().max(off.y.abs()) <= BIN_SIZE / 2.0;
        if over_bin {
            self.release(o)?;
            self.progress.stage = Stage::Approach;
            if o == self.scene.target() {
                self.event(EventKind::Success);
                return Ok(Control::Retrieved);
            }
            return Ok(Control::Binned(o));
        }
        if !self.dwell(self.cfg.release_time) {
            return Err(self.stopped(Phase::Release, Some(o)));
        }
        self.world.let_go(o);
        self.held = None;
        self.progress.object = None;
        self.progress.stage = Stage::Approach;
        self.event(EventKind::PutDown { object: o });
        Ok(Control::PutDown(o))
    }
}

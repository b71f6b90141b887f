//! Fast-forward: the steps in which nothing can interact, advanced without Rapier.
//!
//! Most simulated steps of an episode simulate nothing: in the grasp and release dwells
//! every object is asleep and the gripper stands still, and much of each transit is the
//! gripper (with the object it holds) alone in free space. A Rapier step then changes
//! nothing but the kinematic poses, so the executor sets those poses itself and skips the
//! step ([`crate::SimConfig::fast_forward`], on by default). A step *coasts* when
//!
//! 1. every dynamic body is asleep ([`TableWorld::all_asleep`]; nothing has woken since,
//!    because nothing but the kinematic poses changed: [`TableWorld::revision`]), and
//! 2. either the gripper and the held object stand still this step and sleep (a kinematic
//!    body commanded to where it is wakes nothing; see the rules below), or both stay
//!    inside their *room*: a box
//!    round where they were when the room was measured, whose half-width is the smallest
//!    L∞ gap between their discs' bounding boxes and those of every other object and wall
//!    minus [`COAST_MARGIN`]. Outside Rapier's broad phase reach (its fat boxes: prediction
//!    distance plus change-detection skin on each side), no pair involving them can appear,
//!    so the skipped step would have created no contact, woken nothing and moved nothing.
//!
//! What the executor does per step is kept exactly where it could matter: the clock and
//! the step count advance one `dt` at a time (the same sums as stepping), the gripper's
//! pose follows its profile, the walls' push-out and the penetration measurement run on
//! moving coasts, the observer gets its per-step call (a recorder keeps its scene rate), and
//! debug builds check the step's invariants. Skipped are Rapier's step, the push limit (no
//! object within reach: it would allow the whole move) and the contact accounting (every
//! gap exceeds `contact_release`, so every contact episode is already closed and none can
//! open; standing still, every gap is what the last stepped step accounted). Once a dwell's
//! step has coasted standing still, its remaining steps would all coast the same way (the
//! world is as it was, the command the same, and Rapier's broad phase saw nothing move in
//! that step's update), so they are only counted: the clock, the step count and the
//! observer's call (`Run::rest`).
//!
//! Rapier keeps state besides the poses, and a skipped step must leave it as a step would,
//! or the next contact solve visits its pairs in another order and rounds (f32) otherwise.
//! Four rules keep it so, and with them fast-forward is exact:
//!
//! - **The broad phase follows.** Each coasting step runs Rapier's broad-phase update for the
//!   gripper's and the held object's colliders at the poses they have, as the step's own
//!   broad phase would (it runs before the step moves them; [`TableWorld::coast`]). Their
//!   leaves' fat boxes, grown by a change-detection skin of 0.4 mm, are then those stepping
//!   leaves, and so are the pairs the next stepped step finds. An update is left out where
//!   the next one overwrites whatever it did (the next pose farther than 2.5 skins from this
//!   one and from the last update that ran), in trees of at most 16 colliders, where Rapier
//!   updates leaves in place; in larger ones it re-inserts them, and every update counts.
//! - **No pair to lose.** The update must find no pair to add or drop, because a dropped
//!   pair would have to leave Rapier's narrow phase too, which only a step can do. So a
//!   moving coast starts only when Rapier keeps no pair of the gripper or the held object
//!   with anything but each other ([`TableWorld::coasting_paired`]; that pair moves
//!   rigidly and stays), and the room keeps new ones from forming.
//! - **Kinematic bodies sleep at once.** Rapier counts a body's sleep timer in steps only. The
//!   gripper and the held object sleep in the first step they stand still in (`world.rs`,
//!   `KINEMATIC_SLEEP`), and a standing-still step coasts only when both sleep: stepped or
//!   coasted, they are asleep then and wake when they move, in the same step.
//! - **Changes apply first.** A grasp, a release, a removal or a velocity set takes effect in
//!   Rapier's next step (a body's type, a leaf re-inserted), so that step is stepped
//!   ([`TableWorld::unstepped`]).
//!
//! Not kept, because nothing reads it: the broad phase's frame counter (used by its
//! optimiser, off in this world, and as a pair's time stamp nobody reads), a kinematic body's
//! stored velocity (every step sets it from the commanded pose before using it), and the
//! contact points of the gripper's pair with the object it holds (two kinematic bodies: the
//! solver has no constraint for them, and the next step computes them again).
//!
//! Measured: every golden episode (both motions) and 2,000 of 2,000 default-preset episodes
//! (seeds 0..1000, min-rearrange and baseline) are identical bit for bit, metrics, events
//! and final-pose digest, and so are 600 of 600 with paper motion (every planner) and with
//! `--replan`, seeds 0..100. Tests: `crates/sim/tests/golden.rs` (every golden both ways),
//! `tests/fast_forward.rs` (the 1000 seeds).

use crate::world::{TableWorld, PREDICTION};
use declutter_geom::ObjIdx;
use nalgebra::Point2;

/// How far (m) beyond their bounding boxes the gripper and a held object keep from every
/// other body while coasting. Rapier's broad phase grows each collider's box by half the
/// prediction distance and keeps a change-detection skin of 0.04 length units (0.4 mm)
/// round it, which can trail the body by up to twice the skin; so a pair forms at a box gap
/// below `PREDICTION` + 1.6 mm at most. The margin is 2 mm over the prediction distance,
/// 7 mm (the executor keeps `contact_release` if that is more).
pub(crate) const COAST_MARGIN: f64 = PREDICTION + 0.002;

/// The room a coasting gripper (and held object) has: the boxes their centres may move in
/// without coming within [`COAST_MARGIN`] of anything, valid while the world's revision is
/// the one it was measured at.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Room {
    revision: u64,
    gripper: (Point2<f64>, f64),
    held: Option<(Point2<f64>, f64)>,
}

impl Room {
    /// Measure the room round the gripper at `g` and the held object `held` at its pose,
    /// keeping `margin` (at least [`COAST_MARGIN`]) beyond the bounding boxes.
    pub(crate) fn measure(
        world: &TableWorld,
        g: Point2<f64>,
        held: Option<(ObjIdx, Point2<f64>)>,
        margin: f64,
    ) -> Room {
        let skip = held.map(|h| h.0);
        let gripper = (g, world.box_gap(g, world.gripper_radius(), skip) - margin);
        let held = held.map(|(h, c)| (c, world.box_gap(c, world.radius(h), skip) - margin));
        Room {
            revision: world.revision(),
            gripper,
            held,
        }
    }

    /// Whether the world is as it was when the room was measured.
    pub(crate) fn current(&self, world: &TableWorld) -> bool {
        self.revision == world.revision()
    }

    /// Whether the gripper at `g` and the held object at `held` are inside the room.
    pub(crate) fn covers(&self, g: Point2<f64>, held: Option<Point2<f64>>) -> bool {
        let inside = |(c, room): (Point2<f64>, f64), p: Point2<f64>| {
            room > 0.0 && (p - c).abs().max() <= room
        };
        inside(self.gripper, g)
            && match (self.held, held) {
                (Some(r), Some(p)) => inside(r, p),
                (None, None) => true,
                _ => false,
            }
    }
}

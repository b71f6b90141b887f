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
//! 2. either the gripper and the held object stand still this step (a kinematic body
//!    commanded to where it is wakes nothing), or both stay inside their *room*: a box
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
//! world is as it was, the command the same), so they are only counted: the clock, the step
//! count and the observer's call (`Run::rest`).
//!
//! Rapier keeps state a skipped step would have touched: its broad-phase tree follows
//! each moved leaf step by step (and, per step, its incremental optimiser — off in this
//! world), and a kinematic body's stored velocity advances only in steps. None of it moves
//! a body, but it can change the order in which later contact pairs are visited, and with
//! it the f32 rounding of a contact solve. Measured: every golden episode (both motions) is
//! bit-identical — metrics, events, final-pose digest — and so are 1,997 of 2,000
//! default-preset episodes (seeds 0..1000, min-rearrange and baseline); in the other three
//! every count and time is the same, a penetration maximum differs by at most 0.07 mm and
//! the travel by 0.01 mm, and the poses differ from the first contact after a skip at the
//! f32 rounding level (3e-7 m), which later pushes can grow (to 0.9 mm in one). Tests:
//! `crates/sim/tests/golden.rs` (every golden both ways), `tests/fast_forward.rs` (the 1000 seeds).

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

//! How far the kinematic gripper (and the object it holds) may press into what it touches.
//!
//! Rapier gives a kinematic body infinite mass: it moves wherever it is commanded and a
//! dynamic object it presses against a wall or into other objects is squeezed into them
//! without limit. A real gripper stalls instead. So each step's commanded move is cut short
//! where it would press the gripper or the held disc deeper than [`PUSH_DEPTH`] into an
//! object (an object already overlapped deeper may not be pressed deeper still): a free
//! object is pushed ahead as before (Rapier resolves the contact within the step), a jammed
//! one stops the gripper, and the executor ends a move that makes no progress for
//! [`JAM_TIME`] as [`crate::Failure::Jammed`].

use declutter_geom::{CObstacle, Outline};
use nalgebra::{Point2, Vector2};
use std::borrow::Cow;

/// How deep (m) the gripper or the held object may press into an object it pushes:
/// below `declutter_geom::tol::BODY_OVERLAP_TOL`, with room for what Rapier's step adds.
pub(crate) const PUSH_DEPTH: f64 = 1e-3;

/// An object pressed this deep (m) into another object or a wall is squeezed: the
/// gripper presses it no deeper (a chain of objects jammed against a wall stops the
/// gripper instead of being crushed by it).
pub(crate) const SQUEEZED: f64 = 5e-4;

/// How long (s) a move may be held back by the push limit without progress before it
/// fails as jammed.
pub(crate) const JAM_TIME: f64 = 2.0;

/// Less than this (m) of travel in a step is no progress.
pub(crate) const NO_PROGRESS: f64 = 1e-6;

/// How much of a step a probe along the move takes, to tell whether a move from a pose at
/// the allowed overlap goes deeper.
const PROBE: f64 = 1e-6;

/// The largest `t` in `[0, 1]` such that the outline `mover` translating from `a` towards
/// `b` keeps, up to `a + t (b − a)`, its overlap with each of `others` (a tag, centre,
/// outline as it lies, whether it is squeezed) within the larger of [`PUSH_DEPTH`] (0 for
/// a squeezed one) and the overlap it has now; and the tag of the one that cut the move
/// short, if one did. Two discs in closed form; any other pair on their C-obstacle
/// ([`CObstacle::between`]: the overlap along the move is convex, its first rise past the
/// allowed depth found by [`CObstacle::segment_entry`]).
pub(crate) fn push_limit<'o, T: Copy>(
    a: Point2<f64>,
    b: Point2<f64>,
    mover: &Outline,
    others: impl Iterator<Item = (T, Point2<f64>, Cow<'o, Outline>, bool)>,
) -> (f64, Option<T>) {
    let mut t_max: f64 = 1.0;
    let mut by = None;
    for (tag, c, other, squeezed) in others {
        let depth = if squeezed { 0.0 } else { PUSH_DEPTH };
        let t = match (mover, other.as_ref()) {
            (Outline::Disc(r), Outline::Disc(rc)) => disc_limit(a, b, *r, c, *rc, depth),
            (m, o) => shape_limit(a, b, m, c, o, depth),
        };
        if let Some(t) = t.filter(|&t| t < t_max) {
            t_max = t;
            by = Some(tag);
        }
    }
    (t_max, by)
}

/// Where the disc of radius `r` moving `a → b` first presses the disc at `c` of radius
/// `rc` deeper than `depth` (or than it is pressed now), if it does.
fn disc_limit(
    a: Point2<f64>,
    b: Point2<f64>,
    r: f64,
    c: Point2<f64>,
    rc: f64,
    depth: f64,
) -> Option<f64> {
    let d = b - a;
    {
        let now = r + rc - (a - c).norm();
        // The disc of centres at which the overlap would exceed what is allowed.
        let reach = r + rc - depth.max(now);
        if reach <= 0.0 {
            return None;
        }
        let f = a - c;
        let (aa, bb, cc) = (
            d.norm_squared(),
            f.dot(&d),
            f.norm_squared() - reach * reach,
        );
        if aa == 0.0 {
            return None;
        }
        if cc <= 0.0 {
            // On that disc's boundary already: only moves that do not go deeper.
            return (bb < 0.0).then_some(0.0);
        }
        let disc = bb * bb - aa * cc;
        if disc <= 0.0 {
            return None;
        }
        let t = (-bb - disc.sqrt()) / aa;
        (0.0..=1.0).contains(&t).then_some(t)
    }
}

/// Where `mover` translating `a → b` first presses `other` at `c` deeper than `depth` (or
/// than it is pressed now), if it does.
fn shape_limit(
    a: Point2<f64>,
    b: Point2<f64>,
    mover: &Outline,
    c: Point2<f64>,
    other: &Outline,
    depth: f64,
) -> Option<f64> {
    if a == b {
        return None;
    }
    let cobs = CObstacle::between(other, c, mover, Vector2::zeros());
    let now = -cobs.signed_distance(&a);
    let allowed = depth.max(now);
    let reach = cobs.dilated(-allowed);
    if reach.signed_distance(&a) <= 0.0 {
        // At the allowed overlap already: only moves that do not go deeper (the overlap
        // is convex along the move, so one that does not rise at first never does).
        let probe = a + (b - a) * PROBE;
        return (reach.signed_distance(&probe) < reach.signed_distance(&a)).then_some(0.0);
    }
    reach.segment_entry(&a, &b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_move_stops_where_the_overlap_would_pass_the_push_depth() {
        let (a, b) = (Point2::new(0.0, 0.0), Point2::new(0.1, 0.0));
        // A disc of radius 0.02 ahead at x = 0.06, the mover's radius 0.02: contact at
        // x = 0.02, the push depth reached at x = 0.02 + PUSH_DEPTH.
        let disc = |r: f64| Cow::Owned(Outline::Disc(r));
        let mover = Outline::Disc(0.02);
        let ahead = [(7, Point2::new(0.06, 0.0), disc(0.02), false)];
        let (t, by) = push_limit(a, b, &mover, ahead.into_iter());
        assert!((t * 0.1 - (0.02 + PUSH_DEPTH)).abs() < 1e-12, "{t}");
        assert_eq!(by, Some(7));
        // Squeezed: the move stops at contact.
        let squeezed = [(7, Point2::new(0.06, 0.0), disc(0.02), true)];
        let (t, _) = push_limit(a, b, &mover, squeezed.into_iter());
        assert!((t * 0.1 - 0.02).abs() < 1e-12, "{t}");
        // Nothing in the way: the whole move.
        let far = [(1, Point2::new(0.06, 0.5), disc(0.02), false)];
        assert_eq!(push_limit(a, b, &mover, far.into_iter()), (1.0, None));
        // Already overlapping by 2 mm (more than the push depth): moving deeper is
        // refused, moving away is free.
        let c = [(2, Point2::new(0.038, 0.0), disc(0.02), false)];
        assert_eq!(
            push_limit(a, b, &mover, c.clone().into_iter()),
            (0.0, Some(2))
        );
        let away = Point2::new(-0.1, 0.0);
        assert_eq!(push_limit(a, away, &mover, c.into_iter()), (1.0, None));
    }

    #[test]
    fn a_box_pushes_no_deeper_than_the_push_depth() {
        use declutter_geom::ConvexPolygon;
        let boxed = |angle: f64| Outline::Convex(ConvexPolygon::rectangle([0.04, 0.02], angle));
        let (a, b) = (Point2::new(0.0, 0.0), Point2::new(0.1, 0.0));
        // The gripper (radius 0.02) towards a box 0.04 wide at x = 0.06: contact at
        // x = 0.02, the push depth reached at x = 0.02 + PUSH_DEPTH.
        let ahead = [(3, Point2::new(0.06, 0.0), Cow::Owned(boxed(0.0)), false)];
        let (t, by) = push_limit(a, b, &Outline::Disc(0.02), ahead.clone().into_iter());
        assert!((t * 0.1 - (0.02 + PUSH_DEPTH)).abs() < 1e-12, "{t}");
        assert_eq!(by, Some(3));
        // A box carried into a box turned by 90°: face to face, 0.01 + 0.01 apart at x = 0.04.
        let (t, _) = push_limit(
            a,
            b,
            &boxed(std::f64::consts::FRAC_PI_2),
            ahead.clone().into_iter(),
        );
        assert!((t * 0.1 - (0.03 + PUSH_DEPTH)).abs() < 1e-12, "{t}");
        // Pressed 2.5 mm in already (past the depth): deeper is refused, away is free.
        let at = Point2::new(0.0225, 0.0);
        let c = [(3, Point2::new(0.06, 0.0), Cow::Owned(boxed(0.0)), false)];
        assert_eq!(
            push_limit(at, b, &Outline::Disc(0.02), c.clone().into_iter()),
            (0.0, Some(3))
        );
        assert_eq!(
            push_limit(
                at,
                Point2::new(-0.1, 0.0),
                &Outline::Disc(0.02),
                c.into_iter()
            ),
            (1.0, None)
        );
    }
}

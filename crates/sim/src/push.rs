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

use nalgebra::Point2;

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

/// The largest `t` in `[0, 1]` such that a disc of radius `r` moving from `a` towards `b`
/// keeps, up to `a + t (b − a)`, its overlap with each disc of `others` (a tag, centre,
/// radius, whether it is squeezed) within the larger of [`PUSH_DEPTH`] (0 for a squeezed
/// disc) and the overlap it has now; and the tag of the disc that cut the move short, if
/// one did.
pub(crate) fn push_limit<T: Copy>(
    a: Point2<f64>,
    b: Point2<f64>,
    r: f64,
    others: impl Iterator<Item = (T, Point2<f64>, f64, bool)>,
) -> (f64, Option<T>) {
    let d = b - a;
    let mut t_max: f64 = 1.0;
    let mut by = None;
    for (tag, c, rc, squeezed) in others {
        let now = r + rc - (a - c).norm();
        let depth = if squeezed { 0.0 } else { PUSH_DEPTH };
        // The disc of centres at which the overlap would exceed what is allowed.
        let reach = r + rc - depth.max(now);
        if reach <= 0.0 {
            continue;
        }
        let f = a - c;
        let (aa, bb, cc) = (
            d.norm_squared(),
            f.dot(&d),
            f.norm_squared() - reach * reach,
        );
        if aa == 0.0 {
            continue;
        }
        if cc <= 0.0 {
            // On that disc's boundary already: only moves that do not go deeper.
            if bb < 0.0 {
                t_max = 0.0;
                by = Some(tag);
            }
            continue;
        }
        let disc = bb * bb - aa * cc;
        if disc <= 0.0 {
            continue;
        }
        let t = (-bb - disc.sqrt()) / aa;
        if (0.0..=1.0).contains(&t) && t < t_max {
            t_max = t;
            by = Some(tag);
        }
    }
    (t_max, by)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_move_stops_where_the_overlap_would_pass_the_push_depth() {
        let (a, b) = (Point2::new(0.0, 0.0), Point2::new(0.1, 0.0));
        // A disc of radius 0.02 ahead at x = 0.06, the mover's radius 0.02: contact at
        // x = 0.02, the push depth reached at x = 0.02 + PUSH_DEPTH.
        let ahead = [(7, Point2::new(0.06, 0.0), 0.02, false)];
        let (t, by) = push_limit(a, b, 0.02, ahead.into_iter());
        assert!((t * 0.1 - (0.02 + PUSH_DEPTH)).abs() < 1e-12, "{t}");
        assert_eq!(by, Some(7));
        // Squeezed: the move stops at contact.
        let squeezed = [(7, Point2::new(0.06, 0.0), 0.02, true)];
        let (t, _) = push_limit(a, b, 0.02, squeezed.into_iter());
        assert!((t * 0.1 - 0.02).abs() < 1e-12, "{t}");
        // Nothing in the way: the whole move.
        let far = [(1, Point2::new(0.06, 0.5), 0.02, false)];
        assert_eq!(push_limit(a, b, 0.02, far.into_iter()), (1.0, None));
        // Already overlapping by 2 mm (more than the push depth): moving deeper is
        // refused, moving away is free.
        let c = [(2, Point2::new(0.038, 0.0), 0.02, false)];
        assert_eq!(push_limit(a, b, 0.02, c.into_iter()), (0.0, Some(2)));
        let away = Point2::new(-0.1, 0.0);
        assert_eq!(push_limit(a, away, 0.02, c.into_iter()), (1.0, None));
    }
}

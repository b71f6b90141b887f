//! Blocked intervals along a circle or a side, and the free gaps between them.
//!
//! On a circle the parameter is the diamond turn of the direction from its centre
//! ([`crate::angle::diamond`]: increasing with the angle, a whole turn [`TURN`] = 4), not
//! the angle itself: the kernel finds and orders its crossings without trigonometry.

use super::VKey;
use crate::angle::DIAMOND_TURN as TURN;

/// An interval of blocked parameter (a diamond turn on a circle, a distance along a side)
/// with the vertex keys at its two ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct Blocked {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) lo_key: VKey,
    pub(super) hi_key: VKey,
}

/// A free CCW arc `(a0, a1, key at a0, key at a1)` of a circle, in diamond turns; no keys
/// on a full circle.
pub(super) type Gap = (f64, f64, Option<VKey>, Option<VKey>);

/// Sort `iv` and merge overlapping intervals in place (an interval that extends the last
/// one takes over its upper key); `iv` keeps the merged ones, in order.
pub(super) fn merge_sorted(iv: &mut Vec<Blocked>) {
    sort_stably(iv);
    let mut kept = 0;
    for k in 0..iv.len() {
        let b = iv[k];
        if kept > 0 && b.lo <= iv[kept - 1].hi {
            let last = &mut iv[kept - 1];
            if b.hi > last.hi {
                last.hi = b.hi;
                last.hi_key = b.hi_key;
            }
        } else {
            iv[kept] = b;
            kept += 1;
        }
    }
    iv.truncate(kept);
}

/// Below this many intervals [`sort_stably`] sorts by insertion: a circle's list is a
/// handful (one per overlapping neighbour and side), where the standard library's stable
/// sort spends more on choosing its method than on sorting.
const INSERTION_SORT_BELOW: usize = 24;

/// Sort by `(lo, hi)` ([`f64::total_cmp`]), equal intervals keeping their order: the
/// standard library's stable sort, by insertion on short lists (the same order, both
/// being stable sorts by the same comparison).
fn sort_stably(iv: &mut [Blocked]) {
    let order = |a: &Blocked, b: &Blocked| a.lo.total_cmp(&b.lo).then(a.hi.total_cmp(&b.hi));
    if iv.len() >= INSERTION_SORT_BELOW {
        iv.sort_by(order);
        return;
    }
    for k in 1..iv.len() {
        let b = iv[k];
        let mut j = k;
        while j > 0 && order(&b, &iv[j - 1]).is_lt() {
            iv[j] = iv[j - 1];
            j -= 1;
        }
        iv[j] = b;
    }
}

/// The free CCW arcs of a circle with the given blocked intervals, into `out` (cleared
/// first); `false` when it is fully covered. With nothing blocked, one full-circle arc
/// without end keys.
pub(super) fn circle_gaps(iv: &mut Vec<Blocked>, out: &mut Vec<Gap>) -> bool {
    out.clear();
    if iv.iter().any(|b| b.hi - b.lo >= TURN) {
        return false;
    }
    if iv.is_empty() {
        out.push((0.0, TURN, None, None));
        return true;
    }
    merge_sorted(iv);
    let m = iv;
    // Wrap: intervals running past a whole turn swallow those at the start.
    let mut first = 0;
    while m.len() - first > 1 {
        let last = m[m.len() - 1];
        let f = m[first];
        if last.hi - TURN >= f.lo {
            let l = m.last_mut().expect("non-empty");
            if f.hi + TURN > l.hi {
                l.hi = f.hi + TURN;
                l.hi_key = f.hi_key;
            }
            first += 1;
        } else {
            break;
        }
    }
    let m = &m[first..];
    let last = m[m.len() - 1];
    if last.hi - TURN >= m[0].lo {
        return false;
    }
    for k in 0..m.len() {
        let (g0, k0) = (m[k].hi, m[k].hi_key);
        let (g1, k1) = if k + 1 < m.len() {
            (m[k + 1].lo, m[k + 1].lo_key)
        } else {
            (m[0].lo + TURN, m[0].lo_key)
        };
        if g1 > g0 {
            out.push((g0, g1, Some(k0), Some(k1)));
        }
    }
    true
}

/// Whether CCW arcs `[a0, a1]` and `[b0, b1]` (diamond turns, which may exceed a whole
/// turn) share a stretch of positive length.
pub(super) fn arcs_overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> bool {
    [-2.0 * TURN, -TURN, 0.0, TURN, 2.0 * TURN]
        .iter()
        .any(|&sh| a0.max(b0 + sh) < a1.min(b1 + sh))
}

/// Whether diamond turn `t` (in `[0, 4)`) lies in the CCW interval `[a0, a1]` (`a0 ≥ 0`,
/// `a1 − a0 ≤ 4`).
pub(super) fn angle_in(t: f64, a0: f64, a1: f64) -> bool {
    (t >= a0 && t <= a1) || (t + TURN >= a0 && t + TURN <= a1)
}

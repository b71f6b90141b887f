//! Blocked intervals along a circle or a side, and the free gaps between them.

use super::VKey;
use std::f64::consts::TAU;

/// An interval of blocked parameter (an angle on a circle, a distance along a side) with
/// the vertex keys at its two ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct Blocked {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) lo_key: VKey,
    pub(super) hi_key: VKey,
}

/// A free CCW arc `(a0, a1, key at a0, key at a1)` of a circle; no keys on a full circle.
pub(super) type Gap = (f64, f64, Option<VKey>, Option<VKey>);

/// `a` in `[0, 2π)`.
pub(super) fn norm_angle(a: f64) -> f64 {
    // `rem_euclid` bit for bit, without its `fmod` call on the usual inputs (within one
    // turn of `[0, 2π)`): below, `a % TAU` is `a`; above, `a - TAU` is exact (Sterbenz).
    let r = if (0.0..TAU).contains(&a) {
        a
    } else if a < 0.0 && a > -TAU {
        a + TAU
    } else if (TAU..2.0 * TAU).contains(&a) {
        a - TAU
    } else {
        a.rem_euclid(TAU)
    };
    if r >= TAU {
        0.0
    } else {
        r
    }
}

/// Sort `iv` and merge overlapping intervals in place (an interval that extends the last
/// one takes over its upper key); `iv` keeps the merged ones, in order.
pub(super) fn merge_sorted(iv: &mut Vec<Blocked>) {
    iv.sort_by(|a, b| a.lo.total_cmp(&b.lo).then(a.hi.total_cmp(&b.hi)));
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

/// The free CCW arcs of a circle with the given blocked intervals; `None` when it is fully
/// covered. With nothing blocked, one full-circle arc without end keys.
pub(super) fn circle_gaps(iv: &mut Vec<Blocked>) -> Option<Vec<Gap>> {
    if iv.iter().any(|b| b.hi - b.lo >= TAU) {
        return None;
    }
    if iv.is_empty() {
        return Some(vec![(0.0, TAU, None, None)]);
    }
    merge_sorted(iv);
    let m = iv;
    // Wrap: intervals running past 2π swallow those at the start.
    let mut first = 0;
    while m.len() - first > 1 {
        let last = m[m.len() - 1];
        let f = m[first];
        if last.hi - TAU >= f.lo {
            let l = m.last_mut().expect("non-empty");
            if f.hi + TAU > l.hi {
                l.hi = f.hi + TAU;
                l.hi_key = f.hi_key;
            }
            first += 1;
        } else {
            break;
        }
    }
    let m = &m[first..];
    let last = m[m.len() - 1];
    if last.hi - TAU >= m[0].lo {
        return None;
    }
    let mut out = Vec::with_capacity(m.len());
    for k in 0..m.len() {
        let (g0, k0) = (m[k].hi, m[k].hi_key);
        let (g1, k1) = if k + 1 < m.len() {
            (m[k + 1].lo, m[k + 1].lo_key)
        } else {
            (m[0].lo + TAU, m[0].lo_key)
        };
        if g1 > g0 {
            out.push((g0, g1, Some(k0), Some(k1)));
        }
    }
    Some(out)
}

/// Whether CCW arcs `[a0, a1]` and `[b0, b1]` (angles may exceed 2π) share a stretch of
/// positive length.
pub(super) fn arcs_overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> bool {
    [-2.0 * TAU, -TAU, 0.0, TAU, 2.0 * TAU]
        .iter()
        .any(|&sh| a0.max(b0 + sh) < a1.min(b1 + sh))
}

/// Whether angle `t` lies in the CCW interval `[a0, a1]` (`a0 ≥ 0`, `a1 − a0 ≤ 2π`).
pub(super) fn angle_in(t: f64, a0: f64, a1: f64) -> bool {
    let t = norm_angle(t);
    (t >= a0 && t <= a1) || (t + TAU >= a0 && t + TAU <= a1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The definition `norm_angle` shortcuts.
    fn by_rem_euclid(a: f64) -> f64 {
        let r = a.rem_euclid(TAU);
        if r >= TAU {
            0.0
        } else {
            r
        }
    }

    #[test]
    fn norm_angle_is_rem_euclid_bit_for_bit() {
        let mut next = crate::test_rng::unit_stream(0x9e37_79b9_7f4a_7c15_u64);
        let edges = [
            0.0,
            -0.0,
            TAU,
            -TAU,
            2.0 * TAU,
            -2.0 * TAU,
            PI,
            -PI,
            1e-300,
            -1e-300,
        ];
        let near = edges.iter().flat_map(|&e| [e, e.next_up(), e.next_down()]);
        let random = (0..100_000).map(|_| (next() - 0.4) * 5.0 * TAU);
        for a in near.chain(random) {
            assert_eq!(norm_angle(a).to_bits(), by_rem_euclid(a).to_bits(), "{a:e}");
        }
    }
}

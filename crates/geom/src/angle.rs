//! Angles reduced to one turn: the reduction the router uses on every arc, without `fmod`
//! where it is not needed; and *diamond turns*, the trigonometry-free measure of direction
//! the reachability kernel orders the points of each circle by.
//!
//! A diamond turn is the position of a direction on the unit diamond `|x| + |y| = 1`,
//! counter-clockwise from `+x`: `(1, 0)` is 0, `(0, 1)` is 1, `(−1, 0)` is 2, `(0, −1)` is 3,
//! and a whole turn is [`DIAMOND_TURN`] = 4. It is a strictly increasing function of the
//! angle (within one quadrant `y / (x + y)` grows with `atan2(y, x)`), so sorting points on
//! a circle by it, merging intervals of it and testing whether a direction lies in an
//! interval of it give the answers the angle gives, up to the last bit of a point's
//! coordinates; and a half turn is 2 exactly (`(x, y)` and `(−x, −y)` are 2 apart). It
//! costs one division, where `atan2` and `acos` cost 40 to 80 instructions each: on the
//! ring of 100 objects the kernel's pairs called `atan2` 571 and `acos` 1,142 times.

use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, TAU};

/// A whole turn in diamond turns.
pub(crate) const DIAMOND_TURN: f64 = 4.0;

/// The diamond turn of direction `v` (not zero), in `[0, 4)`.
pub(crate) fn diamond(v: Vector2<f64>) -> f64 {
    let (x, y) = (v.x, v.y);
    if y >= 0.0 {
        if x >= 0.0 {
            y / (x + y)
        } else {
            1.0 - x / (y - x)
        }
    } else if x < 0.0 {
        2.0 - y / (-x - y)
    } else {
        let t = 3.0 + x / (x - y);
        // Just below the +x axis the sum can round to a whole turn.
        if t >= DIAMOND_TURN {
            0.0
        } else {
            t
        }
    }
}

/// A direction (not of unit length: on the diamond) at diamond turn `t ≥ 0`.
fn diamond_point(t: f64) -> Vector2<f64> {
    // The kernel's turns are below three turns (an arc's end, a middle): subtracting whole
    // turns is exact there (Sterbenz), where `%` is a call into a software `fmod`.
    let t = if t < DIAMOND_TURN {
        t
    } else if t < 2.0 * DIAMOND_TURN {
        t - DIAMOND_TURN
    } else {
        t % DIAMOND_TURN
    };
    let (q, f) = (t.floor(), t - t.floor());
    match q as u8 {
        0 => Vector2::new(1.0 - f, f),
        1 => Vector2::new(-f, 1.0 - f),
        2 => Vector2::new(f - 1.0, -f),
        _ => Vector2::new(f, f - 1.0),
    }
}

/// The unit vector at diamond turn `t ≥ 0` (any number of turns).
pub(crate) fn diamond_unit(t: f64) -> Vector2<f64> {
    let p = diamond_point(t);
    p / p.norm()
}

/// The diamond turns `(lo, hi)` of the counter-clockwise interval from direction `from` to
/// direction `to`, `lo` in `[0, 4)` and `lo ≤ hi < lo + 4`, whose angle is known to be
/// more than half a turn (`wide`) or not: the side of 2 the span lies on is taken from
/// `wide`, so rounding at the ends of an interval of nearly nothing or nearly a whole turn
/// cannot flip it to the other.
pub(crate) fn diamond_interval(from: Vector2<f64>, to: Vector2<f64>, wide: bool) -> (f64, f64) {
    let lo = diamond(from);
    let mut hi = diamond(to);
    if hi < lo {
        hi += DIAMOND_TURN;
    }
    let span = hi - lo;
    let half = 0.5 * DIAMOND_TURN;
    if !wide && span > half {
        // Nearly nothing that rounded past the start, or nearly a half turn.
        hi = if span > 1.5 * half { lo } else { lo + half };
    } else if wide && span < half {
        hi = if span < 0.5 * half {
            lo + DIAMOND_TURN
        } else {
            lo + half
        };
    }
    (lo, hi)
}

/// The angle, radians, of the counter-clockwise arc from diamond turn `a0` to `a1`
/// (`a0 ≤ a1 ≤ a0 + 4`): one `atan2`, with the side of a half turn taken from the diamond
/// span (exactly 2 for a half turn), so rounding cannot turn an arc of nearly nothing into
/// a whole turn or the reverse.
pub(crate) fn diamond_span_angle(a0: f64, a1: f64) -> f64 {
    let span = a1 - a0;
    if span >= DIAMOND_TURN {
        return TAU;
    }
    let (u, v) = (diamond_point(a0), diamond_point(a1));
    let phi = (u.x * v.y - u.y * v.x).atan2(u.dot(&v));
    if span <= 0.5 * DIAMOND_TURN {
        if phi < -FRAC_PI_2 {
            phi + TAU
        } else {
            phi.max(0.0)
        }
    } else if phi < FRAC_PI_2 {
        phi + TAU
    } else {
        phi
    }
}

/// `a.rem_euclid(TAU)` bit for bit, without its `fmod` call on the usual inputs (within
/// one turn of `[0, 2π)`): there `a % TAU` is `a`, and `a - TAU` is exact (Sterbenz).
/// Like `rem_euclid`, it may return `TAU` itself for a tiny negative `a`.
///
/// `fmod` is a call into compiler-builtins' software remainder (≈ 40 instructions); the
/// router reduces about nine angles per bitangent it looks at.
pub(crate) fn rem_tau(a: f64) -> f64 {
    if (0.0..TAU).contains(&a) {
        a
    } else if a < 0.0 && a > -TAU {
        a + TAU
    } else if (TAU..2.0 * TAU).contains(&a) {
        a - TAU
    } else {
        a.rem_euclid(TAU)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The diamond turn orders directions as the angle does, a half turn is 2, and
    /// [`diamond_unit`] inverts it; spans measured from it agree with the angle's.
    #[test]
    fn diamond_turns_follow_the_angle() {
        let mut next = crate::test_rng::unit_stream(0x51_7cc1_b727_220a_u64);
        let mut dirs: Vec<(f64, f64)> = (0..20_000)
            .map(|_| {
                let a = next() * TAU;
                let v = Vector2::new(a.cos(), a.sin()) * (0.01 + next());
                (v.y.atan2(v.x).rem_euclid(TAU), diamond(v))
            })
            .collect();
        for k in 0..8 {
            let a = k as f64 * FRAC_PI_2 / 2.0;
            let v = Vector2::new(a.cos(), a.sin());
            dirs.push((v.y.atan2(v.x).rem_euclid(TAU), diamond(v)));
        }
        for &(_, t) in &dirs {
            assert!((0.0..DIAMOND_TURN).contains(&t), "{t}");
        }
        assert_eq!(diamond(Vector2::new(1.0, 0.0)), 0.0);
        assert_eq!(diamond(Vector2::new(0.0, 1.0)), 1.0);
        assert_eq!(diamond(Vector2::new(-1.0, 0.0)), 2.0);
        assert_eq!(diamond(Vector2::new(0.0, -1.0)), 3.0);
        assert_eq!(diamond(Vector2::new(1.0, -1e-300)), 0.0);
        dirs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in dirs.windows(2) {
            if w[1].0 - w[0].0 > 1e-12 {
                assert!(w[1].1 > w[0].1, "{w:?}");
            }
        }
        for _ in 0..20_000 {
            let t = next() * DIAMOND_TURN;
            let u = diamond_unit(t);
            assert!((u.norm() - 1.0).abs() < 1e-15);
            assert!((diamond(u) - t).abs() < 1e-12, "{t}");
            let v = Vector2::new(-u.x, -u.y);
            let half = (diamond(v) - t).rem_euclid(DIAMOND_TURN);
            assert!((half - 2.0).abs() < 1e-12, "{t}: {half}");
            let s = next() * DIAMOND_TURN;
            let (a, b) = (u, diamond_unit(t + s));
            let want = (a.x * b.y - a.y * b.x).atan2(a.dot(&b)).rem_euclid(TAU);
            let got = diamond_span_angle(t, t + s);
            assert!(
                (got - want).abs() < 1e-9 || (got - want).abs() > TAU - 1e-9,
                "{s}"
            );
        }
        assert_eq!(diamond_span_angle(1.0, 1.0), 0.0);
        assert_eq!(diamond_span_angle(0.5, 4.5), TAU);
        let tiny = Vector2::new(1.0, 1e-17);
        let x = Vector2::new(1.0, 0.0);
        assert_eq!(diamond_interval(tiny, x, false).1, diamond(tiny));
        let (lo, hi) = diamond_interval(x, tiny, true);
        assert!(hi - lo > 3.9, "{lo} {hi}");
    }

    #[test]
    fn rem_tau_is_rem_euclid_bit_for_bit() {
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
            assert_eq!(rem_tau(a).to_bits(), a.rem_euclid(TAU).to_bits(), "{a:e}");
        }
    }
}

//! Angles reduced to one turn: the reduction the reachability kernels and the router use
//! on every arc, without `fmod` where it is not needed.

use std::f64::consts::TAU;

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

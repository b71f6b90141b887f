//! A tiny seeded stream of uniform numbers for the unit tests (xorshift64): the same
//! numbers on every platform, with no dependency. Not for anything but tests.

/// Uniform numbers in `[0, 1)` from `seed` (which must not be 0), by xorshift64.
pub(crate) fn unit_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

//! 64-bit FNV-1a and the digest it produces: the one hash behind an episode's determinism
//! digest and a scene's digest in experiment rows. Not cryptographic: it names bytes so that
//! two runs can be compared, it does not protect them.

use std::fmt;
use std::str::FromStr;

/// An FNV-1a hasher over bytes, `u64`s (little endian) and `f64` bit patterns.
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Feed bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Feed a `u64` (little endian).
    pub fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    /// Feed an `f64`'s bit pattern.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    /// The digest of everything fed.
    pub fn finish(self) -> Digest {
        Digest(self.0)
    }

    /// The digest of `bytes` alone.
    pub fn of(bytes: &[u8]) -> Digest {
        let mut h = Fnv1a::default();
        h.bytes(bytes);
        h.finish()
    }
}

/// A 64-bit digest, written (and serialized) as 16 lower-case hex digits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Digest(pub u64);

impl fmt::Display for Digest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// A text that is not 16 hex digits, where a [`Digest`] was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotADigest(pub String);

impl fmt::Display for NotADigest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "expected a digest of 16 hex digits, got '{}'", self.0)
    }
}

impl std::error::Error for NotADigest {}

impl FromStr for Digest {
    type Err = NotADigest;

    fn from_str(s: &str) -> Result<Digest, NotADigest> {
        if s.len() != 16 {
            return Err(NotADigest(s.into()));
        }
        u64::from_str_radix(s, 16)
            .map(Digest)
            .map_err(|_| NotADigest(s.into()))
    }
}

impl serde::Serialize for Digest {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for Digest {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Digest, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_vectors_and_the_text_round_trips() {
        // FNV-1a 64 test vectors (Fowler–Noll–Vo reference): "" and "a".
        assert_eq!(Fnv1a::of(b"").0, 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fnv1a::of(b"a").0, 0xaf63_dc4c_8601_ec8c);
        let d = Fnv1a::of(b"foobar");
        assert_eq!(d.0, 0x8594_4171_f739_67e8);
        assert_eq!(d.to_string(), "85944171f73967e8");
        assert_eq!(d.to_string().parse::<Digest>(), Ok(d));
        assert!("85944171f73967e".parse::<Digest>().is_err());
        assert!("85944171f73967eg".parse::<Digest>().is_err());
    }
}

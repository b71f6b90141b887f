//! Small planar facts the router is built from: unit vectors, rotation sense, tangents
//! from a point, and where a circle meets a segment.

use crate::angle::rem_tau;
use crate::cspace::Disc;
use crate::tol::CROSS_REL;
use nalgebra::{Point2, Vector2};

/// The unit vector at angle `a`.
pub(super) fn unit(a: f64) -> Vector2<f64> {
    Vector2::new(a.cos(), a.sin())
}

/// The z component of `a × b`.
pub(super) fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Which way a path turns round a disc it is tangent to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Sense {
    /// Clockwise.
    Cw,
    /// Counter-clockwise.
    Ccw,
}

impl Sense {
    /// `+1` counter-clockwise, `−1` clockwise: the sign of a sweep angle in this sense.
    pub(super) fn sign(self) -> f64 {
        match self {
            Sense::Ccw => 1.0,
            Sense::Cw => -1.0,
        }
    }

    /// The sense of travelling along `travel` at a point whose direction from the disc's
    /// centre is `radius_dir`; `None` when the two are parallel (within [`CROSS_REL`]).
    pub(super) fn of(radius_dir: Vector2<f64>, travel: Vector2<f64>) -> Option<Sense> {
        let c = cross(radius_dir, travel);
        let scale = radius_dir.norm() * travel.norm();
        if c > CROSS_REL * scale {
            Some(Sense::Ccw)
        } else if c < -CROSS_REL * scale {
            Some(Sense::Cw)
        } else {
            None
        }
    }

    /// The angle (in `[0, 2π)`) from `from` to `to` going round in this sense.
    pub(super) fn ahead(self, from: f64, to: f64) -> f64 {
        match self {
            Sense::Ccw => rem_tau(to - from),
            Sense::Cw => rem_tau(from - to),
        }
    }
}

/// Tangent points on `d` seen from `p` (outside `d`), as angles.
pub(super) fn tangents_from(p: &Point2<f64>, d: &Disc) -> Option<[f64; 2]> {
    let v = p - d.c;
    let dist = v.norm();
    if dist <= d.r {
        return None;
    }
    let al = (d.r / dist).acos();
    let th = v.y.atan2(v.x);
    Some([th - al, th + al])
}

/// Where circle `d` meets the segment `p → q` (parameter within `[-slack, len + slack]`).
pub(super) fn wall_crossings(
    d: &Disc,
    p: &Point2<f64>,
    q: &Point2<f64>,
    slack: f64,
) -> [Option<Point2<f64>>; 2] {
    let e = (q - p).normalize();
    let nrm = Vector2::new(-e.y, e.x);
    let h = nrm.dot(&(d.c - p));
    if h.abs() >= d.r {
        return [None, None];
    }
    let half = (d.r * d.r - h * h).sqrt();
    let foot = d.c - nrm * h;
    let len = (q - p).norm();
    [-1.0, 1.0].map(|sgn| {
        let x = foot + e * (sgn * half);
        let t = (x - p).dot(&e);
        (t >= -slack && t <= len + slack).then_some(x)
    })
}

/// The arc a path may still sweep round a circle before it must leave it (from angle
/// `from`, `room` radians in `sense`), as the range of `v · n(a)` over its outward normals
/// `n(a)`: the cheap, trigonometry-free test of whether a line tangent to the circle at a
/// point of the arc can be at signed distance `h` from the circle's centre offset by `v`
/// (a bitangent to a disc at `v` needs `h = r ∓ r'`). Conservative by a relative
/// [`Room::SLACK`], so it only rules out what the exact angle test would reject.
#[derive(Debug, Clone, Copy)]
pub(super) struct Room {
    n0: Vector2<f64>,
    n1: Vector2<f64>,
    sense: Sense,
}

impl Room {
    /// Relative slack of [`Room::admits`], against rounding in the exact test's angles.
    const SLACK: f64 = 1e-8;

    /// The room from `from` sweeping `room` in `sense`; `None` when it is half a turn or
    /// more (then every direction is in it and nothing is ruled out).
    pub(super) fn new(from: f64, room: f64, sense: Sense) -> Option<Room> {
        (room < 3.0).then(|| Room {
            n0: unit(from),
            n1: unit(from + sense.sign() * room),
            sense,
        })
    }

    /// Whether direction `u` lies within the arc (which is less than half a turn).
    fn contains(&self, u: Vector2<f64>) -> bool {
        let s = self.sense.sign();
        s * cross(self.n0, u) >= 0.0 && s * cross(u, self.n1) >= 0.0
    }

    /// The range `(lo, hi)` of `v · n(a)` over the arc's normals `n(a)` (`d = |v|`): its
    /// ends, or `±d` where the arc holds `±v`.
    fn range(&self, v: Vector2<f64>, d: f64) -> (f64, f64) {
        let (f0, f1) = (v.dot(&self.n0), v.dot(&self.n1));
        let hi = if self.contains(v) { d } else { f0.max(f1) };
        let lo = if self.contains(-v) { -d } else { f0.min(f1) };
        (lo, hi)
    }

    /// Whether some normal `n(a)` of the arc has `v · n(a)` within slack of one of `hs`.
    pub(super) fn admits(&self, v: Vector2<f64>, d: f64, hs: [f64; 2]) -> bool {
        let (lo, hi) = self.range(v, d);
        let slack = Self::SLACK * (d + hs[1].abs());
        hs.iter().any(|&h| h >= lo - slack && h <= hi + slack)
    }

    /// Whether [`Room::admits`] may hold for some disc of radius at most `r_max` whose
    /// centre lies within `spread` of `v` (`d = |v|`), with `hs = [rj − rk, rj + rk]`: no
    /// when it holds for none, so a block of discs can be skipped whole. Over the arc, `w ·
    /// n(a)` for such a centre `w` stays within `spread` of `v · n(a)`, and each `h` lies in
    /// `[rj − r_max, rj + r_max]`; the slack covers twice [`Room::admits`]'s and rounding.
    pub(super) fn admits_within(
        &self,
        v: Vector2<f64>,
        d: f64,
        spread: f64,
        rj: f64,
        r_max: f64,
    ) -> bool {
        let (lo, hi) = self.range(v, d);
        let (lo, hi) = (lo - spread, hi + spread);
        let reach = d + spread + rj.abs() + r_max;
        let slack = 2.0 * Self::SLACK * reach + 64.0 * f64::EPSILON * (1.0 + reach);
        rj - r_max <= hi + slack && rj + r_max >= lo - slack
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    use std::f64::consts::TAU;

    /// A random departure room of less than half a turn: (from, room, sense).
    fn random_room(u: &mut impl FnMut() -> f64) -> (f64, f64, Sense) {
        let (from, room) = (TAU * u(), 3.0 * u());
        let sense = if u() < 0.5 { Sense::Ccw } else { Sense::Cw };
        (from, room, sense)
    }

    /// [`Room::admits`] never rules out a bitangent the exact angle test (the search's:
    /// departure angle within `room` of `from` in `sense`) would take: 200,000 random arcs
    /// and disc pairs, the four bitangents of each computed with trigonometry.
    #[test]
    fn room_never_rules_out_a_bitangent_the_angle_test_takes() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let (mut ruled_out, mut taken) = (0, 0);
        for _ in 0..200_000 {
            let (rj, rk) = (0.01 + 0.1 * u(), 0.01 + 0.1 * u());
            let d = 0.005 + 0.5 * u();
            let th = TAU * u();
            let v = unit(th) * d;
            let (from, room, sense) = random_room(&mut u);
            let mut departures = Vec::new();
            if d > (rj - rk).abs() {
                let al = ((rj - rk) / d).acos();
                departures.extend([th + al, th - al]);
            }
            if d > rj + rk {
                let al = ((rj + rk) / d).acos();
                departures.extend([th + al, th - al]);
            }
            let exact = departures.iter().any(|&a| sense.ahead(from, a) <= room);
            let r = Room::new(from, room, sense).expect("less than half a turn");
            let admitted = r.admits(v, d, [rj - rk, rj + rk]);
            assert!(
                admitted || !exact,
                "ruled out a bitangent: rj {rj} rk {rk} d {d} th {th} from {from} room {room}"
            );
            taken += usize::from(exact);
            ruled_out += usize::from(!admitted);
        }
        assert!(
            taken > 10_000 && ruled_out > 10_000,
            "{taken} taken, {ruled_out} ruled out"
        );
    }

    /// [`Room::admits_within`] never rules out a ball that holds a disc [`Room::admits`]
    /// admits: 100,000 random arcs and balls, eight random discs in each.
    #[test]
    fn room_never_rules_out_a_ball_holding_an_admitted_disc() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let (mut admitted, mut ruled_out) = (0, 0);
        for _ in 0..100_000 {
            let rj = 0.01 + 0.1 * u();
            let v0 = unit(TAU * u()) * (0.6 * u());
            let spread = 0.2 * u();
            let (from, room, sense) = random_room(&mut u);
            let r = Room::new(from, room, sense).expect("less than half a turn");
            let discs: Vec<(Vector2<f64>, f64)> = (0..8)
                .map(|_| {
                    (
                        v0 + unit(TAU * u()) * (spread * u().sqrt()),
                        0.01 + 0.1 * u(),
                    )
                })
                .collect();
            let r_max = discs.iter().map(|d| d.1).fold(0.0, f64::max);
            let any = discs
                .iter()
                .any(|&(v, rk)| r.admits(v, v.norm(), [rj - rk, rj + rk]));
            let within = r.admits_within(v0, v0.norm(), spread, rj, r_max);
            assert!(
                within || !any,
                "ruled out: v0 {v0:?} spread {spread} rj {rj}"
            );
            admitted += usize::from(any);
            ruled_out += usize::from(!within);
        }
        assert!(
            admitted > 10_000 && ruled_out > 10_000,
            "{admitted} admitted, {ruled_out} ruled out"
        );
    }
}

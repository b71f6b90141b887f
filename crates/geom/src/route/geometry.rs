//! Small planar facts the router is built from: unit vectors, rotation sense, tangents
//! from a point, and where a circle meets a segment.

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
        use std::f64::consts::TAU;
        match self {
            Sense::Ccw => (to - from).rem_euclid(TAU),
            Sense::Cw => (from - to).rem_euclid(TAU),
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

//! The elements of C-obstacle boundaries — arcs and segments — and where they meet: what
//! the shaped reachability (`boundary.rs`) and the shaped router (`route.rs`) share.

use super::CObstacle;
use crate::cspace::lens_half_angle;
use nalgebra::{Point2, Vector2};
use std::f64::consts::{PI, TAU};

/// An element's shape: an arc of angles `a0 .. a0 + sweep` (counter-clockwise), or a
/// segment `p → q`. Its parameter is the angle past `a0`, or the fraction of the way.
#[derive(Debug, Clone, Copy)]
pub(super) enum Geom {
    Arc {
        c: Point2<f64>,
        r: f64,
        a0: f64,
        sweep: f64,
    },
    Seg {
        p: Point2<f64>,
        q: Point2<f64>,
    },
}

impl Geom {
    pub(super) fn at(&self, t: f64) -> Point2<f64> {
        match *self {
            Geom::Arc { c, r, a0, .. } => c + unit(a0 + t) * r,
            Geom::Seg { p, q } => p + (q - p) * t,
        }
    }

    pub(super) fn end(&self) -> f64 {
        match *self {
            Geom::Arc { sweep, .. } => sweep,
            Geom::Seg { .. } => 1.0,
        }
    }

    /// The parameter of the point at angle `a` of an arc, if the arc holds it.
    pub(super) fn arc_param(a0: f64, sweep: f64, a: f64) -> Option<f64> {
        let t = (a - a0).rem_euclid(TAU);
        (t <= sweep).then_some(t)
    }
}

pub(super) fn unit(a: f64) -> Vector2<f64> {
    Vector2::new(a.cos(), a.sin())
}

/// The boundary of a C-obstacle as elements, counter-clockwise: a disc's full circle, or a
/// rounded polygon's arc round each vertex (from one edge's outward normal to the next's)
/// followed by that vertex's edge moved out by the radius.
pub(super) fn outline_elements(o: &CObstacle) -> Vec<Geom> {
    match o {
        CObstacle::Disc(d) => vec![Geom::Arc {
            c: d.c,
            r: d.r,
            a0: 0.0,
            sweep: TAU,
        }],
        CObstacle::Rounded { r, .. } => {
            let w = o.vertices();
            let m = w.len();
            let normal = |i: usize| {
                let e = w[(i + 1) % m] - w[i];
                Vector2::new(e.y, -e.x).normalize()
            };
            let mut out = Vec::with_capacity(2 * m);
            for i in 0..m {
                let (n0, n1) = (normal((i + m - 1) % m), normal(i));
                let a0 = n0.y.atan2(n0.x);
                let sweep = (n1.y.atan2(n1.x) - a0).rem_euclid(TAU);
                out.push(Geom::Arc {
                    c: w[i],
                    r: *r,
                    a0,
                    sweep,
                });
                out.push(Geom::Seg {
                    p: w[i] + n1 * *r,
                    q: w[(i + 1) % m] + n1 * *r,
                });
            }
            out
        }
    }
}

/// The parameters `(on a, on b)` of every point where two elements meet transversally.
pub(super) fn crossings(a: &Geom, b: &Geom) -> Vec<(f64, f64)> {
    match (*a, *b) {
        (Geom::Arc { .. }, Geom::Arc { .. }) => arc_crossings(a, b),
        (Geom::Seg { p, q }, arc @ Geom::Arc { .. }) => line_crossings(&arc, p, q)
            .into_iter()
            .filter(|(_, u)| (0.0..=1.0).contains(u))
            .map(|(t, u)| (u, t))
            .collect(),
        (arc @ Geom::Arc { .. }, Geom::Seg { p, q }) => line_crossings(&arc, p, q)
            .into_iter()
            .filter(|(_, u)| (0.0..=1.0).contains(u))
            .collect(),
        (Geom::Seg { p: p1, q: q1 }, Geom::Seg { p: p2, q: q2 }) => {
            let (d1, d2) = (q1 - p1, q2 - p2);
            let den = d1.perp(&d2);
            if den == 0.0 {
                return Vec::new();
            }
            let w = p2 - p1;
            let (t, u) = (w.perp(&d2) / den, w.perp(&d1) / den);
            if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                vec![(t, u)]
            } else {
                Vec::new()
            }
        }
    }
}

/// The crossings of two arcs, as [`crossings`].
fn arc_crossings(a: &Geom, b: &Geom) -> Vec<(f64, f64)> {
    let (
        &Geom::Arc {
            c: c1,
            r: r1,
            a0: s1,
            sweep: w1,
        },
        &Geom::Arc {
            c: c2,
            r: r2,
            a0: s2,
            sweep: w2,
        },
    ) = (a, b)
    else {
        return Vec::new();
    };
    let v = c2 - c1;
    let d = v.norm();
    if d == 0.0 || d >= r1 + r2 || d <= (r1 - r2).abs() {
        return Vec::new();
    }
    let th = v.y.atan2(v.x);
    let (h1, h2) = (lens_half_angle(d, r1, r2), lens_half_angle(d, r2, r1));
    // θ − h1 on the first is θ + π + h2 on the second, and θ + h1 is θ + π − h2.
    [(th - h1, th + PI + h2), (th + h1, th + PI - h2)]
        .into_iter()
        .filter_map(|(x, y)| Some((Geom::arc_param(s1, w1, x)?, Geom::arc_param(s2, w2, y)?)))
        .collect()
}

/// Where element `g` meets the line through `p` and `q`: `(parameter on g, u)` with the
/// point `p + u (q − p)`; a segment `g` only within itself.
pub(super) fn line_crossings(g: &Geom, p: Point2<f64>, q: Point2<f64>) -> Vec<(f64, f64)> {
    let d = q - p;
    match *g {
        Geom::Arc { c, r, a0, sweep } => {
            let f = p - c;
            let (aa, bb, cc) = (d.norm_squared(), f.dot(&d), f.norm_squared() - r * r);
            let disc = bb * bb - aa * cc;
            if aa == 0.0 || disc <= 0.0 {
                return Vec::new();
            }
            let s = disc.sqrt();
            [(-bb - s) / aa, (-bb + s) / aa]
                .into_iter()
                .filter_map(|u| {
                    let x = p + d * u - c;
                    Geom::arc_param(a0, sweep, x.y.atan2(x.x)).map(|t| (t, u))
                })
                .collect()
        }
        Geom::Seg { p: a, q: b } => {
            let e = b - a;
            let den = e.perp(&d);
            if den == 0.0 {
                return Vec::new();
            }
            let w = p - a;
            let (t, u) = (w.perp(&d) / den, w.perp(&e) / den);
            if (0.0..=1.0).contains(&t) {
                vec![(t, u)]
            } else {
                Vec::new()
            }
        }
    }
}

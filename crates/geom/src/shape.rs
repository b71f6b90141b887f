//! Object shapes: discs, boxes and convex polygons — the scene format's `shape` field and
//! the exact geometric facts about shapes that validation needs.
//!
//! A [`Shape`] is the document form (`{"disc": {"radius": r}}`, `{"box": {"size": [w, d],
//! "angle": a}}` or `{"polygon": {"vertices": [[x, y], ...]}}`, vertices relative to the
//! object's `pos`). [`Outline::new`] validates one and gives its exact outline: a disc's
//! radius, or a [`ConvexPolygon`] (a box is the polygon of its four corners, CCW). The
//! overlap test between two outlines ([`Outline::penetration`]) is exact for every pair of
//! kinds: for two convex polygons the separating-axis depth (the least overlap over both
//! polygons' edge normals, which is the minimum translation that separates them), for a
//! disc and a polygon the disc's radius less the signed distance from its centre to the
//! polygon, for two discs the radii's sum less the centres' distance.
//!
//! Written here rather than taken from parry2d (which the simulator uses through Rapier):
//! parry works in `f32` in the build the simulator needs, and its GJK/EPA queries iterate
//! to tolerances of their own, where these are closed forms in `f64` with the tolerances of
//! [`crate::tol`].

use nalgebra::{Point2, Vector2};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// An object's shape as stored in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// A disc (the same as the object's `radius` shorthand).
    Disc {
        /// Radius, metres.
        radius: f64,
    },
    /// A rectangle centred on `pos`.
    Box {
        /// Width along the box's own x axis and depth along its y axis, metres.
        size: [f64; 2],
        /// Counter-clockwise rotation of the box's x axis from the table's, radians.
        #[serde(default)]
        angle: f64,
    },
    /// A convex polygon.
    Polygon {
        /// Vertices relative to `pos`, counter-clockwise, at least three, strictly convex.
        vertices: Vec<[f64; 2]>,
    },
}

impl Shape {
    /// The shape turned by `turn` (rad, counter-clockwise) about its centre: a box's angle
    /// plus `turn`, a polygon's vertices rotated as [`ConvexPolygon::rotated`] rotates them
    /// (the same floats); a disc unchanged.
    pub fn turned(self, turn: f64) -> Shape {
        match self {
            _ if turn == 0.0 => self,
            Shape::Disc { .. } => self,
            Shape::Box { size, angle } => Shape::Box {
                size,
                angle: angle + turn,
            },
            Shape::Polygon { vertices } => {
                let (s, c) = turn.sin_cos();
                Shape::Polygon {
                    vertices: (vertices.iter())
                        .map(|v| [c * v[0] - s * v[1], s * v[0] + c * v[1]])
                        .collect(),
                }
            }
        }
    }

    /// The shape's kind as the scene format spells it: `disc`, `box` or `polygon`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Disc { .. } => "disc",
            Shape::Box { .. } => "box",
            Shape::Polygon { .. } => "polygon",
        }
    }
}

/// Why a shape is not valid: a message naming the sub-field (after the object's field
/// path, which the caller adds).
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeFault {
    /// The sub-field, e.g. `shape.polygon.vertices[2]`.
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl ShapeFault {
    fn new(field: impl Into<String>, problem: impl Into<String>) -> ShapeFault {
        ShapeFault {
            field: field.into(),
            problem: problem.into(),
        }
    }
}

/// A validated outline, relative to the object's centre.
#[derive(Debug, Clone, PartialEq)]
pub enum Outline {
    /// A disc of this radius.
    Disc(f64),
    /// A convex polygon (a box or a polygon).
    Convex(ConvexPolygon),
}

impl Outline {
    /// The outline of `shape`, validated: finite positive sizes, finite angle; a polygon
    /// with at least three vertices, counter-clockwise, strictly convex (every turn to
    /// the left, once round), with no repeated vertex.
    ///
    /// # Errors
    /// The first fault, naming its sub-field.
    pub fn new(shape: &Shape) -> Result<Outline, ShapeFault> {
        match shape {
            Shape::Disc { radius } => {
                positive("shape.disc.radius", *radius)?;
                Ok(Outline::Disc(*radius))
            }
            Shape::Box { size, angle } => {
                positive("shape.box.size[0]", size[0])?;
                positive("shape.box.size[1]", size[1])?;
                if !angle.is_finite() {
                    return Err(ShapeFault::new(
                        "shape.box.angle",
                        format!("must be a finite number, got {angle}"),
                    ));
                }
                Ok(Outline::Convex(ConvexPolygon::rectangle(*size, *angle)))
            }
            Shape::Polygon { vertices } => ConvexPolygon::new(vertices).map(Outline::Convex),
        }
    }

    /// The radius of the smallest disc round the centre that holds the outline.
    pub fn bounding_radius(&self) -> f64 {
        match self {
            Outline::Disc(r) => *r,
            Outline::Convex(p) => p.bounding_radius(),
        }
    }

    /// How deep this outline at `a` and `other` at `b` overlap: positive, the least
    /// translation that separates them (exact); zero when they touch; negative when apart
    /// (for two discs or a disc and a polygon minus their distance; for two polygons minus
    /// the widest gap along an edge normal, which is at most their distance).
    pub fn penetration(&self, a: Point2<f64>, other: &Outline, b: Point2<f64>) -> f64 {
        match (self, other) {
            (Outline::Disc(ra), Outline::Disc(rb)) => ra + rb - (b - a).norm(),
            (Outline::Disc(r), Outline::Convex(p)) => r - p.signed_distance(b, &a),
            (Outline::Convex(p), Outline::Disc(r)) => r - p.signed_distance(a, &b),
            (Outline::Convex(p), Outline::Convex(q)) => p.penetration(a, q, b),
        }
    }

    /// The signed distance between this outline at `a` and `other` at `b`: their
    /// distance apart, minus the least separating translation when they overlap. Exact
    /// for every pair of kinds (two polygons apart are nearest at a vertex of one).
    pub fn gap(&self, a: Point2<f64>, other: &Outline, b: Point2<f64>) -> f64 {
        match (self, other) {
            (Outline::Convex(p), Outline::Convex(q)) => p.gap(a, q, b),
            _ => -self.penetration(a, other, b),
        }
    }

    /// The outline turned by `angle` about its centre (a disc is unchanged).
    pub fn rotated(&self, angle: f64) -> Outline {
        match self {
            Outline::Disc(r) => Outline::Disc(*r),
            Outline::Convex(p) => Outline::Convex(p.rotated(angle)),
        }
    }

    /// How far the outline reaches from its centre towards −x, +x, −y and +y.
    pub fn reach(&self) -> Reach {
        match self {
            Outline::Disc(r) => Reach {
                left: *r,
                right: *r,
                bottom: *r,
                top: *r,
            },
            Outline::Convex(p) => {
                let most = |f: &dyn Fn(&Vector2<f64>) -> f64| {
                    p.vertices.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
                };
                Reach {
                    left: most(&|v| -v.x),
                    right: most(&|v| v.x),
                    bottom: most(&|v| -v.y),
                    top: most(&|v| v.y),
                }
            }
        }
    }

    /// Points round the outline dilated by `r ≥ 0` (its Minkowski sum with a disc of
    /// radius `r`: the C-space outline of the gripper of radius `r`), counter-clockwise and
    /// relative to the centre, for drawing: a polygon's edges offset by `r` joined by arcs of
    /// radius `r` round its vertices, each arc in steps of at most `1/per_turn` of a turn
    /// (the polygon itself when `r = 0`); a disc as `per_turn` points on the circle of
    /// radius its radius + `r`. The points lie on the exact outline; the chords between
    /// them cut inside the arcs by at most `r (1 − cos(π/per_turn))`.
    pub fn rounded_boundary(&self, r: f64, per_turn: usize) -> Vec<Vector2<f64>> {
        let step = std::f64::consts::TAU / per_turn.max(3) as f64;
        let arc = |from: f64, turn: f64, v: Vector2<f64>, radius: f64, out: &mut Vec<_>| {
            let n = (turn / step).ceil().max(1.0) as usize;
            out.extend((0..=n).map(|k| {
                let (s, c) = (from + turn * k as f64 / n as f64).sin_cos();
                v + Vector2::new(c, s) * radius
            }));
        };
        let mut out = Vec::new();
        match self {
            Outline::Disc(rd) => out.extend((0..per_turn.max(3)).map(|k| {
                let (s, c) = (step * k as f64).sin_cos();
                Vector2::new(c, s) * (rd + r)
            })),
            Outline::Convex(p) if r <= 0.0 => out.extend_from_slice(&p.vertices),
            Outline::Convex(p) => {
                let vs = &p.vertices;
                let n = vs.len();
                // The outward normal's angle of the edge from vertex k to vertex k + 1.
                let normal = |k: usize| {
                    let e = vs[(k + 1) % n] - vs[k];
                    (-e.x).atan2(e.y)
                };
                for (k, &v) in vs.iter().enumerate() {
                    let from = normal((k + n - 1) % n);
                    let turn = (normal(k) - from).rem_euclid(std::f64::consts::TAU);
                    arc(from, turn, v, r, &mut out);
                }
            }
        }
        out
    }

    /// Signed distance from `p` to the outline centred at `c`: negative inside.
    pub fn signed_distance(&self, c: Point2<f64>, p: Point2<f64>) -> f64 {
        match self {
            Outline::Disc(r) => (p - c).norm() - r,
            Outline::Convex(poly) => poly.signed_distance(c, &p),
        }
    }

    /// The axis-aligned extent of the outline centred at `c`: (lowest, highest) corner.
    pub fn extent(&self, c: Point2<f64>) -> (Point2<f64>, Point2<f64>) {
        match self {
            Outline::Disc(r) => (c - Vector2::new(*r, *r), c + Vector2::new(*r, *r)),
            Outline::Convex(p) => {
                let (mut lo, mut hi) = (c, c);
                for v in &p.vertices {
                    let w = c + v;
                    lo = Point2::new(lo.x.min(w.x), lo.y.min(w.y));
                    hi = Point2::new(hi.x.max(w.x), hi.y.max(w.y));
                }
                (lo, hi)
            }
        }
    }
}

fn positive(field: &str, v: f64) -> Result<(), ShapeFault> {
    if !v.is_finite() {
        Err(ShapeFault::new(
            field,
            format!("must be a finite number, got {v}"),
        ))
    } else if v <= 0.0 {
        Err(ShapeFault::new(field, format!("must be > 0, got {v}")))
    } else {
        Ok(())
    }
}

/// Whether the closed polygon `vs` turns left at every vertex, by more than
/// [`crate::tol::CROSS_REL`] of its edges' lengths, once round, with no repeated vertex.
fn check_turns(vs: &[Vector2<f64>], field: &str) -> Result<(), ShapeFault> {
    let n = vs.len();
    let edge = |k: usize| vs[(k + 1) % n] - vs[k];
    if let Some(k) = (0..n).find(|&k| edge(k).norm() == 0.0) {
        return Err(ShapeFault::new(
            format!("{field}[{}]", (k + 1) % n),
            format!("repeats vertex {k}"),
        ));
    }
    let (mut turning, mut area2) = (0.0, 0.0);
    for k in 0..n {
        let (u, w) = (edge(k), edge((k + 1) % n));
        area2 += vs[k].perp(&vs[(k + 1) % n]);
        let cross = u.perp(&w);
        let at = format!("{field}[{}]", (k + 1) % n);
        if cross.abs() <= crate::tol::CROSS_REL * u.norm() * w.norm() {
            return Err(ShapeFault::new(
                at,
                "lies on the line of its neighbours (leave it out)",
            ));
        }
        if cross < 0.0 {
            return Err(if (0..n).all(|j| edge(j).perp(&edge((j + 1) % n)) < 0.0) {
                ShapeFault::new(field, "run clockwise; list them counter-clockwise")
            } else {
                ShapeFault::new(at, "turns right: the polygon is not convex")
            });
        }
        turning += cross.atan2(u.dot(&w));
    }
    // All turns left: once round (2π) is convex; twice or more is a star.
    if area2 <= 0.0 || turning > 1.5 * TAU {
        return Err(ShapeFault::new(
            field,
            "wind round more than once (a star, not a convex polygon)",
        ));
    }
    Ok(())
}

/// How far an outline reaches from its centre along each axis, m ([`Outline::reach`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// Towards −x.
    pub left: f64,
    /// Towards +x.
    pub right: f64,
    /// Towards −y.
    pub bottom: f64,
    /// Towards +y.
    pub top: f64,
}

/// A strictly convex polygon, vertices counter-clockwise relative to its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Vector2<f64>>,
}

impl ConvexPolygon {
    /// Validate `vertices` (relative to the centre) as a strictly convex counter-clockwise
    /// polygon: at least three, finite, no two consecutive equal, every turn to the left
    /// (by more than [`crate::tol::CROSS_REL`] of the edges' lengths) and once round.
    ///
    /// # Errors
    /// The first fault, naming `shape.polygon.vertices` or one vertex.
    pub fn new(vertices: &[[f64; 2]]) -> Result<ConvexPolygon, ShapeFault> {
        let field = "shape.polygon.vertices";
        if vertices.len() < 3 {
            return Err(ShapeFault::new(
                field,
                format!(
                    "has {} vertices; a polygon needs at least 3",
                    vertices.len()
                ),
            ));
        }
        for (k, v) in vertices.iter().enumerate() {
            if let Some((c, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(ShapeFault::new(
                    format!("{field}[{k}][{c}]"),
                    format!("must be a finite number, got {x}"),
                ));
            }
        }
        let vs: Vec<Vector2<f64>> = vertices.iter().map(|v| Vector2::new(v[0], v[1])).collect();
        check_turns(&vs, field)?;
        Ok(ConvexPolygon { vertices: vs })
    }

    /// The rectangle `size[0]` × `size[1]` rotated by `angle`, corners counter-clockwise
    /// from the box's own (−, −) corner.
    pub fn rectangle(size: [f64; 2], angle: f64) -> ConvexPolygon {
        let (s, c) = angle.sin_cos();
        let (hw, hd) = (0.5 * size[0], 0.5 * size[1]);
        let corner = |x: f64, y: f64| Vector2::new(c * x - s * y, s * x + c * y);
        ConvexPolygon {
            vertices: vec![
                corner(-hw, -hd),
                corner(hw, -hd),
                corner(hw, hd),
                corner(-hw, hd),
            ],
        }
    }

    /// The vertices relative to the centre, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// The radius of the smallest disc round the centre that holds the polygon.
    pub fn bounding_radius(&self) -> f64 {
        self.vertices.iter().map(|v| v.norm()).fold(0.0, f64::max)
    }

    /// The area.
    pub fn area(&self) -> f64 {
        let n = self.vertices.len();
        0.5 * (0..n)
            .map(|k| self.vertices[k].perp(&self.vertices[(k + 1) % n]))
            .sum::<f64>()
    }

    /// The edges as (start, end) relative to the centre.
    fn edges(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |k| (self.vertices[k], self.vertices[(k + 1) % n]))
    }

    /// Signed distance from `p` to the polygon centred at `c`: the distance to the
    /// boundary, negative inside.
    pub fn signed_distance(&self, c: Point2<f64>, p: &Point2<f64>) -> f64 {
        let q = p - c;
        let mut inside = true;
        let mut nearest = f64::INFINITY;
        for (a, b) in self.edges() {
            let e = b - a;
            // Left of every CCW edge is inside.
            if e.perp(&(q - a)) < 0.0 {
                inside = false;
            }
            let t = ((q - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
            nearest = nearest.min((q - (a + e * t)).norm());
        }
        if inside {
            -nearest
        } else {
            nearest
        }
    }

    /// How far the ray from the centre in unit direction `u` runs before it leaves the
    /// polygon for good: the largest `t ≥ 0` with `t·u` in it (0 when the ray misses it, as
    /// it can when a polygon's `pos` lies outside its vertices).
    pub fn exit_distance(&self, u: Vector2<f64>) -> f64 {
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for (a, b) in self.edges() {
            let e = b - a;
            // The outward normal of a counter-clockwise edge; inside is n·x ≤ n·a.
            let n = Vector2::new(e.y, -e.x);
            let (nu, na) = (n.dot(&u), n.dot(&a));
            if nu > 0.0 {
                t1 = t1.min(na / nu);
            } else if nu < 0.0 {
                t0 = t0.max(na / nu);
            } else if na < 0.0 {
                return 0.0;
            }
        }
        if t0 <= t1 {
            t1.max(0.0)
        } else {
            0.0
        }
    }

    /// The polygon turned by `angle` (counter-clockwise) about its centre.
    pub fn rotated(&self, angle: f64) -> ConvexPolygon {
        let (s, c) = angle.sin_cos();
        ConvexPolygon {
            vertices: (self.vertices.iter())
                .map(|v| Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y))
                .collect(),
        }
    }

    /// The polygon scaled by `f > 0` about its centre.
    pub fn scaled(&self, f: f64) -> ConvexPolygon {
        ConvexPolygon {
            vertices: self.vertices.iter().map(|v| v * f).collect(),
        }
    }

    /// The polygon reflected through its centre (`−P`, still counter-clockwise).
    pub fn reflected(&self) -> ConvexPolygon {
        ConvexPolygon {
            vertices: self.vertices.iter().map(|v| -v).collect(),
        }
    }

    /// The Minkowski sum `P ⊕ Q` (relative to the sum of the centres): the convex hull of
    /// every sum of a vertex of each, by Andrew's monotone chain, collinear points left out.
    /// Exact up to the rounding of the sums.
    pub fn minkowski(&self, other: &ConvexPolygon) -> ConvexPolygon {
        let mut pts: Vec<Vector2<f64>> = (self.vertices.iter())
            .flat_map(|a| other.vertices.iter().map(move |b| a + b))
            .collect();
        pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        pts.dedup();
        let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(pts.len() + 1);
        for pass in [&pts[..], &pts.iter().rev().copied().collect::<Vec<_>>()[..]] {
            let floor = hull.len();
            for &p in pass {
                while hull.len() >= floor + 2 {
                    let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                    if (b - a).perp(&(p - b)) > 0.0 {
                        break;
                    }
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        ConvexPolygon { vertices: hull }
    }

    /// The centroid (relative to the centre).
    pub fn centroid(&self) -> Vector2<f64> {
        let (mut a2, mut m) = (0.0, Vector2::zeros());
        for (a, b) in self.edges() {
            let w = a.perp(&b);
            a2 += w;
            m += (a + b) * w;
        }
        m / (3.0 * a2)
    }

    /// The mean squared distance of the polygon's area from its centroid: the polar
    /// moment of inertia over the mass of a uniform plate (`I / m`).
    pub fn mean_square_radius(&self) -> f64 {
        let g = self.centroid();
        let (mut a2, mut j) = (0.0, 0.0);
        for (a, b) in self.edges() {
            let (a, b) = (a - g, b - g);
            let w = a.perp(&b);
            a2 += w;
            j += w * (a.norm_squared() + a.dot(&b) + b.norm_squared());
        }
        j / (6.0 * a2)
    }

    /// The mean distance of the polygon's area from its centroid, `(1/A)∫|x − g| dA`, in
    /// closed form: over the triangle from the centroid to each edge, at distance `h` from
    /// the edge's line and `s` along it, `∫ρ² dρ dθ = [h³/6 · (s√(h² + s²)/h² +
    /// asinh(s/h))]` between the edge's ends. The uniform-pressure friction torque of a
    /// sliding plate spinning about its centroid is `μ m g` times this.
    pub fn mean_radius(&self) -> f64 {
        let g = self.centroid();
        let f = |h: f64, s: f64| {
            h * h * h / 6.0 * (s * (h * h + s * s).sqrt() / (h * h) + (s / h).asinh())
        };
        let total: f64 = self
            .edges()
            .map(|(a, b)| {
                let (a, b) = (a - g, b - g);
                let e = (b - a).normalize();
                let h = e.perp(&a).abs();
                if h == 0.0 {
                    return 0.0;
                }
                f(h, b.dot(&e)) - f(h, a.dot(&e))
            })
            .sum();
        total / self.area()
    }

    /// The signed distance between this polygon at `a` and `other` at `b`: their distance
    /// apart (nearest at a vertex of one of them), or minus the separating-axis depth
    /// when they overlap. Exact.
    pub fn gap(&self, a: Point2<f64>, other: &ConvexPolygon, b: Point2<f64>) -> f64 {
        let pen = self.penetration(a, other, b);
        if pen >= 0.0 {
            return -pen;
        }
        let near = |p: &ConvexPolygon, a: Point2<f64>, q: &ConvexPolygon, b| {
            (p.vertices.iter())
                .map(|v| q.signed_distance(b, &(a + v)))
                .fold(f64::INFINITY, f64::min)
        };
        near(self, a, other, b).min(near(other, b, self, a))
    }

    /// The separating-axis overlap of this polygon at `a` and `other` at `b`: the least,
    /// over both polygons' edge normals, of how far their projections overlap. Positive,
    /// it is the exact minimum translation that separates them; negative, minus the widest
    /// gap along an edge normal.
    pub fn penetration(&self, a: Point2<f64>, other: &ConvexPolygon, b: Point2<f64>) -> f64 {
        let offset = b - a;
        let along = |p: &ConvexPolygon, q: &ConvexPolygon, shift: Vector2<f64>| {
            p.edges()
                .map(|(s, e)| {
                    let n = Vector2::new(e.y - s.y, s.x - e.x).normalize(); // outward
                    let top = s.dot(&n);
                    let low = q
                        .vertices
                        .iter()
                        .map(|v| (v + shift).dot(&n))
                        .fold(f64::INFINITY, f64::min);
                    top - low
                })
                .fold(f64::INFINITY, f64::min)
        };
        along(self, other, offset).min(along(other, self, -offset))
    }
}

/// The points at `angles` (sorted here) of the ellipse of semi-axes `rx`, `ry` turned by
/// `rot`: the vertices of the tests' random convex polygons (collinear or repeated ones
/// are left for [`ConvexPolygon::new`] to refuse).
#[cfg(test)]
pub(crate) fn ellipse_vertices(mut angles: Vec<f64>, rx: f64, ry: f64, rot: f64) -> Vec<[f64; 2]> {
    angles.sort_by(f64::total_cmp);
    angles
        .iter()
        .map(|t| {
            let (x, y) = (rx * t.cos(), ry * t.sin());
            [x * rot.cos() - y * rot.sin(), x * rot.sin() + y * rot.cos()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    fn unit(rng: &mut ChaCha8Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random convex polygon: 3–6 sorted angles on an ellipse, rotated.
    fn random_polygon(rng: &mut ChaCha8Rng) -> ConvexPolygon {
        let n = 3 + (rng.next_u64() % 4) as usize;
        let (rx, ry, rot) = (
            0.01 + 0.03 * unit(rng),
            0.01 + 0.03 * unit(rng),
            TAU * unit(rng),
        );
        let angles: Vec<f64> = (0..n).map(|_| TAU * unit(rng)).collect();
        let vs = ellipse_vertices(angles, rx, ry, rot);
        ConvexPolygon::new(&vs).unwrap_or_else(|_| ConvexPolygon::rectangle([rx, ry], rot))
    }

    #[test]
    fn the_exit_distance_is_where_the_ray_leaves_the_polygon() {
        let r = ConvexPolygon::rectangle([0.04, 0.02], 0.0);
        assert!((r.exit_distance(Vector2::new(1.0, 0.0)) - 0.02).abs() < 1e-15);
        assert!((r.exit_distance(Vector2::new(0.0, -1.0)) - 0.01).abs() < 1e-15);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..300 {
            let p = random_polygon(&mut rng);
            let a = TAU * unit(&mut rng);
            let u = Vector2::new(a.cos(), a.sin());
            let t = p.exit_distance(u);
            let o = Point2::origin();
            // On the boundary there (0 only for a ray that misses it, its centre outside),
            // outside just beyond.
            let at = p.signed_distance(o, &(o + u * t));
            assert!(at.abs() < 1e-12 || (t == 0.0 && at > 0.0), "{at} at {t}");
            assert!(p.signed_distance(o, &(o + u * (t + 1e-9))) > 0.0);
        }
        // A polygon beside its `pos`: the ray away from it misses it.
        let beside = ConvexPolygon::new(&[[0.01, 0.0], [0.03, 0.0], [0.02, 0.02]]).unwrap();
        assert_eq!(beside.exit_distance(Vector2::new(-1.0, 0.0)), 0.0);
        assert!((beside.exit_distance(Vector2::new(1.0, 0.0)) - 0.03).abs() < 1e-15);
    }

    #[test]
    fn the_rounded_boundary_lies_on_the_dilated_outline() {
        let mut rng = ChaCha8Rng::seed_from_u64(27);
        let c = Point2::new(0.3, -0.2);
        for _ in 0..200 {
            let poly = random_polygon(&mut rng);
            let o = Outline::Convex(poly.clone());
            let r = 0.005 + 0.03 * unit(&mut rng);
            let pts = o.rounded_boundary(r, 48);
            for v in &pts {
                let d = o.signed_distance(c, c + v);
                assert!((d - r).abs() < 1e-12, "{d} vs {r}");
            }
            // Counter-clockwise, once round: every turn to the left.
            let n = pts.len();
            for k in 0..n {
                let (a, b, d) = (pts[k], pts[(k + 1) % n], pts[(k + 2) % n]);
                assert!((b - a).perp(&(d - b)) >= -1e-15, "a right turn at {k}");
            }
            // No arc step longer than a 48th of a turn.
            let longest = (0..n).map(|k| (pts[(k + 1) % n] - pts[k]).norm());
            let edges = (0..n).filter(|&k| (pts[(k + 1) % n] - pts[k]).norm() > r * 0.131);
            assert!(longest.fold(0.0, f64::max) > 0.0);
            assert!(edges.count() <= 6, "only the offset edges are long");
            assert_eq!(o.rounded_boundary(0.0, 48), poly.vertices());
        }
        let disc = Outline::Disc(0.02).rounded_boundary(0.01, 48);
        assert_eq!(disc.len(), 48);
        assert!(disc.iter().all(|v| (v.norm() - 0.03).abs() < 1e-15));
    }

    #[test]
    fn bad_polygons_are_refused_naming_the_vertex() {
        let f = |vs: &[[f64; 2]]| ConvexPolygon::new(vs).unwrap_err();
        assert_eq!(
            f(&[[0.0, 0.0], [1.0, 0.0]]).problem,
            "has 2 vertices; a polygon needs at least 3"
        );
        let cw = f(&[[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]);
        assert_eq!(
            (cw.field.as_str(), cw.problem.as_str()),
            (
                "shape.polygon.vertices",
                "run clockwise; list them counter-clockwise"
            )
        );
        let dent = f(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]]);
        assert_eq!(
            (dent.field.as_str(), dent.problem.as_str()),
            (
                "shape.polygon.vertices[2]",
                "turns right: the polygon is not convex"
            )
        );
        let line = f(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]]);
        assert_eq!(line.field, "shape.polygon.vertices[1]");
        let twice = f(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(twice.problem, "repeats vertex 1");
        // A pentagram: every turn left, twice round.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let t = TAU * (2 * k) as f64 / 5.0;
                [t.cos(), t.sin()]
            })
            .collect();
        assert!(f(&star).problem.contains("more than once"));
        assert!(f(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]])
            .field
            .ends_with("[1][0]"));
        let bad_box = Outline::new(&Shape::Box {
            size: [0.1, -1.0],
            angle: 0.0,
        })
        .unwrap_err();
        assert_eq!(bad_box.field, "shape.box.size[1]");
    }

    #[test]
    fn a_rectangle_is_counter_clockwise_with_its_area() {
        let r = ConvexPolygon::rectangle([0.3, 0.1], 0.7);
        assert!((r.area() - 0.03).abs() < 1e-15);
        let corners: Vec<[f64; 2]> = r.vertices().iter().map(|v| [v.x, v.y]).collect();
        assert_eq!(ConvexPolygon::new(&corners).unwrap(), r);
    }

    /// Signed distance against the distance to 4,000 points along the boundary, and the
    /// sign against a winding test.
    #[test]
    fn signed_distance_agrees_with_dense_boundary_samples() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let p = random_polygon(&mut rng);
            let c = Point2::new(unit(&mut rng), unit(&mut rng));
            let q = c + Vector2::new(0.1 * unit(&mut rng) - 0.05, 0.1 * unit(&mut rng) - 0.05);
            let samples = 4000;
            let per = samples / p.vertices().len();
            let near = p
                .edges()
                .flat_map(|(a, b)| {
                    (0..=per).map(move |k| c + a + (b - a) * (k as f64 / per as f64))
                })
                .map(|s| (s - q).norm())
                .fold(f64::INFINITY, f64::min);
            let d = p.signed_distance(c, &q);
            assert!(
                d.abs() <= near + 1e-15 && near - d.abs() < 3e-5,
                "{d} vs {near}"
            );
            let winding: f64 = p
                .edges()
                .map(|(a, b)| {
                    let (u, w) = (c + a - q, c + b - q);
                    u.perp(&w).atan2(u.dot(&w))
                })
                .sum();
            assert_eq!(d < 0.0, winding.abs() > 1.0, "inside by winding");
        }
    }

    /// The separating-axis depth against the minimum translation found by trying 7,200
    /// directions (for a direction u, the overlap is h_A(u) + h_B(−u) − (b − a)·u), and its
    /// sign against grid points lying in both.
    #[test]
    fn penetration_agrees_with_brute_force_over_directions_and_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (mut apart, mut overlapping) = (0, 0);
        for _ in 0..300 {
            let (p, q) = (random_polygon(&mut rng), random_polygon(&mut rng));
            let a = Point2::origin();
            let b = Point2::new(0.08 * unit(&mut rng) - 0.04, 0.08 * unit(&mut rng) - 0.04);
            let support = |poly: &ConvexPolygon, u: Vector2<f64>| {
                poly.vertices()
                    .iter()
                    .map(|v| v.dot(&u))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let brute = (0..7200)
                .map(|k| {
                    let t = TAU * k as f64 / 7200.0;
                    let u = Vector2::new(t.cos(), t.sin());
                    support(&p, u) + support(&q, -u) - (b - a).dot(&u)
                })
                .fold(f64::INFINITY, f64::min);
            let sat = p.penetration(a, &q, b);
            // Between two sampled directions the overlap changes by at most its slope,
            // bounded by the polygons' reach, times half the step.
            let reach = ConvexPolygon::bounding_radius;
            let sampling = (reach(&p) + reach(&q) + (b - a).norm()) * TAU / 7200.0 / 2.0;
            if sat > 0.0 {
                overlapping += 1;
                assert!(
                    sat <= brute + 1e-12 && brute - sat <= sampling,
                    "{sat} vs {brute}"
                );
            } else {
                apart += 1;
                assert!(brute <= sampling, "separated by SAT, {brute} by directions");
            }
            // Grid points in both: only where SAT says they overlap.
            let h = 0.002;
            let both = (-40..40).any(|i| {
                (-40..40).any(|j| {
                    let s = Point2::new(i as f64 * h, j as f64 * h);
                    p.signed_distance(a, &s) < 0.0 && q.signed_distance(b, &s) < 0.0
                })
            });
            if both {
                assert!(sat > 0.0);
            }
            let o = Outline::Convex(p.clone());
            assert_eq!(o.penetration(a, &Outline::Convex(q.clone()), b), sat);
        }
        assert!(
            apart > 30 && overlapping > 30,
            "{apart} apart, {overlapping} overlapping"
        );
    }

    #[test]
    fn disc_and_polygon_penetration_is_the_radius_less_the_signed_distance() {
        let sq = Outline::Convex(ConvexPolygon::rectangle([0.2, 0.2], 0.0));
        let d = Outline::Disc(0.05);
        let c = Point2::new(0.0, 0.0);
        // The disc's centre 0.08 beyond the square's right face: 0.03 apart.
        let p = Point2::new(0.18, 0.0);
        assert!((sq.penetration(c, &d, p) - (-0.03)).abs() < 1e-15);
        assert_eq!(sq.penetration(c, &d, p), d.penetration(p, &sq, c));
        // Two discs: the radii's sum less the centres' distance.
        // Beyond the corner: the corner's distance.
        let q = Point2::new(0.13, 0.14);
        let corner = (q - Point2::new(0.1, 0.1)).norm();
        assert!((d.penetration(q, &sq, c) - (0.05 - corner)).abs() < 1e-15);
        assert!((Outline::Disc(0.1).penetration(c, &d, p) - (0.15 - 0.18)).abs() < 1e-15);
    }

    #[test]
    fn the_minkowski_sum_holds_exactly_the_overlapping_offsets() {
        // x ∈ P ⊕ Q exactly when P and −Q at x overlap, and inside by as much as the
        // separating-axis depth (the least translation that separates them).
        let mut rng = ChaCha8Rng::seed_from_u64(27);
        for _ in 0..300 {
            let (p, q) = (random_polygon(&mut rng), random_polygon(&mut rng));
            let sum = p.minkowski(&q);
            let m = sum.vertices().len();
            assert!(m <= p.vertices().len() + q.vertices().len());
            assert!((0..m).all(|k| {
                let (a, b, c) = (
                    sum.vertices[k],
                    sum.vertices[(k + 1) % m],
                    sum.vertices[(k + 2) % m],
                );
                (b - a).perp(&(c - b)) > 0.0
            }));
            let o = Point2::origin();
            for _ in 0..40 {
                let x = Point2::new(0.12 * unit(&mut rng) - 0.06, 0.12 * unit(&mut rng) - 0.06);
                let pen = p.penetration(o, &q.reflected(), x);
                let sd = sum.signed_distance(o, &x);
                if pen > 0.0 {
                    assert!((sd + pen).abs() < 1e-12, "{sd} {pen}");
                } else {
                    assert!(sd >= -pen - 1e-12, "{sd} {pen}");
                }
            }
        }
    }

    #[test]
    fn turning_keeps_the_shape_and_reflecting_keeps_the_winding() {
        let r = ConvexPolygon::rectangle([0.04, 0.02], 0.0);
        let t = r.rotated(0.3);
        assert_eq!(t, ConvexPolygon::rectangle([0.04, 0.02], 0.3));
        assert!((t.area() - r.area()).abs() < 1e-15);
        assert!(r.reflected().area() > 0.0);
    }

    #[test]
    fn the_moments_of_a_plate_match_their_closed_forms() {
        let (w, d) = (0.05, 0.02);
        let r = ConvexPolygon::rectangle([w, d], 0.7);
        assert!((r.mean_square_radius() - (w * w + d * d) / 12.0).abs() < 1e-15);
        // A square of side a: a (√2 + asinh 1) / 6 on average from its centre.
        let sq = ConvexPolygon::rectangle([0.03, 0.03], 0.2);
        let want = 0.03 * (2f64.sqrt() + 1f64.asinh()) / 6.0;
        assert!(
            (sq.mean_radius() - want).abs() < 1e-15,
            "{}",
            sq.mean_radius()
        );
        // A fine regular polygon is a disc: R²/2 and 2R/3.
        let n = 2000;
        let vs: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                [0.02 * a.cos() + 0.01, 0.02 * a.sin()]
            })
            .collect();
        let disc = ConvexPolygon {
            vertices: vs.iter().map(|v| Vector2::new(v[0], v[1])).collect(),
        };
        assert!((disc.centroid() - Vector2::new(0.01, 0.0)).norm() < 1e-15);
        assert!((disc.mean_square_radius() / (0.02f64 * 0.02 / 2.0) - 1.0).abs() < 1e-5);
        assert!((disc.mean_radius() / (2.0 * 0.02 / 3.0) - 1.0).abs() < 1e-5);
        // A triangle against a midpoint-rule sum over a fine grid.
        let tri = ConvexPolygon::new(&[[-0.01, -0.01], [0.03, 0.0], [0.0, 0.02]]).unwrap();
        let g = tri.centroid();
        let (mut n_in, mut sum) = (0usize, 0.0);
        let k = 800;
        for i in 0..k {
            for j in 0..k {
                let p = Point2::new(
                    -0.01 + 0.04 * (i as f64 + 0.5) / k as f64,
                    -0.01 + 0.03 * (j as f64 + 0.5) / k as f64,
                );
                if tri.signed_distance(Point2::origin(), &p) < 0.0 {
                    n_in += 1;
                    sum += (p.coords - g).norm();
                }
            }
        }
        assert!((tri.mean_radius() / (sum / n_in as f64) - 1.0).abs() < 1e-3);
    }
}

//! The generator's boxes and convex polygons (`declutter gen --shapes`): the presets'
//! layouts with objects of the same areas as their discs.
//!
//! Each object's area is that of the disc the preset would draw (diameters 3.5–5 cm). A box
//! has an aspect ratio uniform in 1–3 and an angle uniform in `[0, π)`, drawn as a number
//! (no trigonometry in the draw; a box turned by π is the same box). A polygon is the convex
//! hull of 3–6 points in directions drawn as normalised random vectors (rejection in the
//! unit disc, as the disc layouts draw their directions) at radii uniform in 0.6–1, moved so
//! that its area centroid is the object's `pos`, scaled to the area and rounded to 10 µm;
//! hulls narrower than a disc of twice the area's radius, or not strictly convex after
//! rounding, are drawn again. `mixed` draws each object's kind (disc, box, polygon)
//! uniformly; the target is drawn like the others.
//!
//! Each new object is placed from an anchor along a random direction `u` at the distance
//! where their support functions leave the drawn gap along `u` (`h_anchor(u) + h_new(−u) +
//! gap`, which for two discs is the disc layouts' `r_a + r + gap`), then kept only when it
//! lies on the table and at least the least gap from every object along a separating axis
//! (the exact test of [`Outline::penetration`]). A layout is kept when the target is not
//! reachable ([`shaped_reachability`]).
//!
//! Portability: the draws use only `+ − × ÷ sqrt`, like the disc layouts. A box's corners
//! come from its stored angle by `sin_cos`, as in validation and everywhere else, so a seed
//! gives the same bytes on another platform unless its `sin` or `cos` differs in the last
//! bit *and* that flips a placement test within about 1e-16 m of its threshold.

use super::{
    generated_doc, object_id, pick_anchor, q, table_full, target_position, GenParams, Uniform,
    TRIES_PER_ANCHOR,
};
use crate::removed::Removed;
use crate::scene::{Object, SceneDoc};
use crate::shape::{ConvexPolygon, Outline, Shape};
use crate::shaped::{shaped_reachability, ShapeSpace};
use crate::Preset;
use nalgebra::{Point2, Vector2};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The shapes of a generated scene's objects (`declutter gen --shapes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeFamily {
    /// Discs (the paper's objects).
    #[default]
    Discs,
    /// Boxes of the discs' areas, aspect ratios 1–3, uniform angles.
    Boxes,
    /// Convex 3–6-gons of the discs' areas.
    Polygons,
    /// Each object a disc, a box or a polygon, uniformly.
    Mixed,
}

impl ShapeFamily {
    /// Every family, in the order they are documented.
    pub const ALL: [ShapeFamily; 4] = [
        ShapeFamily::Discs,
        ShapeFamily::Boxes,
        ShapeFamily::Polygons,
        ShapeFamily::Mixed,
    ];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            ShapeFamily::Discs => "discs",
            ShapeFamily::Boxes => "boxes",
            ShapeFamily::Polygons => "polygons",
            ShapeFamily::Mixed => "mixed",
        }
    }

    /// The family called `name`.
    pub fn from_name(name: &str) -> Option<ShapeFamily> {
        ShapeFamily::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether this is [`ShapeFamily::Discs`] (a scene file leaves it out).
    pub fn is_discs(&self) -> bool {
        *self == ShapeFamily::Discs
    }
}

/// One object's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Disc,
    Box,
    Polygon,
}

/// The most draws of one polygon before it falls back to a box.
const POLYGON_DRAWS: usize = 32;

/// One try at a shaped scene: grow the packing from the target, then check that the target
/// is enclosed.
pub(super) fn attempt(
    p: &GenParams,
    family: ShapeFamily,
    rng: &mut Uniform,
) -> std::result::Result<SceneDoc, String> {
    let mut packing = ShapedPacking::new(p);
    let r0 = q(rng.range(p.diameter.0, p.diameter.1) / 2.0);
    let (shape, outline) = draw(family, r0, rng);
    let reach_back = outline.extent(Point2::origin()).1.y;
    let t = match p.preset {
        Preset::Ring => target_position(p, r0, rng),
        Preset::Paper => target_position(p, reach_back, rng),
    };
    packing.add(Point2::new(t[0], t[1]), shape, outline);
    packing.grow(p, family, rng)?;
    let doc = packing.into_doc(p);
    let space = ShapeSpace::new(&doc).map_err(|e| format!("generated an invalid scene ({e})"))?;
    if shaped_reachability(&space, &Removed::NONE).is_reachable(space.target()) {
        return Err("could not enclose the target".into());
    }
    Ok(doc)
}

/// A shape of `family` with the area of a disc of radius `r`.
fn draw(family: ShapeFamily, r: f64, rng: &mut Uniform) -> (Shape, Outline) {
    let kind = match family {
        ShapeFamily::Discs => Kind::Disc,
        ShapeFamily::Boxes => Kind::Box,
        ShapeFamily::Polygons => Kind::Polygon,
        ShapeFamily::Mixed => {
            [Kind::Disc, Kind::Box, Kind::Polygon][(rng.unit() * 3.0) as usize % 3]
        }
    };
    match kind {
        Kind::Disc => (Shape::Disc { radius: r }, Outline::Disc(r)),
        Kind::Box => draw_box(r, rng),
        Kind::Polygon => draw_polygon(r, rng).unwrap_or_else(|| square(r)),
    }
}

/// A box of area `π r²`, aspect ratio uniform in 1–3, angle uniform in `[0, π)`.
fn draw_box(r: f64, rng: &mut Uniform) -> (Shape, Outline) {
    let aspect = rng.range(1.0, 3.0);
    let depth = q((PI * r * r / aspect).sqrt());
    let size = [q(aspect * depth), depth];
    let angle = (rng.range(0.0, PI) * 1e6).round() / 1e6;
    let outline = Outline::Convex(ConvexPolygon::rectangle(size, angle));
    (Shape::Box { size, angle }, outline)
}

/// The axis-aligned square of area `π r²` as a polygon: what a polygon draw that was
/// rejected [`POLYGON_DRAWS`] times in a row gives instead (none did in the tests).
fn square(r: f64) -> (Shape, Outline) {
    let h = q(0.5 * PI.sqrt() * r);
    let vertices = vec![[-h, -h], [h, -h], [h, h], [-h, h]];
    let poly = ConvexPolygon::new(&vertices).expect("a square is convex");
    (Shape::Polygon { vertices }, Outline::Convex(poly))
}

/// A convex polygon of area `π r²` (see the module docs), `None` after [`POLYGON_DRAWS`]
/// rejected draws.
fn draw_polygon(r: f64, rng: &mut Uniform) -> Option<(Shape, Outline)> {
    (0..POLYGON_DRAWS).find_map(|_| {
        let n = 3 + (rng.unit() * 4.0) as usize % 4;
        let points: Vec<Vector2<f64>> = (0..n)
            .map(|_| {
                let (ux, uy) = rng.direction();
                Vector2::new(ux, uy) * rng.range(0.6, 1.0)
            })
            .collect();
        let hull = convex_hull(points);
        let (area, centroid) = area_and_centroid(&hull)?;
        let scale = (PI * r * r / area).sqrt();
        let vertices: Vec<[f64; 2]> = hull
            .iter()
            .map(|v| {
                let w = (v - centroid) * scale;
                [q(w.x), q(w.y)]
            })
            .collect();
        let poly = ConvexPolygon::new(&vertices).ok()?;
        let outline = Outline::Convex(poly);
        (outline.bounding_radius() <= 2.0 * r).then_some((Shape::Polygon { vertices }, outline))
    })
}

/// The convex hull of `points`, counter-clockwise, collinear points left out (Andrew's
/// monotone chain, with exact comparisons of cross products).
fn convex_hull(mut points: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let turn = |o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * points.len());
    for pass in [false, true] {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass {
            Box::new(points.iter().rev())
        } else {
            Box::new(points.iter())
        };
        for &p in ordered {
            while hull.len() >= start + 2
                && turn(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The area and area centroid of a counter-clockwise polygon; `None` when degenerate.
fn area_and_centroid(vs: &[Vector2<f64>]) -> Option<(f64, Vector2<f64>)> {
    let n = vs.len();
    if n < 3 {
        return None;
    }
    let (mut a2, mut c) = (0.0, Vector2::zeros());
    for k in 0..n {
        let (p, q) = (vs[k], vs[(k + 1) % n]);
        let cross = p.perp(&q);
        a2 += cross;
        c += (p + q) * cross;
    }
    (a2 > 0.0).then(|| (0.5 * a2, c / (3.0 * a2)))
}

/// How far `outline` reaches along `u` from its centre (its support function).
fn support(outline: &Outline, u: Vector2<f64>) -> f64 {
    match outline {
        Outline::Disc(r) => *r,
        Outline::Convex(p) => p
            .vertices()
            .iter()
            .map(|v| v.dot(&u))
            .fold(f64::MIN, f64::max),
    }
}

/// The objects placed so far (the target first), bucketed in a grid of cells at least as
/// wide as two of the largest bounding discs, and the ones still used as anchors.
struct ShapedPacking {
    objects: Vec<(Point2<f64>, Shape, Outline)>,
    cells: Vec<Vec<u32>>,
    cell: f64,
    nx: usize,
    ny: usize,
    active: Vec<u32>,
}

impl ShapedPacking {
    fn new(p: &GenParams) -> ShapedPacking {
        // A box of aspect 3 reaches 1.62 r from its centre, a polygon at most 2 r.
        let cell = 2.0 * p.diameter.1 + p.gap.1;
        let (nx, ny) = (
            (p.width / cell).ceil() as usize + 1,
            (p.depth / cell).ceil() as usize + 1,
        );
        ShapedPacking {
            objects: Vec::with_capacity(p.obstacles + 1),
            cells: vec![Vec::new(); nx * ny],
            cell,
            nx,
            ny,
            active: Vec::new(),
        }
    }

    fn cell_of(&self, c: Point2<f64>) -> (usize, usize) {
        let clamp = |v: f64, n: usize| ((v.max(0.0) / self.cell) as usize).min(n - 1);
        (clamp(c.x, self.nx), clamp(c.y, self.ny))
    }

    fn add(&mut self, c: Point2<f64>, shape: Shape, outline: Outline) {
        let id = self.objects.len() as u32;
        let (x, y) = self.cell_of(c);
        self.cells[y * self.nx + x].push(id);
        self.objects.push((c, shape, outline));
        self.active.push(id);
    }

    /// Place obstacles next to random anchors until there are `p.obstacles`, as the disc
    /// layouts do.
    fn grow(
        &mut self,
        p: &GenParams,
        family: ShapeFamily,
        rng: &mut Uniform,
    ) -> std::result::Result<(), String> {
        while self.objects.len() < p.obstacles + 1 {
            let k =
                pick_anchor(&self.active, rng).ok_or_else(|| table_full(p, self.objects.len()))?;
            let a = self.active[k] as usize;
            let r = q(rng.range(p.diameter.0, p.diameter.1) / 2.0);
            let (shape, outline) = draw(family, r, rng);
            let placed = (0..TRIES_PER_ANCHOR).find_map(|_| {
                let (ux, uy) = rng.direction();
                let u = Vector2::new(ux, uy);
                let (ca, oa) = (self.objects[a].0, &self.objects[a].2);
                let dist = support(oa, u) + support(&outline, -u) + rng.range(p.gap.0, p.gap.1);
                let c = ca + u * dist;
                let c = Point2::new(q(c.x), q(c.y));
                self.fits(p, c, &outline).then_some(c)
            });
            match placed {
                Some(c) => self.add(c, shape, outline),
                None => {
                    self.active.swap_remove(k);
                }
            }
        }
        Ok(())
    }

    /// Whether `outline` at `c` lies on the table and at least the least gap from every
    /// object placed along a separating axis.
    fn fits(&self, p: &GenParams, c: Point2<f64>, outline: &Outline) -> bool {
        let (lo, hi) = outline.extent(c);
        if lo.x < 0.0 || lo.y < 0.0 || hi.x > p.width || hi.y > p.depth {
            return false;
        }
        let (cx, cy) = self.cell_of(c);
        for gy in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for gx in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                for &j in &self.cells[gy * self.nx + gx] {
                    let (cj, _, oj) = &self.objects[j as usize];
                    if -outline.penetration(c, oj, *cj) < p.gap.0 {
                        return false;
                    }
                }
            }
        }
        true
    }

    fn into_doc(self, p: &GenParams) -> SceneDoc {
        let objects = self
            .objects
            .into_iter()
            .enumerate()
            .map(|(i, (c, shape, _))| {
                let (radius, shape) = match shape {
                    Shape::Disc { radius } => (Some(radius), None),
                    other => (None, Some(other)),
                };
                Object {
                    id: object_id(i),
                    pos: [c.x, c.y],
                    radius,
                    shape,
                    target: i == 0,
                }
            })
            .collect();
        generated_doc(p, objects)
    }
}

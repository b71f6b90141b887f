//! The configuration space of a scene with boxes and convex polygons, and its exact
//! reachability (issue 27, in progress: the planners do not use it yet).
//!
//! A convex object dilated by the gripper disc is a *rounded polygon*: its Minkowski sum
//! with the disc, bounded by its edges moved out by the radius and arcs of that radius
//! round its vertices (equivalently the convex hull of the discs at its vertices). A disc
//! object dilated is a disc. [`ShapeSpace`] holds one such C-obstacle per object
//! ([`CObstacle`]) and the walls as [`crate::CSpace`] has them (the free box: the table
//! with each closed side moved in by the gripper's radius).
//!
//! [`shaped_reachability`] is the free-space reachability of [`crate::reachability`]
//! generalised from circles to *elements* — arcs and segments (`boundary.rs`): the same
//! rules (a C-obstacle is reachable when part of its boundary lies on a free component
//! that has a piece on an open side, or beyond an open side's line outside every other
//! C-obstacle and the closed sides' lines), the same symbolic linking of pieces into loops
//! and the same leftward ray joining holes to their components, and the same retry on
//! obstacles shrunk by [`crate::tol::TANGENCY_SHRINK_REL`] where rounding near a tangency
//! leaves the loops inconsistent. On disc scenes it agrees with [`crate::reachability`]
//! (tested on generated scenes); on shapes it is tested against a flood fill of the
//! rasterised C-space. It is written for clarity, not yet for the disc path's speed (the
//! holes are joined by a scan of every piece), and the disc planners keep their own path
//! until the shapes reach them.

mod boundary;
mod elements;
mod route;

use crate::cspace::{CSpace, Disc};
use crate::error::Result;
use crate::scene::{OpenSides, Scene, SceneDoc};
use crate::shape::{ConvexPolygon, Outline};
use crate::walls::{Aabb, WallSpace, Walls};
use crate::ObjIdx;
use nalgebra::{Point2, Vector2};

pub use boundary::shaped_reachability;
pub use route::shaped_route;

/// One object's C-obstacle: the object dilated by the gripper disc.
#[derive(Debug, Clone, PartialEq)]
pub enum CObstacle {
    /// A disc object dilated: a disc.
    Disc(Disc),
    /// A convex polygon centred at `c` dilated by `r`: a rounded polygon.
    Rounded {
        /// The polygon's centre (its vertices are relative to it).
        c: Point2<f64>,
        /// The polygon.
        poly: ConvexPolygon,
        /// The dilation.
        r: f64,
    },
}

impl CObstacle {
    /// The C-obstacle that `fixed` (centred at `c`) is for a point carrying `moving` at
    /// `offset` from it (translating, not turning): the points at which the two outlines
    /// would overlap, `fixed ⊕ −moving` moved by `−offset` — a disc for two discs, a
    /// rounded polygon for a disc and a polygon, and for two polygons the polygon of
    /// their Minkowski sum (dilation 0). The gripper's C-obstacle of an object is the
    /// case of a disc `moving` at no offset.
    pub fn between(
        fixed: &Outline,
        c: Point2<f64>,
        moving: &Outline,
        offset: Vector2<f64>,
    ) -> CObstacle {
        let c = c - offset;
        match (fixed, moving) {
            (Outline::Disc(a), Outline::Disc(b)) => CObstacle::Disc(Disc { c, r: a + b }),
            (Outline::Convex(p), Outline::Disc(r)) => CObstacle::Rounded {
                c,
                poly: p.clone(),
                r: *r,
            },
            (Outline::Disc(r), Outline::Convex(q)) => CObstacle::Rounded {
                c,
                poly: q.reflected(),
                r: *r,
            },
            (Outline::Convex(p), Outline::Convex(q)) => CObstacle::Rounded {
                c,
                poly: p.minkowski(&q.reflected()),
                r: 0.0,
            },
        }
    }

    /// The gripper's C-obstacle of an object with `outline` centred at `c`: the outline
    /// dilated by the gripper's radius `g` (the outline is taken, not cloned).
    pub fn of_object(c: Point2<f64>, outline: Outline, g: f64) -> CObstacle {
        match outline {
            Outline::Disc(r) => CObstacle::Disc(Disc { c, r: r + g }),
            Outline::Convex(poly) => CObstacle::Rounded { c, poly, r: g },
        }
    }

    /// Signed distance from `p` to the C-obstacle's boundary: negative inside.
    pub fn signed_distance(&self, p: &Point2<f64>) -> f64 {
        match self {
            CObstacle::Disc(d) => (p - d.c).norm() - d.r,
            CObstacle::Rounded { c, poly, r } => poly.signed_distance(*c, p) - r,
        }
    }

    /// The distance from segment `a → b` to the C-obstacle: negative when the segment
    /// enters it (then how far is not measured: the value is minus the dilation or less).
    pub fn segment_gap(&self, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
        match self {
            CObstacle::Disc(d) => d.segment_gap(a, b),
            CObstacle::Rounded { c, poly, r } => {
                let vs = poly.vertices();
                let n = vs.len();
                let d = if poly.signed_distance(*c, a) < 0.0 {
                    0.0
                } else {
                    (0..n)
                        .map(|k| {
                            let (p, q) = (c + vs[k], c + vs[(k + 1) % n]);
                            crate::segment::segment_distance(*a, *b, p, q)
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                d - r
            }
        }
    }

    /// The parameter `t` in `[0, 1]` where segment `a → b` first reaches the C-obstacle
    /// (its signed distance zero), if it does. The signed distance is convex along a line
    /// (the distance to a convex set, less a constant), so its least value on the segment
    /// is found by ternary search and the first zero before it by bisection, each to the
    /// resolution of `t` (100 halvings).
    pub fn segment_entry(&self, a: &Point2<f64>, b: &Point2<f64>) -> Option<f64> {
        let v = b - a;
        let at = |t: f64| self.signed_distance(&(a + v * t));
        if at(0.0) <= 0.0 {
            return Some(0.0);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if at(m1) <= at(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        let least = 0.5 * (lo + hi);
        if at(least) > 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (0.0, least);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if at(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    /// Whether `p` lies in the open interior.
    pub fn contains_strictly(&self, p: &Point2<f64>) -> bool {
        self.signed_distance(p) < 0.0
    }

    /// Its centre and the radius of a disc round it that holds it.
    pub fn bounding_disc(&self) -> (Point2<f64>, f64) {
        match self {
            CObstacle::Disc(d) => (d.c, d.r),
            CObstacle::Rounded { c, poly, r } => (*c, poly.bounding_radius() + r),
        }
    }

    /// The same C-obstacle with its dilation grown by `extra` (shrunk where negative).
    pub fn dilated(&self, extra: f64) -> CObstacle {
        match self {
            CObstacle::Disc(d) => CObstacle::Disc(Disc {
                c: d.c,
                r: d.r + extra,
            }),
            CObstacle::Rounded { c, poly, r } => CObstacle::Rounded {
                c: *c,
                poly: poly.clone(),
                r: r + extra,
            },
        }
    }

    /// The polygon's vertices in the plane (none for a disc).
    fn vertices(&self) -> Vec<Point2<f64>> {
        match self {
            CObstacle::Disc(_) => Vec::new(),
            CObstacle::Rounded { c, poly, .. } => poly
                .vertices()
                .iter()
                .map(|v: &Vector2<f64>| c + v)
                .collect(),
        }
    }
}

/// The C-space of a scene whose objects may be boxes and convex polygons.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeSpace {
    obstacles: Vec<CObstacle>,
    walls: WallSpace,
    target: ObjIdx,
}

impl ShapeSpace {
    /// The C-space of a scene document, validated first ([`SceneDoc::validate`]).
    ///
    /// # Errors
    /// The first rule of the scene format the document breaks.
    pub fn new(doc: &SceneDoc) -> Result<ShapeSpace> {
        let outlines = doc.validate()?;
        let g = doc.gripper.radius;
        let open: OpenSides = doc.table.open.iter().copied().collect();
        let obstacles = (doc.objects.iter().zip(outlines))
            .map(|(o, outline)| CObstacle::of_object(Point2::new(o.pos[0], o.pos[1]), outline, g))
            .collect();
        let target = doc.objects.iter().position(|o| o.target).unwrap_or(0);
        Ok(ShapeSpace {
            obstacles,
            walls: Walls::new(doc.table.width, doc.table.depth, open).space(g),
            target: ObjIdx(target as u32),
        })
    }

    /// The C-space of a built scene, not validated again: a perceived scene's objects
    /// ([`Scene::perceived`]) may touch or overlap by a contact's penetration.
    pub fn of_scene(scene: &Scene) -> ShapeSpace {
        let g = scene.gripper_radius();
        ShapeSpace {
            obstacles: (scene.indices())
                .map(|i| CObstacle::of_object(scene.centre(i), scene.outline(i), g))
                .collect(),
            walls: scene.walls().space(g),
            target: scene.target(),
        }
    }

    /// A shape space of its parts: the C-obstacles (one per object, in the scene's order,
    /// any extra ones after them), the walls' C-space and the target.
    pub fn from_parts(obstacles: Vec<CObstacle>, walls: WallSpace, target: ObjIdx) -> ShapeSpace {
        ShapeSpace {
            obstacles,
            walls,
            target,
        }
    }

    /// The C-space of discs `cs` as a shape space (its discs, walls and target).
    pub fn of_discs(cs: &CSpace) -> ShapeSpace {
        ShapeSpace {
            obstacles: cs.discs().iter().copied().map(CObstacle::Disc).collect(),
            walls: cs.walls().clone(),
            target: cs.target(),
        }
    }

    /// The C-obstacles, in the scene's object order.
    pub fn obstacles(&self) -> &[CObstacle] {
        &self.obstacles
    }

    /// Number of C-obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The target.
    pub fn target(&self) -> ObjIdx {
        self.target
    }

    /// The walls as obstacles of this space.
    pub fn walls(&self) -> &WallSpace {
        &self.walls
    }

    /// The free box for the gripper's centre.
    pub fn bounds(&self) -> Aabb {
        self.walls.bounds()
    }

    /// The open sides.
    pub fn open_sides(&self) -> OpenSides {
        self.walls.open_sides()
    }

    /// This space with every C-obstacle's dilation grown by `extra`.
    fn dilated(&self, extra: f64) -> ShapeSpace {
        ShapeSpace {
            obstacles: self.obstacles.iter().map(|o| o.dilated(extra)).collect(),
            ..self.clone()
        }
    }

    /// This space with every C-obstacle but `goal` grown by `clearance`, the walls as they
    /// are: a route in it keeps `clearance` from everything but what it goes to (the disc
    /// router's clearance rungs, [`crate::internals::clearance_ladder`]).
    pub fn grown_except(&self, clearance: f64, goal: ObjIdx) -> ShapeSpace {
        ShapeSpace {
            obstacles: self
                .obstacles
                .iter()
                .enumerate()
                .map(|(k, o)| match k == goal.index() {
                    true => o.clone(),
                    false => o.dilated(clearance),
                })
                .collect(),
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests;

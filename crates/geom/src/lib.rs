//! # declutter-geom
//!
//! The geometric foundation of declutter: the scene model and its validation, the
//! configuration space (every object dilated by the gripper radius), the Delaunay graph of
//! object centroids (the dual of their Voronoi diagram, built with `spade`), exact
//! free-space reachability, a shortest collision-free router for the gripper point, and a
//! seeded generator of dense scenes.
//!
//! All geometry is `f64` with `nalgebra` points. Lengths are metres.
//!
//! ```
//! use declutter_geom::{reachability, CSpace, Removed, Scene};
//! let scene = Scene::from_json(r#"{
//!   "name": "tiny",
//!   "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
//!   "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
//!   "objects": [ { "id": "t", "pos": [0.25, 0.25], "radius": 0.02, "target": true } ]
//! }"#).unwrap();
//! let cs = CSpace::new(&scene);
//! assert!(reachability(&cs, &Removed::NONE).is_reachable(scene.target()));
//! ```
//!
//! The root is the user's API, by the module each name comes from:
//!
//! | module | names |
//! |---|---|
//! | scene | [`Scene`], [`SceneDoc`], [`Object`], [`Table`], [`Gripper`], [`Generated`], [`Side`], [`OpenSides`], [`scene_schema_json`] |
//! | C-space | [`CSpace`], [`Disc`], [`Removed`], [`ObjIdx`] |
//! | shapes | [`Shape`], [`Outline`], [`ConvexPolygon`], [`ShapeFault`], [`ShapeSpace`], [`CObstacle`], [`shaped_reachability`], [`shaped_route`] |
//! | walls | [`Walls`], [`Aabb`] |
//! | reachability | [`reachability`], [`Reachability`], [`boundary_report`], [`BoundaryReport`] |
//! | routing | [`route_to_disc`], [`route_from`], [`Route`] |
//! | graph | [`DelaunayGraph`], [`voronoi_cells`] |
//! | generator | [`generate`], [`GenParams`], [`Preset`], [`ShapeFamily`] |
//! | digest | [`Digest`], [`Fnv1a`], [`NotADigest`] |
//! | errors, tolerances | [`Error`], [`Result`], [`tol`] |
//!
//! What only the other declutter crates use is in [`internals`]; the module map is in
//! `ARCHITECTURE.md`.
//!
//! Cargo features: none.

mod angle;
mod carry;
mod cspace;
mod csr;
mod delaunay;
mod digest;
mod error;
mod generate;
mod grid;
mod reach;
mod removed;
mod route;
mod scene;
mod segment;
mod shape;
mod shaped;
#[cfg(test)]
mod test_rng;
pub mod tol;
mod union_find;
mod voronoi;
mod walls;

pub use cspace::{CSpace, Disc};
pub use delaunay::DelaunayGraph;
pub use digest::{Digest, Fnv1a, NotADigest};
pub use error::{Error, Result};
pub use generate::{generate, GenParams, Preset, ShapeFamily};
pub use reach::{boundary_report, reachability, BoundaryReport, Reachability};
pub use removed::Removed;
pub use route::{route_from, route_to_disc, Route};
pub use scene::{
    scene_schema_json, Generated, Gripper, Object, OpenSides, Scene, SceneDoc, Side, Table,
};
pub use shape::{ConvexPolygon, Outline, Reach, Shape, ShapeFault};
pub use shaped::{shaped_reachability, shaped_route, CObstacle, ShapeSpace};
pub use voronoi::voronoi_cells;
pub use walls::{Aabb, Walls};

/// What the other declutter crates build on beyond the public API above: the pieces of
/// reachability, routing, carrying and the walls that the planners and the simulator
/// share. Public so that they can, documented so that a reader knows what they are, but
/// not part of the API this crate promises to keep (as spade's `internals`): they change
/// whenever the planners need them to.
pub mod internals {
    pub use crate::carry::{away_from, extraction, pair_discs, EXTRACT, TOUCHING};
    pub use crate::cspace::DiscIndex;
    pub use crate::generate::PAPER_SHELF;
    pub use crate::reach::{
        crop_verdict, reachability_from, reachability_with_touches, reachable_by_crops, touch_from,
        touch_straight, touched_from_outside, CropVerdict, CrossingGraph, Expansion, PairCache,
        CROPS_FROM, CROP_GROWTH,
    };
    pub use crate::route::{clearance_ladder, route_to_disc_in, route_with_clearance};
    pub use crate::segment::segment_box_distance;
    pub use crate::walls::{WallContact, WallSpace, WALL_THICKNESS};

    use crate::{CSpace, Disc, ObjIdx};

    /// A C-space from raw parts: the discs, the walls (for a point of the C-space) and the
    /// target — the carry-out's pair space and the tests' hand-made spaces.
    ///
    /// # Panics
    /// If `target` is out of range.
    pub fn cspace_from_parts(discs: Vec<Disc>, walls: WallSpace, target: ObjIdx) -> CSpace {
        CSpace::from_parts(discs, walls, target)
    }
}

/// Index of an object in its scene (and of its C-space disc), a typed `u32`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(transparent)]
pub struct ObjIdx(pub u32);

impl ObjIdx {
    /// As a `usize` for indexing.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

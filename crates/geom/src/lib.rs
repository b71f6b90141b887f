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
//! use declutter_geom::{CSpace, Scene, reachability};
//! let scene = Scene::from_json(r#"{
//!   "name": "tiny",
//!   "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
//!   "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
//!   "objects": [ { "id": "t", "pos": [0.25, 0.25], "radius": 0.02, "target": true } ]
//! }"#).unwrap();
//! let cs = CSpace::new(&scene);
//! assert!(reachability(&cs, &[]).is_reachable(scene.target()));
//! ```
//!
//! Cargo features: none.

mod carry;
mod cspace;
mod csr;
mod delaunay;
mod digest;
mod error;
mod generate;
mod grid;
mod reach;
mod route;
mod scene;
mod segment;
pub mod tol;
mod union_find;
mod voronoi;
mod walls;

pub use carry::{extraction, pair_discs, EXTRACT, TOUCHING};
pub use cspace::{CSpace, Disc, DiscIndex};
pub use delaunay::DelaunayGraph;
pub use digest::{Digest, Fnv1a, NotADigest};
pub use error::{Error, Result};
pub use generate::{generate, GenParams, Preset, PAPER_SHELF, RING_SCALED_SIDE};
pub use reach::{
    boundary_report, crop_verdict, reachability, reachable_by_crops, BoundaryReport, CrossingGraph,
    Expansion, Reachability, CROPS_FROM, CROP_GROWTH,
};
pub use reach::{reachability_with_touches, touch_from};
pub use route::{
    clearance_ladder, route_from, route_to_disc, route_to_disc_in, route_with_clearance, Route,
};
pub use scene::{scene_schema_json, Gripper, Object, Scene, SceneDoc, Side, Table};
pub use segment::{segment_box_distance, segment_distance};
pub use tol::INTERIOR_TOL;
pub use voronoi::voronoi_cells;
pub use walls::{Aabb, WallContact, WallSpace, Walls, WALL_THICKNESS};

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

//! # declutter-plan
//!
//! Rearrangement planners for retrieving a target from clutter. Every planner implements
//! [`Planner`] and returns the same [`Plan`]:
//!
//! - [`MinRearrange`] — the paper's MINREARRANGE: minimum-hop path in the Voronoi
//!   adjacency (Delaunay) graph from the target to a reachable obstacle, ties by length.
//! - [`Baseline`] — the distance-optimal straight line from `home` to the target,
//!   relocating everything it cuts.
//!
//! ```
//! use declutter_geom::Scene;
//! use declutter_plan::{Planner, PlannerKind};
//! let scene = Scene::from_json(r#"{
//!   "name": "tiny",
//!   "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
//!   "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
//!   "objects": [ { "id": "t", "pos": [0.25, 0.25], "radius": 0.02, "target": true },
//!                { "id": "o", "pos": [0.25, 0.15], "radius": 0.02 } ]
//! }"#).unwrap();
//! let plan = PlannerKind::Baseline.plan(&scene).unwrap();
//! assert_eq!(plan.relocation_ids(&scene), ["o"]);
//! ```
//!
//! Cargo features: none.

mod baseline;
mod error;
mod min_rearrange;
mod plan;

pub use baseline::Baseline;
pub use error::{Error, Result};
pub use min_rearrange::{min_hop_path, MinRearrange};
pub use plan::{path_hits, polyline_length, Check, Plan};

use declutter_geom::Scene;

/// A rearrangement planner.
pub trait Planner {
    /// The planner's name as used on the command line.
    fn name(&self) -> &'static str;

    /// Plan the retrieval of `scene`'s target.
    ///
    /// # Errors
    /// Planner specific; see each implementation.
    fn plan(&self, scene: &Scene) -> Result<Plan>;
}

/// The planners by name, for command lines and configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlannerKind {
    /// [`MinRearrange`].
    MinRearrange,
    /// [`Baseline`].
    Baseline,
}

impl PlannerKind {
    /// Every planner, in the order `--planner all` runs them.
    pub const ALL: [PlannerKind; 2] = [PlannerKind::MinRearrange, PlannerKind::Baseline];

    /// Parse a planner name.
    ///
    /// # Errors
    /// [`Error::UnknownPlanner`] for anything but `min-rearrange` or `baseline`.
    pub fn parse(name: &str) -> Result<PlannerKind> {
        match name {
            "min-rearrange" => Ok(PlannerKind::MinRearrange),
            "baseline" => Ok(PlannerKind::Baseline),
            other => Err(Error::UnknownPlanner(other.into())),
        }
    }
}

impl Planner for PlannerKind {
    fn name(&self) -> &'static str {
        match self {
            PlannerKind::MinRearrange => MinRearrange.name(),
            PlannerKind::Baseline => Baseline.name(),
        }
    }

    fn plan(&self, scene: &Scene) -> Result<Plan> {
        match self {
            PlannerKind::MinRearrange => MinRearrange.plan(scene),
            PlannerKind::Baseline => Baseline.plan(scene),
        }
    }
}

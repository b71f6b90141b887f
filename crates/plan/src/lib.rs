//! # declutter-plan
//!
//! Rearrangement planners for retrieving a target from clutter. Every planner implements
//! [`Planner`] and returns the same [`Plan`]:
//!
//! - [`MinRearrange`] — the paper's MINREARRANGE: minimum-hop path in the Voronoi
//!   adjacency (Delaunay) graph from the target to a reachable obstacle, ties by length.
//! - [`Baseline`] — the distance-optimal straight line from `home` to the target,
//!   relocating everything it cuts.
//! - [`Exact`] — a minimum-cardinality relocation set (Minimum Constraint Removal on
//!   discs), by an A\* search over removal sets bounded below by the crossing graph, with
//!   exact reachability deciding.
//! - [`Resilient`] — Nam et al. 2020: minimum-hop paths in the swept-disc graph of all
//!   object pairs, relocating the first object and replanning.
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
//! Cargo features:
//! - `clap`: derive `clap::ValueEnum` for [`PlannerKind`] (the `declutter` CLI enables it).

mod baseline;
mod error;
mod exact;
mod greedy;
mod min_rearrange;
mod motion;
mod plan;
mod predict;
mod repair;
mod replay;
mod resilient;
mod shaped;

pub use baseline::Baseline;
pub use error::{Error, Result};
pub use exact::{minimum_sets, Exact, MAX_CANDIDATES, MAX_SETS, MAX_WORK, MORE_CANDIDATE_SETS};
pub use min_rearrange::{min_hop_path, MinRearrange, PARALLEL_FROM};
pub use motion::{Motion, Stage};
pub use plan::{path_hits, Check, NamedPlan, Plan, PlanOptions, Repair, DEFAULT_CLEARANCE};
pub use predict::{NamedPrediction, PredictedCollision};
pub use resilient::{Resilient, SweptRadius, MAX_RELAXATIONS, SWEEP_COST};
pub use shaped::{check_shapes, plan_shapes, SHAPED_EXACT_SETS};

use declutter_geom::Scene;

/// A rearrangement planner.
pub trait Planner {
    /// Which planner this is.
    fn kind(&self) -> PlannerKind;

    /// Plan the retrieval of `scene`'s target with the default [`PlanOptions`].
    ///
    /// # Errors
    /// Planner specific; see each implementation.
    fn plan(&self, scene: &Scene) -> Result<Plan> {
        self.plan_with(scene, &PlanOptions::default())
    }

    /// Plan the retrieval of `scene`'s target with `opts`.
    ///
    /// # Errors
    /// Planner specific; see each implementation.
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan>;
}

/// The planners by name, for command lines and configuration: serialized (and, with the
/// `clap` feature, parsed by clap) as `min-rearrange`, `baseline`, `exact`, `resilient`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// [`MinRearrange`].
    MinRearrange,
    /// [`Baseline`].
    Baseline,
    /// [`Exact`].
    Exact,
    /// [`Resilient`].
    Resilient,
}

impl PlannerKind {
    /// Every planner, in the order `--planner all` runs them.
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::MinRearrange,
        PlannerKind::Baseline,
        PlannerKind::Exact,
        PlannerKind::Resilient,
    ];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::MinRearrange => "min-rearrange",
            PlannerKind::Baseline => "baseline",
            PlannerKind::Exact => "exact",
            PlannerKind::Resilient => "resilient",
        }
    }
}

impl std::fmt::Display for PlannerKind {
    /// The name, honouring width and alignment (`{:<14}`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for PlannerKind {
    type Err = Error;

    /// Parse a planner name.
    ///
    /// # Errors
    /// [`Error::UnknownPlanner`] for a name not in [`PlannerKind::ALL`].
    fn from_str(name: &str) -> Result<PlannerKind> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownPlanner(name.into()))
    }
}

impl Planner for PlannerKind {
    fn kind(&self) -> PlannerKind {
        *self
    }

    /// Plan with this planner; a scene with boxes or polygons ([`Scene::has_shapes`]) is
    /// planned by [`plan_shapes`].
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        if scene.has_shapes() {
            return plan_shapes(scene.doc(), *self, opts);
        }
        match self {
            PlannerKind::MinRearrange => MinRearrange::default().plan_with(scene, opts),
            PlannerKind::Baseline => Baseline.plan_with(scene, opts),
            PlannerKind::Exact => Exact.plan_with(scene, opts),
            PlannerKind::Resilient => Resilient::default().plan_with(scene, opts),
        }
    }
}

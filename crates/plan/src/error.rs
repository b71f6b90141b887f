//! The one error type of `declutter-plan`.

/// Why a planner could not produce a plan.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The planner name is not known.
    #[error("unknown planner '{0}' (expected min-rearrange, baseline, exact, resilient or all)")]
    UnknownPlanner(String),
    /// No obstacle can be touched from an open side and the target cannot either.
    #[error("no obstacle is reachable from an open side, so nothing can be relocated first")]
    NoFrontier,
    /// Even with every other object gone the gripper cannot touch the target: the walls
    /// leave it no room (a pocket narrower than the gripper). A finding about the scene,
    /// not bad input.
    #[error("no relocation can free target '{0}': even with every other object removed the walls leave the gripper no way to it")]
    Unfreeable(String),
    /// The router found no collision-free path to an object the plan must reach.
    #[error("no collision-free path from home to object '{0}'")]
    Unroutable(String),
    /// The baseline's straight segment from home to the target crosses a wall.
    #[error("the straight segment from home to the target crosses the {0} wall")]
    CrossesWall(String),
    /// The scene document breaks a rule of the scene format.
    #[error("{0}")]
    Scene(declutter_geom::Error),
    /// A planner type that plans discs was given a scene with boxes or polygons.
    #[error("this planner type plans discs; plan a scene with boxes or polygons through PlannerKind or plan_shapes")]
    ShapedScene,
    /// A planner's search exceeded its budget (the scene is too large for it).
    #[error("gave up after {steps} search steps, past its budget for a scene of this size; use min-rearrange or baseline here")]
    SearchLimit {
        /// The planner.
        planner: &'static str,
        /// Steps taken (removal sets for exact, edge relaxations for resilient).
        steps: usize,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

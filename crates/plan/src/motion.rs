//! The one model of what the executor moves, shared by the simulator (which executes it)
//! and the planners' predictions (which foresee it): the [`Motion`] mode and the [`Stage`]s
//! an execution passes through.
//!
//! For each relocation in the plan's order, then the target, the executor (in
//! `declutter-sim`) approaches the object ([`Stage::Approach`]; the target's whole fetch is
//! [`Stage::FinalFetch`]), grasps it, carries it out and releases it in the bin
//! ([`Stage::CarryOut`], with the way home). In [`Motion::Paper`] the approach follows the
//! plan's polyline and the carry-out goes back along it; in [`Motion::Routed`] every move is
//! planned in the state the gripper finds, and the carry-out first backs the pair away from
//! what it touches (`declutter_geom::internals::extraction`, the same 5 mm the prediction
//! assumes) and then takes a shortest path for the gripper-and-object pair
//! (`declutter_geom::internals::pair_discs`: the pair's C-space, rigid or towed). The
//! prediction ([`crate::Plan::predict`]) models exactly these moves, with the
//! approximations its module states.

use serde::Serialize;

/// How the gripper moves between grasps: what the simulator executes and what a plan's
/// prediction ([`Plan::predict`](crate::Plan::predict)) models, one definition for both.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// The plan's polyline, as in the paper's experiment: approach each object along it,
    /// correct with straight moves if the object was pushed, carry out along the reversed
    /// approach.
    Paper,
    /// Every move planned in the current perceived state: the approach from `home` (with
    /// the earlier relocations gone and pushed objects where they are) with `clearance`
    /// from every kept object, re-routed if the object moved, stopping on contact; the
    /// carry-out as an exact shortest path for the gripper-and-object pair (rigid, or towed
    /// where it must turn) keeping `clearance` to the bin, after a short extraction away
    /// from the objects they touch.
    #[default]
    Routed,
}

impl Motion {
    /// The name used on the command line and in files (`paper`, `routed`).
    pub fn name(self) -> &'static str {
        match self {
            Motion::Paper => "paper",
            Motion::Routed => "routed",
        }
    }
}

impl std::fmt::Display for Motion {
    /// The name, honouring width and alignment.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Where a move happens, for predictions and for the breakdown of collisions: on the way in
/// to an obstacle (and while grasping it), while carrying an obstacle out (and releasing
/// it, and returning home), or while fetching the target (its approach, grasp and
/// carry-out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Approaching or grasping an obstacle to relocate.
    Approach,
    /// Carrying an obstacle out, releasing it, going home.
    CarryOut,
    /// Fetching the target.
    FinalFetch,
}

impl Stage {
    /// The name used in JSON and logs.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Approach => "approach",
            Stage::CarryOut => "carry_out",
            Stage::FinalFetch => "final_fetch",
        }
    }
}

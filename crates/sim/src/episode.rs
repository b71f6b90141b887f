//! What an episode produces: events, metrics and a determinism digest.

use crate::config::Motion;
use crate::failure::Failure;
use crate::penetration::Penetrations;
use declutter_geom::{Digest, ObjIdx, Scene};
use declutter_plan::{PlannerKind, Stage};
use serde::Serialize;

/// Collisions per [`Stage`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct StageCounts {
    /// On the way in to obstacles.
    pub approach: usize,
    /// Carrying obstacles out.
    pub carry_out: usize,
    /// Fetching the target.
    pub final_fetch: usize,
}

impl StageCounts {
    /// The counter of `stage`.
    pub fn get_mut(&mut self, stage: Stage) -> &mut usize {
        match stage {
            Stage::Approach => &mut self.approach,
            Stage::CarryOut => &mut self.carry_out,
            Stage::FinalFetch => &mut self.final_fetch,
        }
    }
}

/// The episode so far, as the executor keeps it: what every observer is handed with each
/// event (the state just after it); its counts are what [`Metrics`] reports at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// A: obstacles released into the bin (the target not counted).
    pub relocated: usize,
    /// B: collisions that moved an object (see [`EventKind::Collision`]).
    pub collisions: usize,
    /// B split by where the contact began.
    pub by_stage: StageCounts,
    /// The stage a contact beginning now is counted in: `approach` on the way to an
    /// obstacle, `carry_out` from its grasp until the next approach (the way back home
    /// included), `final_fetch` from the start of the target's approach.
    pub stage: Stage,
    /// The object being fetched or carried; `None` before the first approach and while
    /// returning home.
    pub object: Option<ObjIdx>,
}

impl Default for Progress {
    fn default() -> Progress {
        Progress {
            relocated: 0,
            collisions: 0,
            by_stage: StageCounts::default(),
            stage: Stage::Approach,
            object: None,
        }
    }
}

impl Progress {
    /// A + B.
    pub fn a_plus_b(&self) -> usize {
        self.relocated + self.collisions
    }
}

/// Something that happened during an episode. Objects are scene indices; [`Episode::named`]
/// gives the form with ids that `run --json` prints.
#[derive(Debug, Clone, PartialEq)]
pub enum EventKind {
    /// The gripper grasped an object.
    Grasp {
        /// The object.
        object: ObjIdx,
    },
    /// An object was released into the bin.
    Release {
        /// The object.
        object: ObjIdx,
    },
    /// A held object was put down on the table, not in the bin (only in an episode whose
    /// gripper is driven by commands, [`crate::Retrieval::control`]).
    PutDown {
        /// The object.
        object: ObjIdx,
    },
    /// A contact episode between the gripper (or the object it carries) and another object
    /// displaced that object by more than the collision threshold.
    Collision {
        /// The object.
        object: ObjIdx,
        /// Displacement between the contact's start and end, metres; `None` when the
        /// contact pushed the object off the table.
        displacement: Option<f64>,
        /// What the gripper was doing when the contact began.
        stage: Stage,
    },
    /// The gripper (`held: None`) or the object it holds began touching a wall (not a
    /// collision: B counts moved objects).
    WallContact {
        /// The held object, or `None` for the gripper itself.
        held: Option<ObjIdx>,
        /// The wall.
        side: declutter_geom::Side,
    },
    /// An object was pushed off the table.
    PushedOff {
        /// The object.
        object: ObjIdx,
    },
    /// The planner ran again on the perceived state after a relocation.
    Replan {
        /// Whether its relocations differ from the ones still pending.
        changed: bool,
        /// Relocations pending now.
        remaining: usize,
    },
    /// The target is in the bin.
    Success,
    /// The episode failed.
    Failure {
        /// Why.
        failure: Failure,
    },
}

/// A timestamped event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
}

/// The measurements of one episode (Table II's columns and more).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// The planner whose plan was executed; `None` for an episode driven object by object
    /// ([`crate::Retrieval`]: the driver chose, not a planner). Left out of the JSON then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerKind>,
    /// A: obstacles relocated (the target not counted).
    pub relocated: usize,
    /// B: collisions that moved an object (see [`EventKind::Collision`]).
    pub collisions: usize,
    /// A + B.
    pub a_plus_b: usize,
    /// B split by where the contact began.
    pub collisions_by_stage: StageCounts,
    /// How the gripper moved.
    pub motion: Motion,
    /// Smallest clearance (m) a routed move kept from the kept objects (`None` in paper
    /// motion; negative when no carry-out route kept the carried object clear: the shortfall).
    pub min_clearance: Option<f64>,
    /// Routed moves for which no path existed, executed along the plan's path instead.
    pub unrouted_moves: usize,
    /// Corrective moves to an object that moved while the gripper came for it (closed-loop
    /// re-routes in routed motion, straight corrections in paper motion).
    pub reapproaches: usize,
    /// Times the planner ran again on the perceived state (`replan`).
    pub replans: usize,
    /// Replans whose relocations differed from the pending ones.
    pub plan_changes: usize,
    /// Distinct objects moved by at least one collision.
    pub disturbed: usize,
    /// Objects pushed off the table.
    pub pushed_off: usize,
    /// Simulated time until success or failure, s.
    pub task_time: f64,
    /// Distance travelled by the gripper, m.
    pub travel: f64,
    /// Whether the target reached the bin.
    pub success: bool,
    /// Why the episode failed, if it did (serialized as its one-line text).
    pub failure: Option<Failure>,
    /// Physics steps taken.
    pub steps: u64,
    /// The deepest penetration into a wall and overlap of two bodies over the episode
    /// (checked against `declutter_geom::tol`'s tolerances; not in the digest).
    pub penetration: Penetrations,
    /// FNV-1a digest of the final state (every pose's bits) and the metrics.
    pub digest: Digest,
}

/// Everything an episode produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The metrics.
    pub metrics: Metrics,
    /// The event log, in time order.
    pub events: Vec<Event>,
}

impl Episode {
    /// The episode with object ids resolved in `scene`, for JSON: `{metrics, events}` with
    /// each event `{t, kind, id, ...}`.
    pub fn named<'a>(&'a self, scene: &'a Scene) -> NamedEpisode<'a> {
        NamedEpisode {
            metrics: &self.metrics,
            events: self
                .events
                .iter()
                .map(|e| NamedEvent::new(e, scene))
                .collect(),
        }
    }
}

/// [`Episode`] with ids instead of indices (see [`Episode::named`]).
#[derive(Debug, Serialize)]
pub struct NamedEpisode<'a> {
    metrics: &'a Metrics,
    events: Vec<NamedEvent<'a>>,
}

#[derive(Debug, Serialize)]
struct NamedEvent<'a> {
    t: f64,
    #[serde(flatten)]
    kind: NamedKind<'a>,
}

#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum NamedKind<'a> {
    Grasp {
        id: &'a str,
    },
    Release {
        id: &'a str,
    },
    PutDown {
        id: &'a str,
    },
    Collision {
        id: &'a str,
        displacement: Option<f64>,
        stage: Stage,
    },
    WallContact {
        id: &'a str,
        side: declutter_geom::Side,
    },
    PushedOff {
        id: &'a str,
    },
    Replan {
        changed: bool,
        remaining: usize,
    },
    Success,
    Failure {
        reason: &'a Failure,
    },
}

impl<'a> NamedEvent<'a> {
    fn new(e: &'a Event, scene: &'a Scene) -> Self {
        let kind = match &e.kind {
            EventKind::Grasp { object } => NamedKind::Grasp {
                id: scene.id(*object),
            },
            EventKind::Release { object } => NamedKind::Release {
                id: scene.id(*object),
            },
            EventKind::PutDown { object } => NamedKind::PutDown {
                id: scene.id(*object),
            },
            EventKind::Collision {
                object,
                displacement,
                stage,
            } => NamedKind::Collision {
                id: scene.id(*object),
                displacement: *displacement,
                stage: *stage,
            },
            EventKind::WallContact { held, side } => NamedKind::WallContact {
                id: held.map_or("gripper", |h| scene.id(h)),
                side: *side,
            },
            EventKind::PushedOff { object } => NamedKind::PushedOff {
                id: scene.id(*object),
            },
            EventKind::Replan { changed, remaining } => NamedKind::Replan {
                changed: *changed,
                remaining: *remaining,
            },
            EventKind::Success => NamedKind::Success,
            EventKind::Failure { failure } => NamedKind::Failure { reason: failure },
        };
        NamedEvent { t: e.t, kind }
    }
}

//! What an episode produces: events, metrics and a determinism digest.

use serde::Serialize;

/// Something that happened during an episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventKind {
    /// The gripper grasped an object.
    Grasp {
        /// Object id.
        id: String,
    },
    /// An object was released into the bin.
    Release {
        /// Object id.
        id: String,
    },
    /// A contact episode between the gripper (or the object it carries) and another object
    /// displaced that object by more than the collision threshold.
    Collision {
        /// Object id.
        id: String,
        /// Displacement between the contact's start and end, metres.
        displacement: f64,
    },
    /// An object was pushed off the table.
    PushedOff {
        /// Object id.
        id: String,
    },
    /// The target is in the bin.
    Success,
    /// The episode failed.
    Failure {
        /// Why.
        reason: String,
    },
}

/// A timestamped event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Simulated time, s.
    pub t: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// The measurements of one episode (Table II's columns and more).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// The planner whose plan was executed.
    pub planner: String,
    /// A: obstacles relocated (the target not counted).
    pub relocated: usize,
    /// B: collisions that moved an object (see [`EventKind::Collision`]).
    pub collisions: usize,
    /// A + B.
    pub a_plus_b: usize,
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
    /// Why the episode failed, if it did.
    pub failure: Option<String>,
    /// Physics steps taken.
    pub steps: u64,
    /// FNV-1a digest of the final state (every pose's bits) and the metrics, as hex.
    pub digest: String,
}

/// Everything an episode produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Episode {
    /// The metrics.
    pub metrics: Metrics,
    /// The event log, in time order.
    pub events: Vec<Event>,
}

/// 64-bit FNV-1a.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Feed bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Feed a u64 (little endian).
    pub fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    /// Feed an f64's bit pattern.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    /// The digest.
    pub fn finish(self) -> u64 {
        self.0
    }
}

//! # declutter-record
//!
//! MCAP recordings of declutter episodes, replayable in Foxglove or Lichtblick with no
//! extension: the messages are Foxglove well-known schemas (protobuf) from the official
//! `foxglove` crate, written with the `mcap` crate (zstd chunks, summary, indexes, CRCs).
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/table` | `foxglove.SceneUpdate` | the table top, the walls on its closed sides, the bin, `home` and a colour legend, once at t = 0 |
//! | `/tf` | `foxglove.FrameTransforms` | the `table` frame (origin at the table's bottom-left corner) in `view_centre` (the centre of the [`view::View`]), once at t = 0 |
//! | `/scene` | `foxglove.SceneUpdate` | every object lying on the table (flat cylinders coloured by role, optional C-space rings), whole in every message, sent when any of them changed (at most 30 Hz of simulated time) |
//! | `/gripper` | `foxglove.SceneUpdate` | the gripper and the object it holds, whole in every message, sent when they moved (at most 30 Hz) |
//! | `/plan` | `foxglove.SceneUpdate` | the planned path; for min-rearrange also the Delaunay graph and P* |
//! | `/events` | `foxglove.Log` | grasp, release, collision (id, displacement), success or failure |
//! | `/metrics` | JSON with a JSON Schema (`declutter.Metrics`) | running A, B, A+B and time, for the Plot panel (at every event, before and after, and every 2 s) |
//! | `/progress` | JSON with a JSON Schema (`declutter.Progress`) | the episode so far in every message: A, B by stage, stage, object, held, the latest 20 events ([`ProgressMessage`]) |
//!
//! Every entity topic is whole in each message (it deletes everything and draws its whole
//! part of the world), so after a seek — when a viewer shows per topic only the last message
//! at or before that time — the scene is complete; the last `/scene` and `/gripper` messages
//! are at the episode's end, after the final release, and again [`FINAL_HOLD`] later (the
//! final state held). [`layout`] builds the viewer layout.
//!
//! `log_time` is simulated time, so the same inputs give byte-identical files. A
//! [`Recorder`] is a [`declutter_sim::Observer`]; the simulator never knows it is recorded.
//!
//! The simulating thread only reads the world and tells what changed each frame
//! (`SceneTracker`); one writer thread per recording draws the frames into kept entities
//! (`SceneDrawer`, which keeps each entity's encoding until it changes), and does the MCAP
//! framing and zstd compression, taking the messages in production order, so the bytes do
//! not depend on scheduling.
//!
//! Cargo features: none.

mod digest;
mod error;
pub mod layout;
mod messages;
mod metrics;
mod progress;
mod recorder;
#[cfg(test)]
mod schema_shape;
mod summary;
pub mod view;

pub use digest::{
    verify, BodyDifference, BodyPose, Departure, StateDigest, Verdict, DIGEST_EVERY, DIGEST_FORMAT,
};
pub use error::{Error, Result};
pub use metrics::MetricsMessage;
pub use progress::{ByStage, EventLine, ProgressMessage, RECENT_EVENTS};
pub use recorder::{RecordOptions, Recorder, Topic, FINAL_HOLD};
pub use summary::{
    read_messages, summarize, summarize_bytes, RecordedMessage, RecordingSummary, TopicSummary,
    MAX_CHUNK_BYTES,
};

//! # declutter-record
//!
//! MCAP recordings of declutter episodes, replayable in Foxglove or Lichtblick with no
//! extension: the messages are Foxglove well-known schemas (protobuf) from the official
//! `foxglove` crate, written with the `mcap` crate (zstd chunks, summary, indexes, CRCs).
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/scene` | `foxglove.SceneUpdate` | table, walls, objects (flat cylinders coloured by role), gripper, optional C-space rings, at 30 Hz of simulated time: a full keyframe every 2 s, otherwise only what changed |
//! | `/plan` | `foxglove.SceneUpdate` | the planned path; for min-rearrange also the Delaunay graph and P* |
//! | `/events` | `foxglove.Log` | grasp, release, collision (id, displacement), success or failure |
//! | `/metrics` | JSON with a JSON Schema (`declutter.Metrics`) | running A, B, A+B and time, for the Plot panel (at every event, before and after, and with every keyframe) |
//!
//! `log_time` is simulated time, so the same inputs give byte-identical files. A
//! [`Recorder`] is a [`declutter_sim::Observer`]; the simulator never knows it is recorded.
//!
//! The simulating thread only finds what changed each frame (`SceneTracker`); one writer
//! thread per recording draws the frames into kept entities (`SceneDrawer`), encodes them,
//! and does the MCAP framing and zstd compression, taking the messages in production order,
//! so the bytes do not depend on scheduling.
//!
//! Cargo features: none.

mod atomic;
mod error;
mod messages;
mod recorder;
mod summary;

pub use atomic::{write_atomic, AtomicFile};
pub use error::{Error, Result};
pub use recorder::{
    plan_json, RecordOptions, Recorder, Topic, METRICS_SCHEMA, TOPIC_EVENTS, TOPIC_METRICS,
    TOPIC_PLAN, TOPIC_SCENE,
};
pub use summary::{summarize, summarize_bytes, RecordingSummary, TopicSummary};

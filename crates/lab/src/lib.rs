//! # declutter-lab
//!
//! Experiments at scale: a [`Spec`] names a sweep (preset, obstacles, seeds, planners,
//! simulation config, shard); [`run`] generates each seed's scene, runs every planner on it
//! in the simulator in parallel (rayon), and streams one [`Row`] per episode to
//! `episodes.csv` and `episodes.jsonl` in a fixed order, so the files are the same bytes for
//! any number of jobs; a killed run restarted with the same arguments resumes. [`merge`]
//! combines shards; [`Summary`] is the Table II-style summary with 95 % intervals;
//! [`arena`] writes experiments as OMPL benchmark logs and Planner Arena databases.
//!
//! Cargo features: none.

pub mod arena;
mod error;
mod merge;
mod row;
mod stats;
mod summary;
mod sweep;
pub mod timing;

pub use error::{Error, Result};
pub use merge::{merge, Merged};
pub use row::{PlanTime, Row, RowFailure};
pub use stats::{Accumulator, Estimate, CONFIDENCE};
pub use summary::{
    Paired, PlannerSummary, Summary, SummaryBuilder, PAIRED_BIN_PERCENT, PAPER_TABLE_IIA,
    PAPER_TABLE_IIB,
};
pub use sweep::{read_rows, rows, run, FailureRecordings, Outcome, Progress, RunFiles, Spec};

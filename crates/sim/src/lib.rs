//! # declutter-sim
//!
//! A Rapier 2D tabletop in which a kinematic gripper disc executes declutter plans, with
//! collisions and task time measured as in the paper's Table II.
//!
//! - [`SimConfig`]: every parameter, with documented defaults (JSON/TOML overrides).
//! - [`TableWorld`]: dynamic discs, walls, the gripper, Coulomb table friction.
//! - [`run_episode`]: execute a [`declutter_plan::Plan`] and return an [`Episode`]
//!   (metrics, events, a determinism digest).
//! - [`Retrieval`]: the same episode driven one relocation at a time, each object chosen by
//!   the caller (the Python Gymnasium environment's step).
//!
//! Rapier is built with `enhanced-determinism`, and the simulator is single-threaded, so
//! the same scene, plan and config give bit-identical episodes on every run and platform.
//! It does no file I/O. All conversions between declutter's f64 geometry and Rapier's f32
//! glam types live in one module.
//!
//! Cargo features: none.

mod coast;
mod config;
mod convert;
mod episode;
mod error;
mod executor;
mod failure;
mod legs;
mod motion;
mod moves;
mod penetration;
mod push;
mod retrieval;
mod shaped_moves;
mod world;

pub use config::{Motion, SimConfig, TimeLimit};
pub use declutter_plan::Stage;
pub use episode::{Episode, Event, EventKind, Metrics, NamedEpisode, Progress, StageCounts};
pub use error::{Error, Result};
pub use executor::{run_episode, Control, Grip, NoObserver, Observer};
pub use failure::{Failure, FailureKind, Phase};
pub use legs::BIN_SIZE;
pub use penetration::{Depth, Penetrations};
pub use retrieval::{Cycle, Retrieval};
pub use world::TableWorld;

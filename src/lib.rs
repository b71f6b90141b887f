//! # declutter
//!
//! Plan how a robot retrieves a target object from dense 2D clutter by relocating as few
//! obstacles as possible. This facade re-exports the workspace crates:
//!
//! - [`geom`] (`declutter-geom`): scene model, C-space, Delaunay graph, exact reachability,
//!   router, scene generator.
//! - [`plan`] (`declutter-plan`): the planners and their common [`plan::Plan`].
//! - [`sim`] (`declutter-sim`): the Rapier tabletop that executes plans.
//! - [`record`] (`declutter-record`): MCAP recordings for Foxglove.
//! - [`lab`] (`declutter-lab`): experiment sweeps, rows, statistics, the Table II summary,
//!   the planner-time sweep.
//! - [`viz`] (`declutter-viz`): SVG figures (Fig. 2, the planner-time plot, histograms).
//! - [`files`] (`declutter-files`): output files written whole or not at all.
//!
//! The `declutter` binary is the command-line front end (see the README); how the crates
//! fit together is in `ARCHITECTURE.md`.

pub use declutter_files as files;
pub use declutter_geom as geom;
pub use declutter_lab as lab;
pub use declutter_plan as plan;
pub use declutter_record as record;
pub use declutter_sim as sim;
pub use declutter_viz as viz;

//! # declutter-viz
//!
//! Figures as SVG, drawn with the `svg` crate: the paper's Fig. 2 for any scene and planner
//! ([`scene_figure`]: table, walls and open sides, objects and their C-space discs, the
//! Voronoi diagram clipped to the table, the Delaunay graph, the frontier, the plan's path,
//! relocations and predicted collisions, a legend and a scale bar, in metres), the
//! planner-time sweep against the paper's Table I ([`planner_time_plot`], Fig. 3) and an
//! experiment's histograms ([`experiment_plots`]).
//!
//! Every figure is a pure function of its inputs and prints numbers rounded to fixed
//! precision, so the same inputs give the same bytes. The crate does no file I/O.

mod axes;
mod charts;
mod input;
mod scene_figure;
mod style;

pub use charts::{experiment_plots, planner_time_plot};
pub use input::{Interval, PlannerHistograms, Reference, TimePoint};
pub use scene_figure::{scene_figure, Panel};

/// The document as text, with a trailing newline.
pub fn to_text(doc: &svg::Document) -> String {
    let mut s = doc.to_string();
    s.push('\n');
    s
}

//! What the charts draw, as small values of this crate's own: the CLI converts the lab's
//! timings and summaries into them, so the figure crate needs neither the lab nor what the
//! lab pulls in (the simulator, Rapier, the MCAP writer).

use declutter_plan::PlannerKind;
use std::collections::BTreeMap;

/// One planner's planning times at one size: a point with whiskers of
/// [`planner_time_plot`](crate::planner_time_plot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimePoint {
    /// The planner.
    pub planner: PlannerKind,
    /// Obstacles.
    pub n: usize,
    /// Median planning time, s.
    pub median: f64,
    /// Smallest planning time, s.
    pub min: f64,
    /// Largest planning time, s.
    pub max: f64,
}

/// A reference series drawn beside the measured ones (the paper's Table I): `(N, seconds)`
/// points and the legend's label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<'a> {
    /// The legend's label.
    pub label: &'a str,
    /// `(N, seconds)`, in the order they are joined.
    pub points: &'a [(usize, f64)],
}

/// One planner's distributions over an experiment: a row of
/// [`experiment_plots`](crate::experiment_plots).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerHistograms {
    /// The planner.
    pub planner: PlannerKind,
    /// Episodes by A (relocations).
    pub a_counts: BTreeMap<usize, usize>,
    /// Episodes by B (collisions).
    pub b_counts: BTreeMap<usize, usize>,
    /// Paired task-time differences against the baseline: bin `k` counts differences in
    /// `[k, k + 1) · bin_percent` %; empty without a paired baseline.
    pub task_time_percent_bins: BTreeMap<i64, usize>,
    /// Width of those bins, percent.
    pub bin_percent: f64,
    /// A's mean and 95 % interval.
    pub a: Interval,
    /// B's.
    pub b: Interval,
    /// A + B's.
    pub a_plus_b: Interval,
    /// Task time's, s.
    pub task_time: Interval,
}

/// A mean with the ends of its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The mean.
    pub mean: f64,
    /// The interval's lower end.
    pub lo: f64,
    /// Its upper end.
    pub hi: f64,
}

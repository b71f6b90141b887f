//! The lab's timings and summaries as the figure crate's inputs (`declutter-viz` does not
//! depend on the lab): the one place the two meet.

use declutter_lab::timing::{Timing, PAPER_TABLE_I};
use declutter_lab::{Summary, PAIRED_BIN_PERCENT};
use declutter_viz::{Interval, PlannerHistograms, Reference, TimePoint};

/// Each timed planner and size as a point with whiskers (sizes never timed left out).
pub fn time_points(timings: &[Timing]) -> Vec<TimePoint> {
    timings
        .iter()
        .filter(|t| !t.seconds.is_empty())
        .map(|t| {
            let (median, min, max) = t.median_min_max();
            TimePoint {
                planner: t.planner,
                n: t.n,
                median,
                min,
                max,
            }
        })
        .collect()
}

/// The paper's Table I, the dashed reference of the planner-time plot.
pub fn paper_table_i() -> Reference<'static> {
    Reference {
        label: "paper, Table I (MATLAB, mean)",
        points: &PAPER_TABLE_I,
    }
}

/// A mean and its 95 % interval, as the chart draws it.
fn interval(e: &declutter_lab::Estimate) -> Interval {
    Interval {
        mean: e.mean,
        lo: e.lo,
        hi: e.hi,
    }
}

/// Each planner's histograms and means, in the summary's order.
pub fn histograms(summary: &Summary) -> Vec<PlannerHistograms> {
    summary
        .planners
        .iter()
        .map(|p| PlannerHistograms {
            planner: p.planner,
            a_counts: p.a_counts.clone(),
            b_counts: p.b_counts.clone(),
            task_time_percent_bins: p.task_time_percent_bins.clone(),
            bin_percent: PAIRED_BIN_PERCENT,
            a: interval(&p.a),
            b: interval(&p.b),
            a_plus_b: interval(&p.a_plus_b),
            task_time: interval(&p.task_time),
        })
        .collect()
}

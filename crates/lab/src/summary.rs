//! A Table II-style summary of a sweep's rows: per planner the mean, standard deviation and
//! 95 % interval of A, B, A+B and task time, the success rate and the failure kinds; each
//! planner's paired difference against the baseline on the same seeds; the paper's Table IIb
//! beside it.

use crate::row::{Row, RowFailure};
use crate::stats::{Accumulator, Estimate};
use declutter_plan::PlannerKind;
use serde::Serialize;
use std::collections::BTreeMap;

/// One planner's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannerSummary {
    /// The planner.
    pub planner: PlannerKind,
    /// Episodes.
    pub episodes: usize,
    /// A.
    pub a: Estimate,
    /// B.
    pub b: Estimate,
    /// A + B.
    pub a_plus_b: Estimate,
    /// Task time, s.
    pub task_time: Estimate,
    /// Share of episodes that succeeded.
    pub success_rate: f64,
    /// Failures by kind.
    pub failures: BTreeMap<RowFailure, usize>,
    /// Episodes by A (how many relocations), for the distribution beside the paper's
    /// Table IIa.
    pub a_counts: BTreeMap<usize, usize>,
    /// Episodes by B (how many collisions).
    pub b_counts: BTreeMap<usize, usize>,
    /// The paired task-time differences against the baseline (`vs_baseline`'s), binned:
    /// bin `k` counts differences in `[k, k + 1) · PAIRED_BIN_PERCENT` %.
    pub task_time_percent_bins: BTreeMap<i64, usize>,
    /// Paired against the baseline on the same seeds (absent for the baseline itself or
    /// without one): task time difference in % of the baseline's, and A+B difference.
    pub vs_baseline: Option<Paired>,
    /// The deepest penetration of anything into a wall over the episodes, mm, with its
    /// seed and what (`body/wall:side@t`); `None` without walls.
    pub max_wall: Option<Extreme>,
    /// The deepest overlap of two bodies over the episodes, mm, with its seed and what.
    pub max_overlap: Option<Extreme>,
}

/// The largest of a per-episode measurement over a sweep, and where it was.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Extreme {
    /// The value (mm).
    pub mm: f64,
    /// The seed of the episode.
    pub seed: u64,
    /// The bodies and time, as the row gives them.
    pub what: String,
}

impl Extreme {
    /// Keep the larger of `cur` and the row's `(mm, what)`.
    fn fold(cur: &mut Option<Extreme>, mm: Option<f64>, seed: u64, what: &str) {
        if let Some(mm) = mm {
            if cur.as_ref().is_none_or(|e| mm > e.mm) {
                *cur = Some(Extreme {
                    mm,
                    seed,
                    what: what.to_string(),
                });
            }
        }
    }
}

/// Paired differences against the baseline, seed by seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// `100 · (t − t_baseline) / t_baseline`, %.
    pub task_time_percent: Estimate,
    /// `(A+B) − (A+B)_baseline`.
    pub a_plus_b: Estimate,
}

/// The whole summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Per planner, in the order they first appear in the rows.
    pub planners: Vec<PlannerSummary>,
}

/// Width of the bins of [`PlannerSummary::task_time_percent_bins`], percent.
pub const PAIRED_BIN_PERCENT: f64 = 5.0;

/// The paper's Table IIa relocation counts, as it reports them.
pub const PAPER_TABLE_IIA: &str =
    "the baseline relocates 3 to 6 obstacles (mean 4.4, sd 0.97), the proposed method 1 to 2 (mean 1.9)";

/// The paper's Table IIb (N = 9): planner, A, B, A+B, task time (s).
pub const PAPER_TABLE_IIB: [(&str, f64, f64, f64, f64); 2] = [
    ("proposed (min-rearrange)", 1.9, 0.6, 2.5, 87.0),
    ("baseline", 4.4, 0.3, 4.7, 142.7),
];

impl Summary {
    /// The summary of `rows` (seed-major, as a sweep writes them).
    pub fn of(rows: &[Row]) -> Summary {
        let mut b = SummaryBuilder::default();
        for r in rows {
            b.push(r.clone());
        }
        b.finish()
    }

    /// As a Markdown table (with the paper's beside), for `summary.md` and the terminal.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| planner | episodes | A | B | A+B | task time (s) | success | vs baseline: time | vs baseline: A+B |\n|---|---|---|---|---|---|---|---|---|\n",
        );
        let ci = |e: &Estimate, digits: usize| {
            format!(
                "{:.d$} ± {:.d$} [{:.d$}, {:.d$}]",
                e.mean,
                e.sd,
                e.lo,
                e.hi,
                d = digits
            )
        };
        for p in &self.planners {
            let (dt, dab) = match &p.vs_baseline {
                Some(v) => (
                    format!(
                        "{:+.1} % [{:+.1}, {:+.1}]",
                        v.task_time_percent.mean, v.task_time_percent.lo, v.task_time_percent.hi
                    ),
                    format!(
                        "{:+.2} [{:+.2}, {:+.2}]",
                        v.a_plus_b.mean, v.a_plus_b.lo, v.a_plus_b.hi
                    ),
                ),
                None => ("–".into(), "–".into()),
            };
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {:.1} % | {dt} | {dab} |\n",
                p.planner,
                p.episodes,
                ci(&p.a, 2),
                ci(&p.b, 2),
                ci(&p.a_plus_b, 2),
                ci(&p.task_time, 1),
                100.0 * p.success_rate
            );
        }
        for (name, a, b, ab, t) in PAPER_TABLE_IIB {
            s +=
                &format!("| paper Table IIb, {name} | 10 | {a} | {b} | {ab} | {t} | – | – | – |\n");
        }
        s += "\nmean ± sd [95 % interval of the mean]; differences are paired by seed.\n";
        s += "\nRelocations (A) per episode, share of episodes:\n\n| planner |";
        let most = self
            .planners
            .iter()
            .filter_map(|p| p.a_counts.keys().max().copied())
            .max()
            .unwrap_or(0);
        for a in 0..=most {
            s += &format!(" A = {a} |");
        }
        s += "\n|---|";
        s += &"---|".repeat(most + 1);
        s += "\n";
        for p in &self.planners {
            s += &format!("| {} |", p.planner);
            for a in 0..=most {
                let n = p.a_counts.get(&a).copied().unwrap_or(0);
                s += &format!(" {:.1} % |", 100.0 * n as f64 / p.episodes as f64);
            }
            s += "\n";
        }
        s += &format!("\nThe paper's Table IIa (10 scenes, N = 9): {PAPER_TABLE_IIA}.\n");
        s += &self.physics_markdown();
        s
    }

    /// The physics maxima per planner against the named tolerances.
    fn physics_markdown(&self) -> String {
        use declutter_geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
        let cell = |e: &Option<Extreme>| match e {
            Some(e) => format!("{:.3} (seed {}, {})", e.mm, e.seed, e.what),
            None => "–".into(),
        };
        let mut s = format!(
            "\nPhysics, deepest over the episodes (mm; tolerances {} into a wall, {} between bodies):\n\n| planner | into a wall | bodies overlapping |\n|---|---|---|\n",
            WALL_PENETRATION_TOL * 1e3,
            BODY_OVERLAP_TOL * 1e3
        );
        for p in &self.planners {
            s += &format!(
                "| {} | {} | {} |\n",
                p.planner,
                cell(&p.max_wall),
                cell(&p.max_overlap)
            );
        }
        s
    }
}

/// Builds a [`Summary`] from rows streamed seed by seed (each seed's rows together), keeping
/// only running sums and the current seed's rows.
#[derive(Debug, Default)]
pub struct SummaryBuilder {
    planners: Vec<Acc>,
    seed_rows: Vec<Row>,
}

/// One planner's running sums.
#[derive(Debug)]
struct Acc {
    planner: PlannerKind,
    a: Accumulator,
    b: Accumulator,
    a_plus_b: Accumulator,
    task_time: Accumulator,
    successes: usize,
    failures: BTreeMap<RowFailure, usize>,
    a_counts: BTreeMap<usize, usize>,
    b_counts: BTreeMap<usize, usize>,
    vs_time_bins: BTreeMap<i64, usize>,
    vs_time: Accumulator,
    vs_a_plus_b: Accumulator,
    max_wall: Option<Extreme>,
    max_overlap: Option<Extreme>,
}

impl SummaryBuilder {
    /// Add the next row.
    pub fn push(&mut self, row: Row) {
        if self.seed_rows.first().is_some_and(|r| r.seed != row.seed) {
            self.flush_seed();
        }
        self.seed_rows.push(row);
    }

    fn flush_seed(&mut self) {
        let rows = std::mem::take(&mut self.seed_rows);
        // Paired differences only between episodes that ran.
        let baseline = rows
            .iter()
            .find(|r| r.planner == PlannerKind::Baseline && r.planned())
            .cloned();
        for r in rows {
            let k = match self.planners.iter().position(|p| p.planner == r.planner) {
                Some(k) => k,
                None => {
                    self.planners.push(Acc::new(r.planner));
                    self.planners.len() - 1
                }
            };
            let acc = &mut self.planners[k];
            acc.a.push(r.a as f64);
            *acc.a_counts.entry(r.a).or_insert(0) += 1;
            acc.b.push(r.b as f64);
            *acc.b_counts.entry(r.b).or_insert(0) += 1;
            acc.a_plus_b.push(r.a_plus_b as f64);
            acc.task_time.push(r.task_time);
            Extreme::fold(&mut acc.max_wall, r.wall_mm, r.seed, &r.wall_what);
            Extreme::fold(&mut acc.max_overlap, r.overlap_mm, r.seed, &r.overlap_what);
            match (r.success, r.failure_kind) {
                (true, _) => acc.successes += 1,
                (false, Some(kind)) => *acc.failures.entry(kind).or_insert(0) += 1,
                // A failed row always names its kind (Row::new, Row::no_plan).
                (false, None) => {}
            }
            if let Some(b) = baseline
                .as_ref()
                .filter(|_| r.planner != PlannerKind::Baseline && r.planned())
            {
                let percent = 100.0 * (r.task_time - b.task_time) / b.task_time;
                acc.vs_time.push(percent);
                let bin = (percent / PAIRED_BIN_PERCENT).floor() as i64;
                *acc.vs_time_bins.entry(bin).or_insert(0) += 1;
                acc.vs_a_plus_b.push(r.a_plus_b as f64 - b.a_plus_b as f64);
            }
        }
    }

    /// The summary of every row pushed.
    pub fn finish(mut self) -> Summary {
        self.flush_seed();
        Summary {
            planners: self.planners.into_iter().map(Acc::summary).collect(),
        }
    }
}

impl Acc {
    fn new(planner: PlannerKind) -> Acc {
        Acc {
            planner,
            a: Accumulator::default(),
            b: Accumulator::default(),
            a_plus_b: Accumulator::default(),
            task_time: Accumulator::default(),
            successes: 0,
            failures: BTreeMap::new(),
            a_counts: BTreeMap::new(),
            b_counts: BTreeMap::new(),
            vs_time_bins: BTreeMap::new(),
            vs_time: Accumulator::default(),
            vs_a_plus_b: Accumulator::default(),
            max_wall: None,
            max_overlap: None,
        }
    }

    fn summary(self) -> PlannerSummary {
        let est = |a: &Accumulator| a.estimate().expect("a planner has rows");
        let episodes = est(&self.a).n;
        let vs_baseline = self.vs_time.estimate().map(|t| Paired {
            task_time_percent: t,
            a_plus_b: est(&self.vs_a_plus_b),
        });
        PlannerSummary {
            episodes,
            a: est(&self.a),
            b: est(&self.b),
            a_plus_b: est(&self.a_plus_b),
            task_time: est(&self.task_time),
            success_rate: self.successes as f64 / episodes as f64,
            failures: self.failures,
            a_counts: self.a_counts,
            b_counts: self.b_counts,
            task_time_percent_bins: self.vs_time_bins,
            vs_baseline,
            max_wall: self.max_wall,
            max_overlap: self.max_overlap,
            planner: self.planner,
        }
    }
}

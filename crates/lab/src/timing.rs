//! The planner-time sweep (the paper's Table I and Fig. 3): every planner timed on
//! generated dense scenes of growing size, one scene per repetition.
//!
//! Wall time is measured here and nowhere else in the lab; its rows are the one output of
//! declutter that is not reproducible bytes (the scenes and the plans are). The criterion
//! benches in `benches/planner.rs` remain the reference for single numbers.

use crate::error::{Error, Result};
use declutter_geom::{generate, GenParams, Scene};
use declutter_plan::{Motion, Planner, PlannerKind};
use serde::Serialize;
use std::time::Instant;

/// The paper's Table I: Algorithm 1's mean running time (s) in MATLAB R2017b on an Intel
/// Core i5 2.7 GHz, 20 instances per N.
pub const PAPER_TABLE_I: [(usize, f64); 10] = [
    (10, 0.016),
    (20, 0.025),
    (30, 0.0409),
    (40, 0.0611),
    (50, 0.0768),
    (60, 0.1023),
    (70, 0.1325),
    (80, 0.1686),
    (90, 0.2050),
    (100, 0.2471),
];

/// The default sizes of `declutter sweep-planner`.
pub const DEFAULT_SIZES: [usize; 13] = [
    10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 1_000, 10_000, 100_000,
];

/// The largest N a planner is timed at by default: the exact search grows exponentially
/// with the optimum (seconds at N = 100 dense), the resilient planner quadratically per
/// replan; the others run to 10⁵.
pub fn size_limit(k: PlannerKind) -> usize {
    match k {
        PlannerKind::Exact => 100,
        PlannerKind::Resilient => 300,
        PlannerKind::MinRearrange | PlannerKind::Baseline => usize::MAX,
    }
}

/// One planner at one size: the plan times of its repetitions, seconds, in seed order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// The planner.
    pub planner: PlannerKind,
    /// Obstacles.
    pub n: usize,
    /// One planning time per repetition (scene seed 0, 1, …): the plan alone.
    pub seconds: Vec<f64>,
    /// Per repetition, whether the plan was repaired ([`declutter_plan::Repair::changed`]).
    pub repaired: Vec<bool>,
    /// Per repetition, the time of the plan with its analyses (the routed prediction and
    /// the feasibility replay, as `declutter plan` prints them), when [`Series::WithAnalyses`]
    /// asked for it; empty otherwise.
    pub with_analyses: Vec<f64>,
}

/// What [`time_planners`] times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Planning alone.
    Plan,
    /// Planning alone, and as a second series the plan with its analyses.
    WithAnalyses,
}

impl Timing {
    /// The median, smallest and largest planning time.
    pub fn median_min_max(&self) -> (f64, f64, f64) {
        median_min_max(&self.seconds)
    }

    /// How many repetitions needed a repair.
    pub fn repairs(&self) -> usize {
        self.repaired.iter().filter(|&&r| r).count()
    }
}

/// The median, smallest and largest of `seconds` (not empty).
pub fn median_min_max(seconds: &[f64]) -> (f64, f64, f64) {
    let mut s = seconds.to_vec();
    s.sort_by(f64::total_cmp);
    let k = s.len();
    let median = if k % 2 == 1 {
        s[k / 2]
    } else {
        (s[k / 2 - 1] + s[k / 2]) / 2.0
    };
    (median, s[0], s[k - 1])
}

/// Time every planner of `planners` on `reps` scenes ([`GenParams::ring_scaled`], seeds
/// `0..reps`) of each size in `sizes` up to its [`size_limit`], calling `progress` after
/// each size. Each planner plans every scene once untimed first (warming caches and the
/// allocator), then timed.
///
/// # Errors
/// [`Error::Spec`] for no sizes, a zero size or no repetitions; [`Error::Episode`] if a scene
/// cannot be generated or planned.
pub fn time_planners(
    sizes: &[usize],
    reps: usize,
    planners: &[PlannerKind],
    series: Series,
    progress: &dyn Fn(usize),
) -> Result<Vec<Timing>> {
    if sizes.is_empty() || sizes.contains(&0) {
        return Err(Error::Spec(
            "--sizes must list at least one size, each at least 1".into(),
        ));
    }
    if reps == 0 {
        return Err(Error::Spec("--reps must be at least 1".into()));
    }
    let mut out = Vec::with_capacity(sizes.len() * planners.len());
    for &n in sizes {
        let mut rows: Vec<Timing> = planners
            .iter()
            .filter(|&&k| n <= size_limit(k))
            .map(|&planner| Timing {
                planner,
                n,
                seconds: Vec::with_capacity(reps),
                repaired: Vec::with_capacity(reps),
                with_analyses: Vec::new(),
            })
            .collect();
        for seed in 0..reps as u64 {
            let scene = scene(seed, n)?;
            for row in &mut rows {
                let (secs, repaired) = time_one(row.planner, &scene, seed)?;
                row.seconds.push(secs);
                row.repaired.push(repaired);
                if series == Series::WithAnalyses {
                    row.with_analyses
                        .push(time_with_analyses(row.planner, &scene, seed)?);
                }
            }
        }
        out.extend(rows);
        progress(n);
    }
    Ok(out)
}

fn scene(seed: u64, n: usize) -> Result<Scene> {
    let why = |e: declutter_geom::Error| Error::Episode {
        seed,
        why: e.to_string(),
    };
    Scene::new(generate(&GenParams::ring_scaled(seed, n)).map_err(why)?).map_err(why)
}

/// One untimed plan, then one timed: its time and whether it was repaired.
fn time_one(k: PlannerKind, scene: &Scene, seed: u64) -> Result<(f64, bool)> {
    std::hint::black_box(k.plan(scene).map_err(|e| plan_failed(k, seed, e))?);
    let t = Instant::now();
    let plan = std::hint::black_box(k.plan(scene).map_err(|e| plan_failed(k, seed, e))?);
    Ok((t.elapsed().as_secs_f64(), plan.repair.changed()))
}

/// The time of one plan with the analyses `declutter plan` prints (routed prediction,
/// feasibility replay).
fn time_with_analyses(k: PlannerKind, scene: &Scene, seed: u64) -> Result<f64> {
    let t = Instant::now();
    let plan = k.plan(scene).map_err(|e| plan_failed(k, seed, e))?;
    std::hint::black_box(plan.predict(scene, Motion::Routed));
    std::hint::black_box(plan.check(scene));
    Ok(t.elapsed().as_secs_f64())
}

fn plan_failed(k: PlannerKind, seed: u64, e: declutter_plan::Error) -> Error {
    Error::Episode {
        seed,
        why: format!("{}: {e}", k.name()),
    }
}

/// The timings as CSV: `planner,n,rep,seconds,repaired,with_analyses_seconds` (the last
/// empty unless timed), one line per plan.
pub fn timings_csv(t: &[Timing]) -> String {
    let mut s = String::from("planner,n,rep,seconds,repaired,with_analyses_seconds\n");
    for row in t {
        for (rep, secs) in row.seconds.iter().enumerate() {
            let repaired = row.repaired.get(rep).copied().unwrap_or(false);
            let with = row
                .with_analyses
                .get(rep)
                .map_or(String::new(), |w| format!("{w:e}"));
            s += &format!(
                "{},{},{rep},{secs:e},{repaired},{with}\n",
                row.planner.name(),
                row.n
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_whiskers_and_csv() {
        let t = Timing {
            planner: PlannerKind::Baseline,
            n: 10,
            seconds: vec![3.0, 1.0, 2.0, 10.0],
            repaired: vec![false, true, false, false],
            with_analyses: Vec::new(),
        };
        assert_eq!(t.repairs(), 1);
        assert_eq!(t.median_min_max(), (2.5, 1.0, 10.0));
        let csv = timings_csv(&[t]);
        assert_eq!(csv.lines().count(), 5);
        assert!(csv.contains("baseline,10,3,1e1,false,\n"), "{csv}");
        assert!(csv.contains("baseline,10,1,1e0,true,\n"), "{csv}");
    }

    #[test]
    fn every_planner_is_timed_on_every_size_and_bad_sizes_are_refused() {
        let t = time_planners(
            &[10, 30],
            3,
            &PlannerKind::ALL,
            Series::WithAnalyses,
            &|_| {},
        )
        .unwrap();
        assert_eq!(t.len(), 2 * PlannerKind::ALL.len());
        let big = time_planners(&[200], 1, &PlannerKind::ALL, Series::Plan, &|_| {}).unwrap();
        assert!(big.iter().all(|t| t.planner != PlannerKind::Exact));
        assert_eq!(big.len(), PlannerKind::ALL.len() - 1);
        assert!(t.iter().all(|r| r.seconds.len() == 3
            && r.with_analyses.len() == 3
            && r.seconds.iter().all(|s| *s > 0.0)));
        assert!(big.iter().all(|r| r.with_analyses.is_empty()));
        for bad in [&[][..], &[0, 10]] {
            assert!(matches!(
                time_planners(bad, 3, &PlannerKind::ALL, Series::Plan, &|_| {}),
                Err(Error::Spec(_))
            ));
        }
        assert!(time_planners(&[10], 0, &PlannerKind::ALL, Series::Plan, &|_| {}).is_err());
    }
}

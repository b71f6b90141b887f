//! `experiment()`: a sweep over seeds in memory, with the CLI's rows, on the Rust thread
//! pool.

use crate::errors::{config, planner, value_error};
use crate::scene::{preset, shapes};
use declutter_lab::Spec;
use pyo3::prelude::*;

/// Every planner of `planners` on every seed in `[seed_start, seed_end)` of the preset's
/// scenes with `obstacles` obstacles, on `jobs` threads (0: one per core): the rows of the
/// CLI's `episodes.jsonl`, one JSON object per line, in the files' order (seed, then the
/// planners as given) — the same bytes for any number of jobs. The pool is made for the
/// call and gone after it, so no Rust thread outlives it (fork-safe).
#[pyfunction]
#[pyo3(signature = (preset_name, obstacles, seed_start, seed_end, planners, config = None, jobs = 0, time_plans = false, shapes_name = "discs"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn experiment(
    py: Python<'_>,
    preset_name: &str,
    obstacles: usize,
    seed_start: u64,
    seed_end: u64,
    planners: Vec<String>,
    config: Option<&str>,
    jobs: usize,
    time_plans: bool,
    shapes_name: &str,
) -> PyResult<Vec<String>> {
    let kinds = planners
        .iter()
        .map(|p| planner(p))
        .collect::<PyResult<Vec<_>>>()?;
    let spec = Spec {
        preset: preset(preset_name)?,
        shapes: shapes(shapes_name)?,
        obstacles,
        seed_start,
        seed_end,
        planners: kinds,
        config: self::config(config)?,
        shard: None,
        time_plans,
    };
    let jobs = if jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        jobs
    };
    let rows = py
        .detach(|| declutter_lab::rows(&spec, jobs))
        .map_err(value_error)?;
    Ok(rows.iter().map(|r| r.json_line()).collect())
}

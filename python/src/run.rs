//! `run()`: plan a scene and simulate the plan, optionally recording it to MCAP.

use crate::errors::{config, motion, planner, runtime_error, value_error};
use crate::scene::PyScene;
use declutter_plan::{PlanOptions, Planner};
use declutter_record::{RecordOptions, Recorder};
use declutter_sim::{run_episode, Episode, NoObserver, SimConfig};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// Plan `scene` with `planner` and run the plan in the simulator with `motion`
/// (`routed`, `paper`), replanning after each relocation with `replan`; `config` is a JSON
/// override of the simulation config (any subset of its fields). With `mcap`, the episode
/// is recorded to that file (written whole or not at all). Returns the episode as the
/// CLI's `run --json` prints it, `{metrics, events}`, and the planning time in µs.
#[pyfunction]
#[pyo3(signature = (scene, planner = "min-rearrange", motion = "routed", replan = false, config = None, mcap = None))]
pub(crate) fn run(
    py: Python<'_>,
    scene: &PyScene,
    planner: &str,
    motion: &str,
    replan: bool,
    config: Option<&str>,
    mcap: Option<PathBuf>,
) -> PyResult<(String, f64)> {
    let kind = self::planner(planner)?;
    let cfg = SimConfig {
        motion: self::motion(motion)?,
        replan,
        ..self::config(config)?
    };
    let s = &*scene.scene;
    py.detach(|| {
        let t0 = Instant::now();
        let opts = PlanOptions {
            clearance: cfg.clearance,
        };
        let plan = kind.plan_with(s, &opts).map_err(value_error)?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        let episode: Episode = match &mcap {
            None => run_episode(s, &plan, &cfg, &mut NoObserver),
            Some(path) => {
                let opts = RecordOptions {
                    seed: s.generated().map(|g| g.seed),
                    ..RecordOptions::default()
                };
                let mut rec =
                    Recorder::create(path, s, &plan, &cfg, opts).map_err(runtime_error)?;
                let ep = run_episode(s, &plan, &cfg, &mut rec);
                rec.finish(&ep)
                    .map_err(|e| runtime_error(format!("cannot write {}: {e}", path.display())))?;
                ep
            }
        };
        let json = serde_json::to_string(&episode.named(s)).map_err(runtime_error)?;
        Ok((json, us))
    })
}

/// The simulation config with the overrides of `config` (JSON, any subset of its fields)
/// applied, every field, as JSON; `ValueError` naming a bad field.
#[pyfunction]
#[pyo3(signature = (config = None))]
pub(crate) fn sim_config(config: Option<&str>) -> PyResult<String> {
    serde_json::to_string(&self::config(config)?).map_err(runtime_error)
}

//! `TaskCore`: the driven episode (`declutter_sim::Retrieval`) the task-level Gymnasium
//! environment steps, with what its observation needs — poses, what the gripper can reach
//! now — and its picture.

use crate::errors::{config, runtime_error};
use crate::raster::{draw, Frame};
use crate::scene::PyScene;
use declutter_geom::{reachability, CSpace, ObjIdx, Removed};
use declutter_sim::{Cycle, Retrieval};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::sync::Mutex;

/// One driven episode. Not thread-safe to step from two threads at once (a lock makes
/// that an orderly wait, not a race).
#[pyclass(module = "declutter._declutter", frozen)]
pub struct TaskCore {
    scene: PyScene,
    /// Where relocated objects go.
    bin: nalgebra::Point2<f64>,
    /// `None` once finished.
    task: Mutex<Option<Retrieval>>,
}

impl TaskCore {
    fn with<T>(&self, f: impl FnOnce(&mut Retrieval) -> T) -> PyResult<T> {
        let mut guard = self.task.lock().map_err(runtime_error)?;
        let task = guard
            .as_mut()
            .ok_or_else(|| runtime_error("the episode was finished"))?;
        Ok(f(task))
    }
}

#[pymethods]
impl TaskCore {
    /// A fresh episode on `scene` with the simulation config overridden by `config` (JSON).
    #[new]
    #[pyo3(signature = (scene, config = None))]
    fn new(scene: PyScene, config: Option<&str>) -> PyResult<TaskCore> {
        let cfg = self::config(config)?;
        let bin = cfg.bin_position(&scene.scene);
        let task = Retrieval::new((*scene.scene).clone(), cfg);
        Ok(TaskCore {
            scene,
            bin,
            task: Mutex::new(Some(task)),
        })
    }

    /// One relocation cycle of the object at `index` (the target: fetch it). Returns
    /// `("relocated" | "retrieved" | "failed", failure kind, failure message)`; `None`
    /// when the object is not on the table (nothing moved).
    fn retrieve(
        &self,
        py: Python<'_>,
        index: usize,
    ) -> PyResult<Option<(&'static str, Option<String>, Option<String>)>> {
        let mut guard = self.task.lock().map_err(runtime_error)?;
        let task = guard
            .as_mut()
            .ok_or_else(|| runtime_error("the episode was finished"))?;
        let cycle = py.detach(|| task.retrieve(ObjIdx(index as u32)));
        Ok(match cycle {
            Err(declutter_sim::Error::NotOnTable { .. }) => None,
            Err(e) => return Err(runtime_error(e)),
            Ok(Cycle::Relocated) => Some(("relocated", None, None)),
            Ok(Cycle::Retrieved) => Some(("retrieved", None, None)),
            Ok(Cycle::Failed(f)) => Some((
                "failed",
                Some(f.kind().name().to_string()),
                Some(f.to_string()),
            )),
        })
    }

    /// `(time s, time limit s, relocated A, collisions B, over)`.
    fn status(&self) -> PyResult<(f64, f64, usize, usize, bool)> {
        self.with(|t| {
            let p = t.progress();
            (
                t.time(),
                t.time_limit(),
                p.relocated,
                p.collisions,
                t.is_over(),
            )
        })
    }

    /// Per object in scene order: its centre now (`None` once off the table) and whether
    /// the gripper can reach it now from home (exact reachability in the perceived state:
    /// relocated and pushed-off objects gone, pushed ones where they are).
    fn objects(&self, py: Python<'_>) -> PyResult<Vec<(Option<(f64, f64)>, bool)>> {
        let n = self.scene.scene.len();
        self.with(|t| {
            py.detach(|| {
                let world = t.world();
                let mut out: Vec<(Option<(f64, f64)>, bool)> = (0..n)
                    .map(|k| (world.position(ObjIdx(k as u32)).map(|c| (c.x, c.y)), false))
                    .collect();
                if let Some((perceived, original)) = t.perceived() {
                    let reach = reachability(&CSpace::new(&perceived), &Removed::NONE);
                    for (j, &o) in original.iter().enumerate() {
                        out[o.index()].1 = reach.is_reachable(ObjIdx(j as u32));
                    }
                }
                out
            })
        })
    }

    /// The scene as perceived now, as JSON (for a policy that plans afresh); `None` once
    /// the target is off the table.
    fn perceived_json(&self) -> PyResult<Option<String>> {
        self.with(|t| t.perceived().map(|(s, _)| s.doc().to_json_pretty()))
    }

    /// The scene as perceived now: its objects' indices in the episode's scene.
    fn perceived_indices(&self) -> PyResult<Option<Vec<usize>>> {
        self.with(|t| {
            t.perceived()
                .map(|(_, o)| o.iter().map(|i| i.index()).collect())
        })
    }

    /// Where relocated objects go `(x, y)`.
    fn bin(&self) -> (f64, f64) {
        (self.bin.x, self.bin.y)
    }

    /// The gripper's centre `(x, y)` now.
    fn gripper(&self) -> PyResult<(f64, f64)> {
        self.with(|t| {
            let g = t.world().gripper();
            (g.x, g.y)
        })
    }

    /// The state drawn as an RGB image, `height` rows of `width` pixels, 3 bytes each.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let scene = &self.scene.scene;
        let pixels = self.with(|t| {
            let world = t.world();
            let frame = Frame {
                positions: scene.indices().map(|i| world.position(i)).collect(),
                gripper: world.gripper(),
                bin: self.bin,
            };
            draw(scene, &frame, width, height)
        })?;
        Ok(PyBytes::new(py, &pixels))
    }

    /// End the episode: its `{metrics, events}` as JSON (the CLI's `run --json` form).
    fn finish(&self) -> PyResult<String> {
        let task = self
            .task
            .lock()
            .map_err(runtime_error)?
            .take()
            .ok_or_else(|| runtime_error("the episode was finished"))?;
        let episode = task.finish();
        serde_json::to_string(&episode.named(&self.scene.scene)).map_err(runtime_error)
    }
}

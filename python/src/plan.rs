//! `plan()` and `Plan`: a planner's answer, and its analyses on demand (predicted
//! collisions for a motion, the feasibility replay).

use crate::errors::{motion, planner, value_error};
use crate::scene::PyScene;
use declutter_plan::{Plan, PlanOptions, Planner, DEFAULT_CLEARANCE};
use pyo3::prelude::*;
use std::time::Instant;

/// A planner's plan for a scene.
#[pyclass(name = "Plan", module = "declutter._declutter", frozen)]
pub struct PyPlan {
    pub(crate) scene: PyScene,
    pub(crate) plan: Plan,
    plan_time_us: f64,
}

#[pymethods]
impl PyPlan {
    /// The planner's name.
    #[getter]
    fn planner(&self) -> &'static str {
        self.plan.planner.name()
    }

    /// The ids of the obstacles to relocate, in order.
    #[getter]
    fn relocations(&self) -> Vec<String> {
        let s = &self.scene.scene;
        self.plan
            .relocations
            .iter()
            .map(|&i| s.id(i).to_string())
            .collect()
    }

    /// The same, as indices in scene order.
    #[getter]
    fn relocation_indices(&self) -> Vec<usize> {
        self.plan.relocations.iter().map(|i| i.index()).collect()
    }

    /// The path `(x, y)` from home, m.
    #[getter]
    fn path(&self) -> Vec<(f64, f64)> {
        self.plan.path.iter().map(|p| (p.x, p.y)).collect()
    }

    /// Hops of the chain (relocations).
    #[getter]
    fn hops(&self) -> usize {
        self.plan.hops
    }

    /// The path's length, m.
    #[getter]
    fn path_length(&self) -> f64 {
        self.plan.path_length
    }

    /// The clearance the approach keeps, m.
    #[getter]
    fn clearance(&self) -> f64 {
        self.plan.clearance
    }

    /// How the plan was repaired (`none`, `unblocked +K`, `replanned`, `searched`,
    /// `failed`).
    #[getter]
    fn repair(&self) -> String {
        self.plan.repair.to_string()
    }

    /// Wall-clock planning time, µs (planning alone, no analyses).
    #[getter]
    fn plan_time_us(&self) -> f64 {
        self.plan_time_us
    }

    /// The kept objects executing the plan with `motion` (`routed` or `paper`) is expected
    /// to touch: `(id, stage)` pairs in order (an analysis, computed now).
    #[pyo3(signature = (motion = "routed"))]
    fn predict(&self, py: Python<'_>, motion: &str) -> PyResult<Vec<(String, &'static str)>> {
        let m = self::motion(motion)?;
        let s = &self.scene.scene;
        let predicted = py.detach(|| self.plan.predict(s, m));
        Ok(predicted
            .iter()
            .map(|c| (s.id(c.object).to_string(), c.stage.name()))
            .collect())
    }

    /// Replay the plan with exact reachability: `(feasible, unreachable_steps,
    /// target_reachable)` (an analysis, computed now).
    fn check(&self, py: Python<'_>) -> (bool, Vec<usize>, bool) {
        let c = py.detach(|| self.plan.check(&self.scene.scene));
        (
            c.feasible(),
            c.unreachable_steps.clone(),
            c.target_reachable,
        )
    }

    /// The plan as the CLI's `plan --json` prints it (without the times), with the
    /// predictions for `motion` — none on a scene with boxes or polygons, as the CLI
    /// leaves them out there (they take bounding discs).
    #[pyo3(signature = (motion = "routed"))]
    fn to_json(&self, py: Python<'_>, motion: &str) -> PyResult<String> {
        let m = self::motion(motion)?;
        let s = &self.scene.scene;
        let shapes = s.has_shapes();
        let (predicted, feasible) = py.detach(|| {
            let predicted = (!shapes).then(|| self.plan.predict(s, m));
            (predicted, self.plan.check(s))
        });
        let named = match &predicted {
            Some(p) => self.plan.named_with(s, p),
            None => self.plan.named(s),
        };
        let mut v = serde_json::to_value(named).map_err(value_error)?;
        v["feasible"] = feasible.feasible().into();
        Ok(v.to_string())
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan({}, relocations={:?}, hops={})",
            self.plan.planner,
            self.relocations(),
            self.plan.hops
        )
    }
}

/// Plan `scene` with `planner` (`min-rearrange`, `baseline`, `exact`, `resilient`); the
/// approach keeps `clearance` m (the default when `None`).
#[pyfunction]
#[pyo3(signature = (scene, planner = "min-rearrange", clearance = None))]
pub(crate) fn plan(
    py: Python<'_>,
    scene: &PyScene,
    planner: &str,
    clearance: Option<f64>,
) -> PyResult<PyPlan> {
    let kind = self::planner(planner)?;
    let clearance = clearance.unwrap_or(DEFAULT_CLEARANCE);
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Err(value_error(format!(
            "clearance must be finite and >= 0, got {clearance}"
        )));
    }
    let opts = PlanOptions { clearance };
    let s = &scene.scene;
    let (planned, us) = py.detach(|| {
        let t0 = Instant::now();
        let p = kind.plan_with(s, &opts);
        (p, t0.elapsed().as_secs_f64() * 1e6)
    });
    Ok(PyPlan {
        scene: scene.clone(),
        plan: planned.map_err(value_error)?,
        plan_time_us: us,
    })
}

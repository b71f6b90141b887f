//! `Scene`: a validated scene (JSON in, JSON out, its objects as plain columns) and the
//! generator.

use crate::errors::value_error;
use declutter_geom::{generate as gen, GenParams, Preset, Scene, ShapeFamily};
use pyo3::prelude::*;
use std::sync::Arc;

/// A validated scene. Built by `Scene.from_json` or `generate`; immutable.
#[pyclass(
    name = "Scene",
    module = "declutter._declutter",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyScene {
    pub(crate) scene: Arc<Scene>,
}

impl PyScene {
    pub(crate) fn new(scene: Scene) -> PyScene {
        PyScene {
            scene: Arc::new(scene),
        }
    }
}

#[pymethods]
impl PyScene {
    /// Parse and validate a scene document (the JSON the CLI reads); `ValueError` with a
    /// one-line message naming the field or object otherwise.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<PyScene> {
        Scene::from_json(text)
            .map(PyScene::new)
            .map_err(value_error)
    }

    /// The scene document as pretty JSON (the committed scenes' form).
    fn to_json(&self) -> String {
        self.scene.doc().to_json_pretty()
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        self.scene.name()
    }

    /// Whether some object is a box or a polygon.
    #[getter]
    fn has_shapes(&self) -> bool {
        self.scene.has_shapes()
    }

    /// The objects' ids, in scene order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.scene
            .indices()
            .map(|i| self.scene.id(i).to_string())
            .collect()
    }

    /// The objects' centres `(x, y)`, m, in scene order.
    #[getter]
    fn centres(&self) -> Vec<(f64, f64)> {
        self.scene
            .indices()
            .map(|i| {
                let c = self.scene.centre(i);
                (c.x, c.y)
            })
            .collect()
    }

    /// The objects' radii, m, in scene order.
    #[getter]
    fn radii(&self) -> Vec<f64> {
        self.scene.indices().map(|i| self.scene.radius(i)).collect()
    }

    /// The target's index in scene order.
    #[getter]
    fn target_index(&self) -> usize {
        self.scene.target().index()
    }

    /// The table's `(width, depth)`, m.
    #[getter]
    fn table(&self) -> (f64, f64) {
        (self.scene.width(), self.scene.depth())
    }

    /// The gripper's radius, m.
    #[getter]
    fn gripper_radius(&self) -> f64 {
        self.scene.gripper_radius()
    }

    /// The gripper's home `(x, y)`, m.
    #[getter]
    fn home(&self) -> (f64, f64) {
        let h = self.scene.home();
        (h.x, h.y)
    }

    /// The generator's `(preset, seed)` when the scene says it was generated.
    #[getter]
    fn generated(&self) -> Option<(String, u64)> {
        self.scene
            .generated()
            .map(|g| (g.preset.name().to_string(), g.seed))
    }

    fn __len__(&self) -> usize {
        self.scene.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene('{}', {} objects, table {} x {} m)",
            self.scene.name(),
            self.scene.len(),
            self.scene.width(),
            self.scene.depth()
        )
    }

    fn __eq__(&self, other: &PyScene) -> bool {
        self.scene.doc() == other.scene.doc()
    }

    /// Pickling (Gymnasium's async vector envs and multiprocessing send scenes): the JSON.
    fn __getnewargs__(&self) -> (String,) {
        (self.to_json(),)
    }

    #[new]
    fn py_new(text: &str) -> PyResult<PyScene> {
        PyScene::from_json(text)
    }
}

/// The preset by name (`paper`, `ring`), `ValueError` naming the choices otherwise.
pub(crate) fn preset(name: &str) -> PyResult<Preset> {
    Preset::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
        value_error(format!(
            "unknown preset '{name}' (expected one of: {})",
            names.join(", ")
        ))
    })
}

/// The shape family by name (`discs`, `boxes`, `polygons`, `mixed`), `ValueError` naming
/// the choices otherwise.
pub(crate) fn shapes(name: &str) -> PyResult<ShapeFamily> {
    ShapeFamily::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = ShapeFamily::ALL.iter().map(|f| f.name()).collect();
        value_error(format!(
            "unknown shapes '{name}' (expected one of: {})",
            names.join(", ")
        ))
    })
}

/// The scene the generator makes for `seed` (the CLI's `gen --preset P --seed S
/// --obstacles N --shapes F`; `table="auto"` sizes a ring preset's table to N, as
/// `--table auto`).
#[pyfunction]
#[pyo3(signature = (seed, obstacles, preset = "paper", table = None, shapes = "discs"))]
pub(crate) fn generate(
    seed: u64,
    obstacles: usize,
    preset: &str,
    table: Option<&str>,
    shapes: &str,
) -> PyResult<PyScene> {
    let family = self::shapes(shapes)?;
    let kind = self::preset(preset)?;
    let params = match table {
        None => GenParams::new(kind, seed, obstacles),
        Some("auto") if kind == Preset::Ring => GenParams::ring_scaled(seed, obstacles),
        Some("auto") => GenParams::new(kind, seed, obstacles),
        Some(other) => {
            return Err(value_error(format!(
                "table must be None or 'auto', got '{other}'"
            )))
        }
    };
    let mut params = params;
    params.shapes = family;
    let doc = gen(&params).map_err(value_error)?;
    Scene::new(doc).map(PyScene::new).map_err(value_error)
}

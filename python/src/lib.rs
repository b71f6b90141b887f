//! # `declutter._declutter`
//!
//! The Rust core of the `declutter` Python package (PyO3, abi3 for CPython ≥ 3.9): scenes,
//! the four planners, the simulator, experiments, and the driven episode the Gymnasium
//! environments step. The public Python API (`declutter/__init__.py`) wraps it, turning
//! what it returns into NumPy arrays and dicts; nothing here is meant to be imported
//! directly.
//!
//! Every long computation — planning, simulating, a sweep — runs with the Python thread
//! detached (the GIL released), so other Python threads run meanwhile. Errors become
//! `ValueError` (bad input: a scene, a planner name, a config) or `RuntimeError` (I/O, a
//! driven episode used after its end), with the Rust crates' one-line messages.

mod errors;
mod experiment;
mod plan;
mod raster;
mod run;
mod scene;
mod task;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _declutter(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OBJECT_FEATURES", task::OBJECT_FEATURES.to_vec())?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<task::TaskCore>()?;
    m.add_function(wrap_pyfunction!(scene::generate, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::sim_config, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(raster::render, m)?)?;
    Ok(())
}

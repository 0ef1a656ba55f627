//! `sph_op._native`: the compiled half of the `sph_op` Python package.
//!
//! A thin layer over the `sph_op` library: scenes are parsed and validated by
//! [`sph_op::scene`], runs prepared and stepped by [`sph_op::simulation::Simulation`],
//! and every library [`sph_op::Error`] becomes a `sph_op.SphOpError` with the same
//! one-line message the command-line tool prints after `error: `. The pure-Python
//! package `sph_op` (`sph_op/__init__.py`) wraps these classes with scipy matrices,
//! callbacks and JSON-decoded summaries.

mod errors;
mod full_run;
mod scene_source;
mod simulation;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SphOpError", m.py().get_type::<errors::SphOpError>())?;
    m.add("DEFAULT_SCENE", sph_op::scene::DEFAULT_SCENE)?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_function(wrap_pyfunction!(scene_source::toml_from_json, m)?)?;
    Ok(())
}

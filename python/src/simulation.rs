//! `sph_op._native.Simulation`: a prepared run (particles, operators, drives, probes)
//! that Python steps, reads and writes. Stepping, probes and summaries are the
//! library's ([`sph_op::stepper::Stepper`], [`sph_op::simulation::Probe`],
//! [`sph_op::simulation::Simulation::run`]); this type only moves arrays across.

use crate::errors::to_py;
use crate::full_run::run_interruptible;
use crate::scene_source::{load, SceneSource};
use numpy::ndarray::ArrayView1;
use numpy::{
    PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sph_op::maxwell::ComponentBlock;
use sph_op::particles::Component;
use sph_op::plot::write_run_figures;
use sph_op::simulation::{ProbeRecord, RunFinisher, RunOptions, Simulation};
use sph_op::Error;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Longest stretch of stepping without the GIL before signals (Ctrl-C) are checked.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// A scene ready to step (see the Python class `sph_op.Simulation`).
#[pyclass(module = "sph_op._native", name = "Simulation")]
pub struct PySimulation {
    sim: Simulation,
    /// Samples of each probe taken by [`PySimulation::step`] (times, values).
    records: Vec<ProbeRecord>,
    source: SceneSource,
    warnings: Vec<String>,
}

impl PySimulation {
    /// Loads, validates and prepares `source`; the assembly runs without the GIL.
    fn build(py: Python<'_>, source: SceneSource) -> PyResult<Self> {
        let scene = load(&source)?;
        let warnings = sph_op::scene::scene_warnings(&scene);
        let sim = py.detach(|| Simulation::new(scene)).map_err(to_py)?;
        let records = vec![ProbeRecord::default(); sim.probes.len()];
        Ok(PySimulation {
            sim,
            records,
            source,
            warnings,
        })
    }

    /// Steps `n` times or until `deadline`, recording probes at the scene's
    /// `output.probe_every`; returns the steps taken.
    fn advance(&mut self, n: usize, deadline: Instant) -> sph_op::Result<usize> {
        let every = self.sim.scene.output.probe_every.unwrap_or(1).max(1);
        for k in 0..n {
            if k > 0 && Instant::now() >= deadline {
                return Ok(k);
            }
            self.sim.stepper.step()?;
            let st = &self.sim.stepper;
            if st.steps().is_multiple_of(every) {
                let (e, h) = (st.e(), st.h());
                for (p, r) in self.sim.probes.iter().zip(&mut self.records) {
                    let t = if p.component.is_electric() {
                        st.time_e()
                    } else {
                        st.time_h()
                    };
                    r.t.push(t);
                    r.v.push(p.read(e, h));
                }
            }
        }
        Ok(n)
    }

    /// The block of the component called `name`, or an error naming the carried ones.
    fn block_of(&self, name: &str) -> PyResult<ComponentBlock> {
        Component::parse(name)
            .and_then(|c| self.sim.stepper.block(c))
            .ok_or_else(|| {
                to_py(Error::arg(
                    "component",
                    format!(
                        "`{name}` is not a component of this scene (it carries {})",
                        self.component_names(true)
                            .into_iter()
                            .chain(self.component_names(false))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ))
            })
    }

    fn component_names(&self, electric: bool) -> Vec<String> {
        let st = &self.sim.stepper;
        let blocks = if electric {
            st.e_blocks()
        } else {
            st.h_blocks()
        };
        blocks
            .iter()
            .map(|b| b.component.name().to_string())
            .collect()
    }

    /// Coordinates `(len, dim)` of the particles of `blocks`, concatenated.
    fn block_coords<'py>(
        &self,
        py: Python<'py>,
        blocks: &[ComponentBlock],
    ) -> Bound<'py, PyArray2<f64>> {
        let arr = &self.sim.arrangement;
        let dim = arr.sets.first().map_or(1, |s| s.dim());
        let rows: usize = blocks.iter().map(|b| b.len).sum();
        let mut flat = Vec::with_capacity(rows * dim);
        for b in blocks {
            let set = &arr.sets[b.set];
            for i in 0..set.len() {
                flat.extend_from_slice(&set.position(i)[..dim]);
            }
        }
        PyArray1::from_vec(py, flat)
            .reshape([rows, dim])
            .expect("rows · dim entries")
    }

    /// Writes `values` into the E (`electric`) or H vector after a shape check.
    fn set_field(&mut self, values: PyReadonlyArrayDyn<'_, f64>, electric: bool) -> PyResult<()> {
        let st = &mut self.sim.stepper;
        let n = if electric { st.e().len() } else { st.h().len() };
        let what = if electric { "set_e" } else { "set_h" };
        if values.shape() != [n] {
            return Err(PyValueError::new_err(format!(
                "{what}: expected a 1-D array of length {n} (the {} vector: {}), got shape {:?}",
                if electric { "E" } else { "H" },
                self.component_names(electric).join(", "),
                values.shape()
            )));
        }
        let src = values.as_slice()?;
        let dst = if electric { st.e_mut() } else { st.h_mut() };
        dst.copy_from_slice(src);
        Ok(())
    }
}

#[pymethods]
impl PySimulation {
    /// Loads the scene file `path` and prepares the run.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Self::build(py, SceneSource::File(path))
    }

    /// Parses scene TOML text (`origin` names it in messages) and prepares the run.
    #[staticmethod]
    fn from_toml(py: Python<'_>, toml: String, origin: String) -> PyResult<Self> {
        Self::build(py, SceneSource::Text { toml, origin })
    }

    /// The embedded default scene of `sph-op step`.
    #[staticmethod]
    fn default_scene(py: Python<'_>) -> PyResult<Self> {
        Self::build(py, SceneSource::Default)
    }

    /// Scene name.
    #[getter]
    fn name(&self) -> String {
        self.sim.scene.name.clone()
    }

    /// The scene's warnings (what `sph-op step` prints as `warning:` lines).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Time step (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.stepper.dt()
    }

    /// Largest stable time step of the operators (s).
    #[getter]
    fn dt_max(&self) -> f64 {
        self.sim.stability.dt_max
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> usize {
        self.sim.stepper.steps()
    }

    /// Steps the scene asks for (`time.steps` or `time.duration / dt`).
    #[getter]
    fn scene_steps(&self) -> usize {
        self.sim.steps
    }

    /// Time of H, n·dt (s).
    #[getter]
    fn time_h(&self) -> f64 {
        self.sim.stepper.time_h()
    }

    /// Time of E, (n − ½)·dt (s).
    #[getter]
    fn time_e(&self) -> f64 {
        self.sim.stepper.time_e()
    }

    /// E component names, in the order of the E vector.
    #[getter]
    fn e_components(&self) -> Vec<String> {
        self.component_names(true)
    }

    /// H component names, in the order of the H vector.
    #[getter]
    fn h_components(&self) -> Vec<String> {
        self.component_names(false)
    }

    /// `{name: (offset, length)}` of every component in its field vector.
    fn blocks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let st = &self.sim.stepper;
        for b in st.e_blocks().iter().chain(st.h_blocks()) {
            d.set_item(b.component.name(), (b.offset, b.len))?;
        }
        Ok(d)
    }

    /// Probe names, in scene order.
    #[getter]
    fn probe_names(&self) -> Vec<String> {
        self.sim.probes.iter().map(|p| p.name.clone()).collect()
    }

    /// A copy of the E vector `E^{n−½}`.
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.stepper.e())
    }

    /// A copy of the H vector `H^n`.
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.stepper.h())
    }

    /// Overwrites the E vector (float64, length of E).
    fn set_e(&mut self, values: PyReadonlyArrayDyn<'_, f64>) -> PyResult<()> {
        self.set_field(values, true)
    }

    /// Overwrites the H vector (float64, length of H).
    fn set_h(&mut self, values: PyReadonlyArrayDyn<'_, f64>) -> PyResult<()> {
        self.set_field(values, false)
    }

    /// Coordinates `(len, dim)` of the particles of one component (a copy).
    fn coords<'py>(&self, py: Python<'py>, component: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = self.block_of(component)?;
        Ok(self.block_coords(py, &[b]))
    }

    /// Coordinates `(len, dim)` of every entry of E (`electric`) or H (a copy).
    fn field_coords<'py>(&self, py: Python<'py>, electric: bool) -> Bound<'py, PyArray2<f64>> {
        let st = &self.sim.stepper;
        let blocks = if electric {
            st.e_blocks()
        } else {
            st.h_blocks()
        };
        self.block_coords(py, blocks)
    }

    /// Energy weights `(ε V per E entry, μ V per H entry)` (copies).
    fn energy_weights<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (e, h) = self.sim.stepper.energy_weights();
        (PyArray1::from_vec(py, e), PyArray1::from_vec(py, h))
    }

    /// The CSR arrays of C_EH (`which = "eh"`) or C_HE (`"he"`) as NumPy arrays that
    /// share the library's memory: `(indptr: uint64, indices: uint32, data: float64,
    /// (rows, cols))`. The arrays keep this object alive.
    #[allow(clippy::type_complexity)]
    fn operator_arrays<'py>(
        slf: Bound<'py, Self>,
        which: &str,
    ) -> PyResult<(
        Bound<'py, PyArrayDyn<usize>>,
        Bound<'py, PyArrayDyn<u32>>,
        Bound<'py, PyArrayDyn<f64>>,
        (usize, usize),
    )> {
        let this = slf.borrow();
        let ops = this.sim.stepper.operators();
        let m = match which {
            "eh" => &ops.c_eh,
            "he" => &ops.c_he,
            other => {
                return Err(PyValueError::new_err(format!(
                    "operator_arrays: which must be \"eh\" or \"he\", not {other:?}"
                )))
            }
        };
        let owner = slf.clone().into_any();
        let indptr = m.indptr();
        let ptr = ArrayView1::from(indptr.raw_storage()).into_dyn();
        let idx = ArrayView1::from(m.indices()).into_dyn();
        let val = ArrayView1::from(m.data()).into_dyn();
        // SAFETY: the arrays point into the operators held by `this.sim.stepper`, which
        // `owner` (set as the arrays' base object) keeps alive. Nothing in this type
        // reallocates or rewrites them after construction: stepping, field writes and
        // runs only read the operators (the storage mode is set once in
        // `Simulation::new`, and a matrix rebuilt by `Stepper::operators` is kept in a
        // `OnceLock` for the stepper's life).
        let arrays = unsafe {
            (
                PyArrayDyn::borrow_from_array(&ptr, owner.clone()),
                PyArrayDyn::borrow_from_array(&idx, owner.clone()),
                PyArrayDyn::borrow_from_array(&val, owner),
            )
        };
        Ok((arrays.0, arrays.1, arrays.2, (m.rows(), m.cols())))
    }

    /// Takes `n` leapfrog steps without the GIL, checking signals (Ctrl-C) at least
    /// every 50 ms; probes are sampled at the scene's `output.probe_every`. A
    /// non-finite field raises `SphOpError`; an interrupt raises `KeyboardInterrupt`
    /// with the steps taken so far kept.
    fn step(&mut self, py: Python<'_>, n: usize) -> PyResult<()> {
        let mut left = n;
        while left > 0 {
            let deadline = Instant::now() + SIGNAL_CHECK_INTERVAL;
            let done = py.detach(|| self.advance(left, deadline)).map_err(to_py)?;
            left -= done;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Steps from now until H reaches time `t` (s): the smallest step count n with
    /// n·dt ≥ t (to a relative 1e-9 of dt), minus the steps taken; 0 if already there.
    fn steps_until(&self, t: f64) -> PyResult<usize> {
        if !t.is_finite() {
            return Err(to_py(Error::arg("t", format!("{t} is not a finite time"))));
        }
        let dt = self.sim.stepper.dt();
        let target = (t / dt - 1e-9).ceil().max(0.0);
        if target > 1e15 {
            return Err(to_py(Error::arg(
                "t",
                format!("{t:e} s is {target:e} steps of dt = {dt:e} s"),
            )));
        }
        Ok((target as usize).saturating_sub(self.sim.stepper.steps()))
    }

    /// `{name: (times, values)}` of the probe samples taken by `step` (copies).
    #[allow(clippy::type_complexity)]
    fn probes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (p, r) in self.sim.probes.iter().zip(&self.records) {
            d.set_item(
                &p.name,
                (
                    PyArray1::from_slice(py, &r.t),
                    PyArray1::from_slice(py, &r.v),
                ),
            )?;
        }
        Ok(d)
    }

    /// JSON of the present state: the run summary's keys that describe the scene,
    /// the operators and the fields now (no timings, files or energy drift, which
    /// only a full `run` measures).
    fn state_json(&self) -> String {
        let s = &self.sim;
        let st = &s.stepper;
        let [eh, he] = st.operator_shapes();
        let error = s.error_now();
        let value = serde_json::json!({
            "scene": s.scene.name,
            "steps": st.steps(),
            "time": st.time_h(),
            "dt": st.dt(),
            "dt_max": s.stability.dt_max,
            "courant": st.dt() / s.stability.dt_max,
            "particles": s.arrangement.particle_count(),
            "unknowns": eh.0 + he.0,
            "nnz": eh.2 + he.2,
            "kernel": s.kernel_name,
            "b_over_dx": s.b_over_dx,
            "layout": s.arrangement.layout.map(|l| l.name().to_string())
                .unwrap_or_else(|| "file".into()),
            "polarization": s.scene.domain.polarization.name(),
            "consistency_grad1": s.report.as_ref().map(|r| r.worst_interior_grad1()),
            "error": error.as_ref().map(|(e, _)| e),
            "error_component": error.as_ref().map(|(_, c)| c),
        });
        value.to_string()
    }

    /// The library's full run from the present state (`sph-op step`): `steps` more
    /// steps (default: the scene's count), outputs in `out_dir` if given; returns
    /// the summary as JSON. Ctrl-C stops it at the next step (the folder keeps a
    /// `summary.json` with `status = "failed"`) and raises `KeyboardInterrupt`.
    /// `plots` leaves the pictures `sph-op step` leaves (`plots/*.png`; off as
    /// `--no-plots` is).
    #[pyo3(signature = (out_dir=None, steps=None, plots=true))]
    fn run(
        &mut self,
        py: Python<'_>,
        out_dir: Option<PathBuf>,
        steps: Option<usize>,
        plots: bool,
    ) -> PyResult<String> {
        if steps == Some(0) {
            return Err(to_py(Error::arg("steps", "must be at least 1")));
        }
        let opts = RunOptions {
            steps,
            out_dir,
            progress: false,
            inputs: self.source.inputs(),
            finish: plots.then(|| {
                let finish: RunFinisher = std::sync::Arc::new(write_run_figures);
                finish
            }),
        };
        let summary = run_interruptible(py, &mut self.sim, &opts)?;
        Ok(serde_json::to_string(&summary).expect("summary serialises"))
    }
}

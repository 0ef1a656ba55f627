//! Analyses of the assembled operators: the stability stress matrix (dense leapfrog
//! spectra and measured energy growth), the long-run benchmark, the numerical
//! dispersion of the lattice operators, the run-time-against-error sweep with its
//! Pareto front, and the resonant frequencies of a probe signal.

mod b_spec;
mod dispersion;
mod energy_growth;
mod geometry;
mod long_run;
mod pareto;
mod resonances;
mod spectrum;
mod stress;
mod validation;
mod variant;

pub use b_spec::{residual_roots, BSpec, ROOT_RANGE};
pub use dispersion::{DispersionPoint, LatticeSymbol};
pub use energy_growth::{measure_energy_growth, randomize_fields, EnergyGrowth};
pub use geometry::Geometry;
pub use long_run::{long_run, LongRunConfig, LongRunResult};
pub use pareto::{
    pareto_front, pareto_plot, parse_sweep_csv, predicted_work, run_point, sweep_csv, ParetoFigure,
    SweepConfig, SweepPoint, BUILD_STEP_EQUIVALENTS, SWEEP_CSV_HEADER,
};
pub use resonances::{resonances, Resonance, MAX_ORDER, MAX_SAMPLES};
pub use spectrum::{LeapfrogSpectrum, SpectrumSummary, REAL_TOLERANCE};
pub use stress::{
    run_stress, run_stress_case, stress_accuracy, stress_arrangement, stress_cases, stress_csv,
    StressCase, StressConfig, StressRow, SECULAR_THRESHOLD, STRESS_CSV_HEADER,
};
pub use validation::{SceneSettings, ValidationScene};
pub use variant::{OperatorVariant, VOLUME_B};

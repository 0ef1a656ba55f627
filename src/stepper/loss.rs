//! Semi-implicit (Crank–Nicolson-type) conductive loss on selected rows.
//!
//! With a conductivity σ on an E entry, `ε ∂E/∂t = (curl H) − σ E` is discretised
//! with the loss term averaged over the step (Taflove & Hagness, *Computational
//! Electrodynamics*, 3rd ed., eq. 3.28):
//!
//! ```text
//! E^{n+½} = c_a E^{n−½} + c_b (dt/ε)(curl H^n − J^n),
//! c_a = (1 − σ dt/2ε) / (1 + σ dt/2ε),   c_b = 1 / (1 + σ dt/2ε).
//! ```
//! |c_a| < 1 for every σ > 0 and dt, so the loss is unconditionally stable and only
//! removes energy; the lossless part keeps its own dt_max. The magnetic conductivity
//! σ_m enters the H update the same way with μ. The stepper applies the plain
//! update `E ← E + S` first (S = the SpMV and the drives) and then, on lossy rows
//! only, `E ← c_b E + (c_a − c_b) E_old`, which equals `c_a E_old + c_b S`.

/// Loss factors of the lossy rows of one field vector.
#[derive(Debug, Clone, Default)]
pub struct LossRows {
    rows: Vec<u32>,
    keep: Vec<f64>,
    gain: Vec<f64>,
    saved: Vec<f64>,
}

impl LossRows {
    /// Rows with `conductivity[i] > 0`, where `permittivity[i]` is the absolute ε (or
    /// μ for H) of entry i and `dt` the time step. Returns `None` when no row is lossy.
    pub fn new(conductivity: &[f64], permittivity: &[f64], dt: f64) -> Option<LossRows> {
        assert_eq!(conductivity.len(), permittivity.len(), "loss: lengths");
        let mut out = LossRows::default();
        for (i, (&s, &e)) in conductivity.iter().zip(permittivity).enumerate() {
            if s > 0.0 {
                let q = s * dt / (2.0 * e);
                let ca = (1.0 - q) / (1.0 + q);
                let cb = 1.0 / (1.0 + q);
                out.rows.push(i as u32);
                out.keep.push(ca - cb);
                out.gain.push(cb);
            }
        }
        if out.rows.is_empty() {
            return None;
        }
        out.saved = vec![0.0; out.rows.len()];
        Some(out)
    }

    /// Number of lossy rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether no row is lossy.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Remembers the field on the lossy rows before the update.
    pub fn save(&mut self, field: &[f64]) {
        for (s, &i) in self.saved.iter_mut().zip(&self.rows) {
            *s = field[i as usize];
        }
    }

    /// Turns the plain update into the semi-implicit one on the lossy rows.
    pub fn apply(&self, field: &mut [f64]) {
        for (k, &i) in self.rows.iter().enumerate() {
            let f = &mut field[i as usize];
            *f = self.lossy(k, *f);
        }
    }

    /// The field entry of lossy row `k` (the `k`-th of [`LossRows::rows`]) after the
    /// semi-implicit loss, from its value `plain` after the plain update.
    #[inline]
    pub fn lossy(&self, k: usize, plain: f64) -> f64 {
        self.gain[k] * plain + self.keep[k] * self.saved[k]
    }

    /// The lossy rows, ascending.
    pub fn rows(&self) -> &[u32] {
        &self.rows
    }
}

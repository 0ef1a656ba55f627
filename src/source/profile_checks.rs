//! Parameter checks of the time profiles, worded for scenes: every error names the
//! key (`source[k].profile.frequency`, ...) and the reason.

use super::TimeProfile;
use crate::error::{Error, Result};
use std::path::Path;

/// `prefix.name`, or `name` when the prefix is empty.
fn key(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn positive(prefix: &str, name: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::scene(
            key(prefix, name),
            format!("must be a positive finite number ({unit}), got {value}"),
        ))
    }
}

fn finite(prefix: &str, name: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::scene(
            key(prefix, name),
            format!("must be a finite number, got {value}"),
        ))
    }
}

fn non_negative(prefix: &str, name: &str, value: Option<f64>) -> Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v >= 0.0) => Err(Error::scene(
            key(prefix, name),
            format!("must be a finite number ≥ 0 (s), got {v}"),
        )),
        _ => Ok(()),
    }
}

impl TimeProfile {
    /// Checks the parameters: frequencies and widths positive and finite, amplitudes
    /// and phases finite, delays finite and ≥ 0, ramp lengths positive, the tabulated value column ≥ 1 and a
    /// file named unless the samples were given in code. Errors name the key,
    /// `key_prefix.frequency` etc.
    pub fn validate(&self, key_prefix: &str) -> Result<()> {
        let p = key_prefix;
        match self {
            TimeProfile::Sine {
                frequency,
                amplitude,
                phase,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                finite(p, "amplitude", *amplitude)?;
                finite(p, "phase", *phase)
            }
            TimeProfile::HalfSine {
                frequency,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::Gaussian {
                width,
                delay,
                amplitude,
            }
            | TimeProfile::GaussianDerivative {
                width,
                delay,
                amplitude,
            } => {
                positive(p, "width", *width, "s")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::Ricker {
                frequency,
                delay,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::ModulatedGaussian {
                frequency,
                width,
                delay,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                positive(p, "width", *width, "s")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::RampedSine {
                frequency,
                ramp_periods,
                amplitude,
                phase,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                positive(p, "ramp_periods", *ramp_periods, "periods")?;
                finite(p, "amplitude", *amplitude)?;
                finite(p, "phase", *phase)
            }
            TimeProfile::Tabulated(table) => {
                if table.column == 0 {
                    return Err(Error::scene(
                        key(p, "column"),
                        "column 0 holds the times; the value column must be ≥ 1",
                    ));
                }
                if !table.is_loaded() && table.file.as_os_str().is_empty() {
                    return Err(Error::scene(key(p, "file"), "must name a CSV file"));
                }
                Ok(())
            }
        }
    }

    /// Validates, then reads the CSV file of a tabulated profile (relative to
    /// `base_dir`, the scene's directory). Other kinds need no resolving. File errors
    /// name the file and line.
    pub fn resolve(&mut self, base_dir: &Path, key_prefix: &str) -> Result<()> {
        self.validate(key_prefix)?;
        if let TimeProfile::Tabulated(table) = self {
            if !(table.is_loaded() && table.file.as_os_str().is_empty()) {
                table.load(base_dir)?;
            }
        }
        Ok(())
    }
}

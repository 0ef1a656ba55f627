//! Source time profiles: TOML reading, validation, analytic derivatives, tails,
//! the ramped sine, tabulated CSV files and their errors.

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::source::{FnSignal, Signal, Tabulated, TimeProfile};
use sph_op::Error;
use std::f64::consts::PI;
use std::path::Path;

const F: f64 = 20e6;
const W: f64 = 10e-9;

/// One profile of every analytic kind with its scales.
struct Case {
    profile: TimeProfile,
    /// Time scale T (1/f or w) for finite-difference steps.
    time_scale: f64,
    /// |A|.
    amplitude: f64,
    /// Scale of s' against which `active_until` measures the derivative tail:
    /// A/w (Gaussian family), A max(2πf, 1/w) (modulated), π f A (Ricker).
    slope_scale: f64,
    /// Unit of the tail variable x = τ/w (or a = π f τ for the Ricker), in seconds.
    tail_unit: f64,
}

fn analytic_profiles() -> Vec<Case> {
    vec![
        Case {
            profile: TimeProfile::Sine {
                frequency: F,
                amplitude: 2.0,
                phase: 0.3,
            },
            time_scale: 1.0 / F,
            amplitude: 2.0,
            slope_scale: 2.0 * PI * F * 2.0,
            tail_unit: f64::NAN,
        },
        Case {
            profile: TimeProfile::HalfSine {
                frequency: 7e6,
                amplitude: 1.5,
            },
            time_scale: 1.0 / 7e6,
            amplitude: 1.5,
            slope_scale: PI * 7e6 * 1.5,
            tail_unit: f64::NAN,
        },
        Case {
            profile: TimeProfile::Gaussian {
                width: W,
                delay: None,
                amplitude: 3.0,
            },
            time_scale: W,
            amplitude: 3.0,
            slope_scale: 3.0 / W,
            tail_unit: W,
        },
        Case {
            profile: TimeProfile::GaussianDerivative {
                width: W,
                delay: Some(40e-9),
                amplitude: -1.0,
            },
            time_scale: W,
            amplitude: 1.0,
            slope_scale: 1.0 / W,
            tail_unit: W,
        },
        Case {
            profile: TimeProfile::Ricker {
                frequency: F,
                delay: None,
                amplitude: 1.0,
            },
            time_scale: 1.0 / F,
            amplitude: 1.0,
            slope_scale: PI * F,
            tail_unit: 1.0 / (PI * F),
        },
        Case {
            profile: TimeProfile::ModulatedGaussian {
                frequency: F,
                width: 2.0 * W,
                delay: None,
                amplitude: 0.5,
            },
            time_scale: 1.0 / F,
            amplitude: 0.5,
            slope_scale: 0.5 * (2.0 * PI * F).max(1.0 / (2.0 * W)),
            tail_unit: 2.0 * W,
        },
        Case {
            profile: TimeProfile::RampedSine {
                frequency: F,
                ramp_periods: 2.5,
                amplitude: 1.5,
                phase: 0.7,
            },
            time_scale: 1.0 / F,
            amplitude: 1.5,
            // |s'| ≤ A (2πf + π/(2 T_r)).
            slope_scale: 1.5 * (2.0 * PI * F + 0.5 * PI * F / 2.5),
            tail_unit: f64::NAN,
        },
    ]
}

/// A profile table read as the scene reads it (serde on the tagged enum), then
/// checked with the scene's key prefix.
fn parse(text: &str) -> Result<TimeProfile, Error> {
    let profile: TimeProfile = toml::from_str(text)
        .map_err(|e| Error::scene("source.profile", e.message().trim().to_string()))?;
    profile.validate("source.profile")?;
    Ok(profile)
}

/// A 1-D scene with one current source whose profile is the inline table `profile`.
fn scene_with_profile(profile: &str) -> String {
    format!(
        "[domain]\npolarization = \"1d\"\nsize = [2.0]\ndx = 0.05\n[time]\nsteps = 10\n\
         [[source]]\ncomponent = \"Ex\"\ntype = \"current\"\nposition = [1.0]\n\
         profile = {{ {profile} }}\n"
    )
}

fn scene_key(err: &Error) -> String {
    match err {
        Error::Scene { key, .. } => key.clone(),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

#[test]
fn toml_reads_every_kind_with_defaults() {
    let cases = [
        ("kind = \"sine\"\nfrequency = 2e7", "sine"),
        ("kind = \"half_sine\"\nfrequency = 7e6", "half_sine"),
        ("kind = \"gaussian\"\nwidth = 1e-8", "gaussian"),
        (
            "kind = \"gaussian_derivative\"\nwidth = 1e-8",
            "gaussian_derivative",
        ),
        ("kind = \"ricker\"\nfrequency = 2e7", "ricker"),
        (
            "kind = \"modulated_gaussian\"\nfrequency = 2e7\nwidth = 1e-8",
            "modulated_gaussian",
        ),
        (
            "kind = \"ramped_sine\"\nfrequency = 2e7\nramp_periods = 3",
            "ramped_sine",
        ),
        ("kind = \"tabulated\"\nfile = \"pulse.csv\"", "tabulated"),
    ];
    for (text, kind) in cases {
        let profile = parse(text).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(profile.kind(), kind);
    }
    assert_eq!(
        parse("kind = \"sine\"\nfrequency = 2e7").unwrap(),
        TimeProfile::Sine {
            frequency: 2e7,
            amplitude: 1.0,
            phase: 0.0
        }
    );
    match parse("kind = \"tabulated\"\nfile = \"pulse.csv\"").unwrap() {
        TimeProfile::Tabulated(t) => {
            assert_eq!(t.file, Path::new("pulse.csv"));
            assert_eq!(t.column, 1);
            assert!(!t.is_loaded());
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(TimeProfile::KINDS.len(), cases.len());
}

#[test]
fn default_delays() {
    let g = parse("kind = \"gaussian\"\nwidth = 1e-8").unwrap();
    assert_eq!(g.delay(), 5.0 * 1e-8);
    let d = parse("kind = \"gaussian_derivative\"\nwidth = 1e-8").unwrap();
    assert_eq!(d.delay(), 5.0 * 1e-8);
    let m = parse("kind = \"modulated_gaussian\"\nwidth = 1e-8\nfrequency = 1e8").unwrap();
    assert_eq!(m.delay(), 5.0 * 1e-8);
    // Ricker: starts below 1e-12 of its amplitude, value and slope (per radian of a).
    let r = parse("kind = \"ricker\"\nfrequency = 2e7").unwrap();
    let t0 = r.delay();
    assert!(r.value(0.0).abs() <= 1e-12);
    assert!(r.derivative(0.0).abs() / (PI * 2e7) <= 1e-12);
    // ... and the default is not needlessly long: 10% less delay is above 1e-12.
    let shorter = TimeProfile::Ricker {
        frequency: 2e7,
        delay: Some(0.9 * t0),
        amplitude: 1.0,
    };
    assert!(shorter.value(0.0).abs() > 1e-12);
    // Explicit delays are used as given.
    let g = parse("kind = \"gaussian\"\nwidth = 1e-8\ndelay = 2e-8").unwrap();
    assert_eq!(g.delay(), 2e-8);
    assert_eq!(g.value(2e-8), 1.0);
}

#[test]
fn unknown_and_missing_kind_are_scene_errors_naming_the_profile() {
    let refuse = |profile: &str| {
        let text = scene_with_profile(profile);
        match parse_scene(&text, "<test>", Path::new(".")).unwrap_err() {
            Error::Scene { key, reason } => (key, reason),
            other => panic!("expected a scene error, got {other:?}"),
        }
    };
    let (key, reason) = refuse("kind = \"square\", frequency = 1.0");
    assert_eq!(key, "source[0].profile.kind");
    assert!(reason.contains("square"), "{reason}");
    for kind in TimeProfile::KINDS {
        assert!(reason.contains(kind), "{reason} lacks {kind}");
    }
    let (key, reason) = refuse("frequency = 1.0");
    assert_eq!(key, "source[0].profile");
    assert!(reason.contains("kind"), "{reason}");
    let (key, _) = refuse("kind = 3");
    assert_eq!(key, "source[0].profile.kind");
    // Parameter errors name the parameter's key.
    let (key, _) = refuse("kind = \"ramped_sine\", frequency = 1e6, ramp_periods = 0.0");
    assert_eq!(key, "source[0].profile.ramp_periods");
}

#[test]
fn unknown_and_missing_fields_are_scene_errors() {
    let err = parse("kind = \"gaussian\"\nwidth = 1e-8\nsigma = 2").unwrap_err();
    assert_eq!(scene_key(&err), "source.profile");
    assert!(err.to_string().contains("sigma"), "{err}");
    let err = parse("kind = \"ricker\"").unwrap_err();
    assert_eq!(scene_key(&err), "source.profile");
    assert!(err.to_string().contains("frequency"), "{err}");
    let err = parse("kind = \"tabulated\"\nfile = \"a.csv\"\nsamples = 3").unwrap_err();
    assert!(err.to_string().contains("samples"), "{err}");
}

#[test]
fn validation_names_the_key() {
    let cases = [
        (
            "kind = \"sine\"\nfrequency = 0.0",
            "source.profile.frequency",
        ),
        (
            "kind = \"sine\"\nfrequency = -1e6",
            "source.profile.frequency",
        ),
        (
            "kind = \"sine\"\nfrequency = inf",
            "source.profile.frequency",
        ),
        (
            "kind = \"sine\"\nfrequency = 1e6\nphase = nan",
            "source.profile.phase",
        ),
        (
            "kind = \"half_sine\"\nfrequency = nan",
            "source.profile.frequency",
        ),
        (
            "kind = \"half_sine\"\nfrequency = 1e6\namplitude = inf",
            "source.profile.amplitude",
        ),
        ("kind = \"gaussian\"\nwidth = 0.0", "source.profile.width"),
        (
            "kind = \"gaussian\"\nwidth = 1e-9\ndelay = -1e-9",
            "source.profile.delay",
        ),
        (
            "kind = \"gaussian_derivative\"\nwidth = -1e-9",
            "source.profile.width",
        ),
        (
            "kind = \"ricker\"\nfrequency = 1e6\ndelay = nan",
            "source.profile.delay",
        ),
        (
            "kind = \"ricker\"\nfrequency = -1e6",
            "source.profile.frequency",
        ),
        (
            "kind = \"modulated_gaussian\"\nfrequency = 1e6\nwidth = 0.0",
            "source.profile.width",
        ),
        (
            "kind = \"modulated_gaussian\"\nfrequency = 0.0\nwidth = 1.0",
            "source.profile.frequency",
        ),
        (
            "kind = \"ramped_sine\"\nfrequency = 1e6\nramp_periods = -1",
            "source.profile.ramp_periods",
        ),
        (
            "kind = \"ramped_sine\"\nfrequency = 1e6\nramp_periods = inf",
            "source.profile.ramp_periods",
        ),
        (
            "kind = \"ramped_sine\"\nfrequency = 0.0\nramp_periods = 2",
            "source.profile.frequency",
        ),
        (
            "kind = \"tabulated\"\nfile = \"a.csv\"\ncolumn = 0",
            "source.profile.column",
        ),
        ("kind = \"tabulated\"\nfile = \"\"", "source.profile.file"),
    ];
    for (text, key) in cases {
        let err = parse(text).expect_err(text);
        assert_eq!(scene_key(&err), key, "{text}: {err}");
    }
    // An empty prefix gives the bare key.
    let bad = TimeProfile::Gaussian {
        width: 0.0,
        delay: None,
        amplitude: 1.0,
    };
    assert_eq!(scene_key(&bad.validate("").unwrap_err()), "width");
    for case in analytic_profiles() {
        case.profile.validate("p").unwrap();
    }
}

/// Fourth-order central difference (f(t−2h) − 8f(t−h) + 8f(t+h) − f(t+2h))/(12h).
fn central_difference(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
    (f(t - 2.0 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2.0 * h)) / (12.0 * h)
}

#[test]
fn derivative_matches_finite_difference_for_every_profile() {
    for Case {
        profile,
        time_scale: scale,
        slope_scale,
        ..
    } in analytic_profiles()
    {
        // h = T/5000: the O(h⁴) truncation is ≈ 1e-12 of the slope scale for the
        // sharpest profile (Ricker; 6.5e-10 at T/1000), rounding ≈ 2e-13.
        let h = scale * 2e-4;
        let end = if profile.active_until().is_finite() {
            profile.active_until()
        } else {
            5.0 * scale
        };
        let kinks = profile.breakpoints();
        let mut checked = 0;
        for k in 1..400 {
            let t = end * k as f64 / 400.0;
            if kinks.iter().any(|&b| (t - b).abs() < 3.0 * h) {
                continue;
            }
            let fd = central_difference(|s| profile.value(s), t, h);
            let exact = profile.derivative(t);
            assert!(
                (fd - exact).abs() <= 1e-10 * slope_scale,
                "{} at t = {t:e}: analytic {exact:e}, finite difference {fd:e}",
                profile.kind()
            );
            checked += 1;
        }
        assert!(checked > 350, "{}: only {checked} points", profile.kind());
    }
}

#[test]
fn every_profile_is_causal() {
    let table = TimeProfile::Tabulated(
        Tabulated::from_samples(vec![-1e-9, 1e-9, 2e-9], vec![1.0, 2.0, 0.5]).unwrap(),
    );
    let mut all: Vec<TimeProfile> = analytic_profiles().into_iter().map(|c| c.profile).collect();
    all.push(table);
    for profile in all {
        for t in [-1e-6, -1e-9, -1e-15, -f64::MIN_POSITIVE] {
            assert_eq!(profile.value(t), 0.0, "{} at {t}", profile.kind());
            assert_eq!(profile.derivative(t), 0.0, "{} at {t}", profile.kind());
        }
        assert!(profile.breakpoints().contains(&0.0), "{}", profile.kind());
    }
}

#[test]
fn active_until_bounds_the_tail_and_is_tight() {
    for case in analytic_profiles() {
        let profile = &case.profile;
        let end = profile.active_until();
        if !end.is_finite() {
            assert!(["sine", "ramped_sine"].contains(&profile.kind()));
            // A continuous wave never stops.
            assert!(profile.value(1e3 / F + 0.1 / F).abs() > 0.1);
            continue;
        }
        let below = |t: f64| {
            profile.value(t).abs() <= 1e-12 * case.amplitude
                && profile.derivative(t).abs() <= 1e-12 * case.slope_scale
        };
        for k in 0..=1000 {
            let t = end + 10.0 * case.time_scale * k as f64 / 1000.0;
            assert!(
                below(t),
                "{} at t = {t:e}: s = {:e}, s' = {:e}",
                profile.kind(),
                profile.value(t),
                profile.derivative(t)
            );
        }
        if case.tail_unit.is_finite() {
            // 0.3 tail units earlier the signal is still above the threshold.
            assert!(
                !below(end - 0.3 * case.tail_unit),
                "{} is loose",
                profile.kind()
            );
        }
    }
    let half = TimeProfile::HalfSine {
        frequency: 7e6,
        amplitude: 1.0,
    };
    assert_eq!(half.active_until(), 1.0 / 7e6);
    assert_eq!(half.value(1.0 / 7e6 * (1.0 + 1e-12)), 0.0);
}

#[test]
fn peaks_are_normalised_to_the_amplitude() {
    let a = 2.5;
    let gd = TimeProfile::GaussianDerivative {
        width: W,
        delay: Some(50e-9),
        amplitude: a,
    };
    let x_peak = W / 2f64.sqrt();
    assert!((gd.value(50e-9 - x_peak) - a).abs() < 1e-14 * a);
    assert!((gd.value(50e-9 + x_peak) + a).abs() < 1e-14 * a);
    // It is the derivative of the Gaussian times a positive constant.
    let g = TimeProfile::Gaussian {
        width: W,
        delay: Some(50e-9),
        amplitude: 1.0,
    };
    let ratio = gd.value(47e-9) / g.derivative(47e-9);
    assert!(ratio > 0.0);
    assert!((gd.value(58e-9) / g.derivative(58e-9) - ratio).abs() < 1e-13 * ratio);
    // Derivative is zero at the peak.
    assert!(gd.derivative(50e-9 - x_peak).abs() < 1e-6 * a / W);

    let ricker = TimeProfile::Ricker {
        frequency: F,
        delay: None,
        amplitude: a,
    };
    assert_eq!(ricker.value(ricker.delay()), a);
    let half = TimeProfile::HalfSine {
        frequency: 7e6,
        amplitude: a,
    };
    assert!((half.value(0.5 / 7e6) - a).abs() < 1e-15 * a);
    // ∫ A sin(π f t) dt over [0, 1/f] = 2A/(π f), by the midpoint rule.
    let n = 20_000;
    let dt = 1.0 / 7e6 / n as f64;
    let area: f64 = (0..n).map(|k| half.value((k as f64 + 0.5) * dt) * dt).sum();
    let exact = 2.0 * a / (PI * 7e6);
    assert!((area - exact).abs() < 1e-8 * exact, "{area} vs {exact}");
}

#[test]
fn sine_phase_and_half_sine_right_derivatives() {
    let s = TimeProfile::Sine {
        frequency: F,
        amplitude: 1.0,
        phase: PI / 2.0,
    };
    // Switched on at 0 with its phase: s(0) = sin(π/2) = 1.
    assert!((s.value(0.0) - 1.0).abs() < 1e-15);
    assert!((s.value(0.25 / F)).abs() < 1e-15);
    let h = TimeProfile::HalfSine {
        frequency: 7e6,
        amplitude: 1.0,
    };
    assert!((h.derivative(0.0) - PI * 7e6).abs() < 1e-9 * PI * 7e6);
    // The active interval is [0, 1/f): zero slope from 1/f on, −πf just before.
    assert_eq!(h.derivative(1.0 / 7e6), 0.0);
    let before = h.derivative(1.0 / 7e6 * (1.0 - 1e-12));
    assert!((before + PI * 7e6).abs() < 1e-9 * PI * 7e6, "{before}");
}

#[test]
fn serde_round_trip() {
    for Case { profile, .. } in analytic_profiles() {
        let text = toml::to_string(&profile).unwrap();
        let back: TimeProfile = toml::from_str(&text).unwrap();
        assert_eq!(back, profile, "{text}");
    }
}

#[test]
fn signal_trait_agrees_with_inherent_methods() {
    let p = TimeProfile::Ricker {
        frequency: F,
        delay: None,
        amplitude: 1.0,
    };
    let by_ref: &dyn Signal = &p;
    let closure = FnSignal::new(|t: f64| p.value(t), |t: f64| p.derivative(t));
    for k in 0..50 {
        let t = k as f64 * 3e-9;
        assert_eq!(by_ref.value(t), p.value(t));
        assert_eq!(by_ref.derivative(t), p.derivative(t));
        assert_eq!(closure.value(t), p.value(t));
        assert_eq!(closure.derivative(t), p.derivative(t));
    }
    assert_eq!(by_ref.active_until(), p.active_until());
    assert_eq!(closure.active_until(), f64::INFINITY);
    assert!(closure.breakpoints().is_empty());
    let hinted = closure
        .with_active_until(1e-7)
        .with_breakpoints(vec![0.0, 5e-8]);
    assert_eq!(hinted.active_until(), 1e-7);
    assert_eq!(hinted.breakpoints(), vec![0.0, 5e-8]);
}

// ---------------------------------------------------------------- tabulated

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn tabulated_interpolates_linearly() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "pulse.csv",
        "# a pulse\ntime_s, volts, other\n0.0, 0.0, 9\n1e-9, 2.0, 9\n\n3e-9, -1.0, 9\n4e-9, 0.0, 9\n",
    );
    let mut profile = parse("kind = \"tabulated\"\nfile = \"pulse.csv\"").unwrap();
    profile.resolve(dir.path(), "source.profile").unwrap();
    let TimeProfile::Tabulated(ref table) = profile else {
        panic!()
    };
    assert_eq!(table.times(), &[0.0, 1e-9, 3e-9, 4e-9]);
    assert_eq!(table.values(), &[0.0, 2.0, -1.0, 0.0]);
    // At samples.
    for (&t, &v) in table.times().iter().zip(table.values()) {
        assert!((profile.value(t) - v).abs() < 1e-15, "t = {t}");
    }
    // Linear in between, slope of the segment.
    let slopes = [2.0 / 1e-9, -3.0 / 2e-9, 1.0 / 1e-9];
    for (k, &slope) in slopes.iter().enumerate() {
        let (t0, t1) = (table.times()[k], table.times()[k + 1]);
        let (v0, v1) = (table.values()[k], table.values()[k + 1]);
        for frac in [0.1, 0.5, 0.77] {
            let t = t0 + frac * (t1 - t0);
            let expect = v0 + frac * (v1 - v0);
            assert!((profile.value(t) - expect).abs() < 1e-14, "t = {t}");
            assert!((profile.derivative(t) - slope).abs() < 1e-14 * slope.abs());
            // Exact for a line up to the rounding of t ± h (≈ 1e-13 relative).
            let fd = central_difference(|s| profile.value(s), t, 1e-12);
            assert!((fd - slope).abs() < 1e-10 * slope.abs(), "{fd} vs {slope}");
        }
        // Right-hand derivative at a sample.
        assert!((profile.derivative(t0) - slope).abs() < 1e-14 * slope.abs());
    }
    assert_eq!(profile.value(4.5e-9), 0.0);
    assert_eq!(profile.derivative(4e-9), 0.0);
    assert_eq!(profile.active_until(), 4e-9);
    assert_eq!(profile.breakpoints(), vec![0.0, 1e-9, 3e-9, 4e-9]);

    // Another column, and the absolute path form.
    let path = write(dir.path(), "two.csv", "0,1,5\n1,3,7\n");
    let t = Tabulated::read_csv(&path, 2).unwrap();
    assert!((t.value(0.5) - 6.0).abs() < 1e-15);
}

fn bad_file_reason(err: &Error, file: &Path) -> String {
    match err {
        Error::BadFile { path, reason } => {
            assert_eq!(Path::new(path), file, "error names the file");
            reason.clone()
        }
        other => panic!("expected a bad-file error, got {other:?}"),
    }
}

#[test]
fn tabulated_file_errors_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("nan.csv", "0,1\n1,x\n", "line 2"),
        ("time.csv", "t,v\n0,1\nabc,2\n", "line 3"),
        ("order.csv", "0,1\n2,1\n# c\n1,0\n", "line 4"),
        ("equal.csv", "0,1\n0,2\n", "line 2"),
        ("inf.csv", "0,1\n1,inf\n", "line 2"),
        ("columns.csv", "0,1\n1\n", "line 2"),
        ("short.csv", "t,v\n0,1\n", "at least 2"),
        ("empty.csv", "", "at least 2"),
    ];
    for (name, text, needle) in cases {
        let path = write(dir.path(), name, text);
        let err = Tabulated::read_csv(&path, 1).unwrap_err();
        let reason = bad_file_reason(&err, &path);
        assert!(reason.contains(needle), "{name}: {reason}");
        assert!(err.to_string().contains(name), "{err}");
    }
    // Through the scene path: relative to the base directory.
    let mut p = parse("kind = \"tabulated\"\nfile = \"order.csv\"").unwrap();
    let err = p.resolve(dir.path(), "source.profile").unwrap_err();
    assert!(bad_file_reason(&err, &dir.path().join("order.csv")).contains("line 4"));
    // Missing file: an I/O error naming it.
    let mut p = parse("kind = \"tabulated\"\nfile = \"missing.csv\"").unwrap();
    match p.resolve(dir.path(), "source.profile").unwrap_err() {
        Error::Io { path, .. } => assert!(path.ends_with("missing.csv"), "{path}"),
        other => panic!("{other:?}"),
    }
    // A column past the end of every line.
    let path = write(dir.path(), "ok.csv", "0,1\n1,2\n");
    let err = Tabulated::read_csv(&path, 3).unwrap_err();
    assert!(bad_file_reason(&err, &path).contains("line 1"));
}

#[test]
fn tabulated_from_samples_checks_its_input() {
    assert!(Tabulated::from_samples(vec![0.0], vec![1.0]).is_err());
    assert!(Tabulated::from_samples(vec![0.0, 1.0], vec![1.0]).is_err());
    assert!(Tabulated::from_samples(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
    assert!(Tabulated::from_samples(vec![0.0, 1.0], vec![1.0, f64::NAN]).is_err());
    let t =
        TimeProfile::Tabulated(Tabulated::from_samples(vec![0.0, 1.0], vec![1.0, 3.0]).unwrap());
    t.validate("p").unwrap();
    // Resolving a table given in code keeps its samples (there is no file to read).
    let mut r = t.clone();
    r.resolve(Path::new("/nonexistent"), "p").unwrap();
    assert_eq!(r, t);
}

#[test]
#[should_panic(expected = "before its samples were loaded")]
fn evaluating_an_unloaded_table_is_a_contract_violation() {
    let p = parse("kind = \"tabulated\"\nfile = \"x.csv\"").unwrap();
    p.value(0.5);
}

// ---------------------------------------------------------------- ramped sine

#[test]
fn ramped_sine_turns_on_smoothly_and_becomes_the_plain_sine() {
    let (f, n, a, phase) = (F, 3.0, 2.0, 1.1);
    let ramped = TimeProfile::RampedSine {
        frequency: f,
        ramp_periods: n,
        amplitude: a,
        phase,
    };
    let sine = TimeProfile::Sine {
        frequency: f,
        amplitude: a,
        phase,
    };
    let ramp_end = n / f;
    // No jump at the switch-on, whatever the phase: s(0) = s'(0) = 0.
    assert_eq!(ramped.value(0.0), 0.0);
    assert!(ramped.derivative(0.0).abs() < 1e-15 * a * f);
    // Half-way up the ramp the envelope is 1/2.
    let mid = 0.5 * ramp_end;
    assert!((ramped.value(mid) - 0.5 * sine.value(mid)).abs() < 1e-14 * a);
    // The envelope never exceeds 1 and grows monotonically during the ramp:
    // |s| ≤ |plain sine| at every sample, and the peaks of successive half-periods grow.
    let peaks: Vec<f64> = (0..(2.0 * n) as usize)
        .map(|k| {
            (0..200)
                .map(|j| ramped.value((k as f64 + j as f64 / 200.0) * 0.5 / f).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(peaks.windows(2).all(|w| w[1] > w[0]), "{peaks:?}");
    for k in 0..1000 {
        let t = ramp_end * k as f64 / 1000.0;
        assert!(ramped.value(t).abs() <= sine.value(t).abs() + 1e-15 * a);
    }
    // From the end of the ramp on it is the plain sine, value and slope continuous
    // across T_r (C¹ join).
    for t in [ramp_end, ramp_end + 0.3 / f, ramp_end + 17.25 / f] {
        assert_eq!(ramped.value(t), sine.value(t));
        assert_eq!(ramped.derivative(t), sine.derivative(t));
    }
    let before = ramp_end * (1.0 - 1e-12);
    assert!((ramped.value(before) - sine.value(ramp_end)).abs() < 1e-9 * a);
    assert!(
        (ramped.derivative(before) - sine.derivative(ramp_end)).abs() < 1e-9 * 2.0 * PI * f * a
    );
    assert_eq!(ramped.breakpoints(), vec![0.0, ramp_end]);
    assert_eq!(ramped.active_until(), f64::INFINITY);
    assert_eq!(ramped.characteristic_frequency(), Some(f));
}

/// A 1-D plane wave (TF/SF, between PMLs) and a point current source, both driven by
/// a ramped sine: inside the total-field region the field follows the analytic
/// incident wave A r(t − τ) sin(ω(t − τ)) to the scheme's dispersion error.
#[test]
fn ramped_sine_drives_plane_waves_and_point_sources() {
    let profile = "kind = \"ramped_sine\", frequency = 150e6, ramp_periods = 2, amplitude = 3.0";
    let text = format!(
        r#"
[domain]
polarization = "1d"
size = [6.0]
dx = 0.01
[time]
duration = 40e-9
courant = 0.99
[boundary]
z = "pml"
[boundary.pml]
layers = 50
[[source]]
component = "Ex"
type = "plane_wave"
position = [2.0]
total_field_box = [[1.0], [5.0]]
profile = {{ {profile} }}
[[probe]]
component = "Ex"
position = [3.5]
"#
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    let wave = sim.incident.clone().expect("a plane wave");
    let z = 3.5;
    let (mut worst, mut peak) = (0.0_f64, 0.0_f64);
    for _ in 0..sim.steps {
        sim.stepper.step().expect("finite");
        let value = sim.probes[0].read(sim.stepper.e(), sim.stepper.h());
        let exact = wave.value(sph_op::particles::Component::Ex, &[z], sim.stepper.time_e());
        worst = worst.max((value - exact).abs());
        peak = peak.max(exact.abs());
    }
    // λ = 2 m at 200 particles per wavelength: phase error ≈ (π/200)²/24 per radian.
    println!("ramped plane wave: max |Ex − incident| = {worst:.2e} of peak {peak:.3}");
    assert!(
        (peak - 3.0).abs() < 1e-3,
        "the ramp reaches the amplitude: {peak}"
    );
    assert!(worst < 5e-3 * peak, "{worst:e}");

    // A point current source with the same profile is accepted and radiates.
    let point = scene_with_profile(profile);
    let scene = parse_scene(&point, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    sim.run(&RunOptions::default()).expect("runs");
    let radiated = sim.stepper.e().iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(radiated > 0.0 && radiated.is_finite());
}

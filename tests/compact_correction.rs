//! The global correction's compact objective (`kernel.correction_objective =
//! "compact"`): the Yee stencil on a lattice and the nonuniform Yee stencil on a graded
//! one, Yee's accuracy on jittered and graded particles, energy conservation, and the
//! refusal of the key without the global correction.

#[path = "common/energy_drift.rs"]
mod energy_drift;
use energy_drift::max_energy_drift;
#[path = "common/pulse_1d.rs"]
mod pulse_1d_scene;
use pulse_1d_scene::pulse_1d_scene;
#[path = "common/tmz_patch.rs"]
mod tmz_patch;
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, RunOptions, Simulation};
use sph_op::Error;
use std::path::Path;
use tmz_patch::tmz_patch;

fn scene(text: &str) -> sph_op::scene::Scene {
    parse_scene(text, "<test>", Path::new(".")).expect("scene parses")
}

/// rel L2 against the exact solution of a run of the scene `text`.
fn line_current_error(text: &str) -> f64 {
    let mut sim = Simulation::new(scene(text)).expect("builds");
    let summary = sim.run(&RunOptions::default()).expect("runs");
    summary.error.expect("reference").rel_l2
}

/// The TMz Yee patch of the global-correction tests at b = 0.8 Δx with the compact
/// objective.
fn patch_2d(jitter: f64) -> String {
    tmz_patch(jitter, "0.8").replace(
        "correction = \"global\"\n",
        "correction = \"global\"\ncorrection_objective = \"compact\"\n",
    )
}

#[test]
fn compact_objective_gives_the_yee_stencil_on_interior_lattice_rows() {
    let compact = Model::build(&scene(&patch_2d(0.0))).expect("compact builds");
    let yee_text = patch_2d(0.0).replace("b = 0.8", "b = \"auto\"").replace(
        "correction = \"global\"\ncorrection_objective = \"compact\"\n",
        "",
    );
    let yee = Model::build(&scene(&yee_text)).expect("yee builds");
    let (c, y) = (&compact.operators.c_eh, &yee.operators.c_eh);
    let ez = compact.arrangement.set(sph_op::particles::Component::Ez);
    let scale = y.data().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    let mut rows = 0;
    for i in 0..ez.len() {
        let p = ez.position(i);
        // Rows whose support (1.6 Δx) and their columns' supports lie inside the box.
        if p[0].min(p[1]) < 0.45 || p[0].max(p[1]) > 1.95 {
            continue;
        }
        rows += 1;
        let (cr, yr) = (c.outer_view(i).expect("row"), y.outer_view(i).expect("row"));
        for (j, v) in cr.iter() {
            let reference = yr.get(j).copied().unwrap_or(0.0);
            worst = worst.max((v - reference).abs() / scale);
        }
        for (j, v) in yr.iter() {
            if cr.get(j).is_none() {
                worst = worst.max(v.abs() / scale);
            }
        }
    }
    println!("compact objective on the lattice: {rows} interior Ez rows, max |C − C_Yee| / max |C_Yee| = {worst:.2e}");
    assert!(rows > 100);
    assert!(
        worst <= 1e-4,
        "compact operator differs from Yee by {worst:e}"
    );
}

/// On the 24² patch graded 2× along x (the spacing changes by 3 % per cell, ten times the
/// line-current scene's rate) the interior Ez rows are the nonuniform Yee difference
/// `(H_{i+½} − H_{i−½}) / (x_{i+½} − x_{i−½})` up to the objective's small far entries:
/// measured 4.6e-4 of the largest entry off the stencil, 1.3e-4 between the two
/// neighbours' magnitudes, 1.3e-3 spread of `v (x_{i+½} − x_{i−½})` over the rows.
#[test]
fn compact_objective_gives_the_nonuniform_yee_stencil_on_a_graded_lattice() {
    let text = patch_2d(0.0).replace(
        "seed = 7\n",
        "seed = 7\ngrading = { axis = \"x\", ratio = 2.0 }\n",
    );
    let model = Model::build(&scene(&text)).expect("graded compact builds");
    let arr = &model.arrangement;
    use sph_op::particles::Component::{Ez, Hx, Hy};
    let (ez, hx, hy) = (arr.set(Ez), arr.set(Hx), arr.set(Hy));
    let ops = &model.operators;
    let offset = |c| ops.block(c).expect("block").offset;
    let (e0, hx0, hy0) = (offset(Ez), offset(Hx), offset(Hy));
    let c = &ops.c_eh;
    let scale = c.data().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut worst_off, mut worst_skew, mut rows) = (0.0f64, 0.0f64, 0);
    let mut products = Vec::new();
    for i in 0..ez.len() {
        let p = ez.position(i);
        if p[0].min(p[1]) < 0.45 || p[0].max(p[1]) > 1.95 {
            continue;
        }
        rows += 1;
        // The two Hy neighbours on the row's x line, left and right.
        let mut on_axis = Vec::new();
        for (j, v) in c.outer_view(e0 + i).expect("row").iter() {
            let is_neighbour = j >= hy0 && j < hy0 + hy.len() && {
                let q = hy.position(j - hy0);
                (q[1] - p[1]).abs() < 1e-9 && (q[0] - p[0]).abs() < 0.1
            };
            // The d/dy part: the two Hx neighbours on the row's y line (uniform spacing).
            let is_y_neighbour = j >= hx0 && j < hx0 + hx.len() && {
                let q = hx.position(j - hx0);
                (q[0] - p[0]).abs() < 1e-9 && (q[1] - p[1]).abs() < 0.1
            };
            if is_neighbour {
                on_axis.push((hy.position(j - hy0)[0], *v));
            } else if !is_y_neighbour {
                worst_off = worst_off.max(v.abs() / scale);
            }
        }
        assert_eq!(
            on_axis.len(),
            2,
            "row {i} at {p:?}: Hy neighbours {on_axis:?}"
        );
        on_axis.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ((xl, vl), (xr, vr)) = (on_axis[0], on_axis[1]);
        worst_skew = worst_skew.max((vl + vr).abs() / scale);
        // (H_{i+1/2} - H_{i-1/2}) / (x_{i+1/2} - x_{i-1/2}), times the row's constant.
        products.push(vr * (xr - xl));
    }
    let (lo, hi) = products
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    println!(
        "graded 2x, compact objective: {rows} interior Ez rows; entries off the nonuniform \
         Yee stencil <= {worst_off:.1e}, |v_left + v_right| <= {worst_skew:.1e} (of the \
         largest entry), v (x_r - x_l) in [{lo:.6e}, {hi:.6e}]"
    );
    assert!(rows > 100);
    assert!(worst_off <= 1e-3, "entries off the stencil: {worst_off:e}");
    assert!(
        worst_skew <= 5e-4,
        "the two neighbours differ: {worst_skew:e}"
    );
    assert!(
        (hi - lo) <= 3e-3 * hi.abs(),
        "v (x_r - x_l) spread {lo} .. {hi}"
    );
}

#[test]
fn compact_objective_on_the_graded_line_current_is_second_order_and_within_1_5_of_yee() {
    let graded = std::fs::read_to_string("data/scenes/graded_2d_line_current_compact.toml")
        .expect("scene file");
    let yee = std::fs::read_to_string("data/scenes/validation_2d_line_current_tmz.toml")
        .expect("scene file");
    let coarse = graded.replace("dx = 0.1\n", "dx = 0.2\n");
    assert_ne!(coarse, graded);
    let (e10, e20, e_yee) = (
        line_current_error(&coarse),
        line_current_error(&graded),
        line_current_error(&yee),
    );
    let order = (e10 / e20).log2();
    println!(
        "TMz line current graded 2x: compact, mapped-cell volumes, rel L2 {e10:.4} (10 ppw \
         nominal) -> {e20:.4} (20 ppw), order {order:.2}; Yee at 20 ppw {e_yee:.4} ({:.2}x)",
        e20 / e_yee
    );
    assert!(order >= 1.8, "order {order}");
    assert!(e20 <= 1.5 * e_yee, "{e20} > 1.5 x {e_yee}");
}

/// The largest relative energy change over 1e5 steps at 0.99 dt_max of the patch
/// `text`, from a rough field everywhere.
fn drift_over_1e5_steps(text: &str) -> f64 {
    let text = text.replace("steps = 10", "steps = 100000\ncourant = 0.99");
    let mut sim = Simulation::new(scene(&text)).expect("builds");
    // A rough field everywhere: every mode of the pair is excited.
    for (i, v) in sim.stepper.e_mut().iter_mut().enumerate() {
        *v = (0.37 * i as f64).sin();
    }
    for (k, v) in sim.stepper.h_mut().iter_mut().enumerate() {
        *v = 2.6e-3 * (0.91 * k as f64).cos();
    }
    max_energy_drift(&mut sim.stepper, 100_000)
}

#[test]
fn compact_objective_on_the_graded_1d_pulse_is_second_order() {
    let error = |text: &str| {
        let mut sim = Simulation::new(scene(text)).expect("builds");
        let summary = sim.run(&RunOptions::default()).expect("runs");
        (
            summary.error.expect("reference").rel_l2,
            2.997_924_58e8 * summary.dt_max,
        )
    };
    let mut previous: Option<f64> = None;
    for dx in [0.1, 0.05, 0.025] {
        let (e, c_dt) = error(&pulse_1d_scene(
            dx,
            "grading = { axis = \"z\", ratio = 2.0 }",
            "name = \"cubic\"\nb = 0.8\ncorrection = \"global\"\ncorrection_objective = \"compact\"",
        ));
        let (e_yee, _) = error(&pulse_1d_scene(dx, "", "name = \"cubic\"\nb = \"auto\""));
        let order = previous.map(|p| (p / e).log2());
        println!(
            "1-D pulse graded 2x, compact, dx {dx}: rel L2 {e:.4e} (order {order:.2?}), \
             c dt_max/dx {:.3}; uniform Yee {e_yee:.4e} ({:.2}x)",
            c_dt / dx,
            e / e_yee
        );
        if let Some(o) = order {
            assert!(o >= 1.8, "order {o} at dx {dx}");
        }
        previous = Some(e);
    }
}

#[test]
fn compact_objective_conserves_energy_at_30_percent_jitter() {
    let worst = drift_over_1e5_steps(&patch_2d(0.3));
    println!(
        "compact objective, 30 % jitter, 0.99 dt_max: max |U − U0|/U0 over 1e5 steps = {worst:.3e}"
    );
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}

#[test]
fn compact_objective_conserves_energy_on_a_graded_lattice() {
    let text = patch_2d(0.0).replace(
        "seed = 7\n",
        "seed = 7\ngrading = { axis = \"x\", ratio = 2.0 }\n",
    );
    let worst = drift_over_1e5_steps(&text);
    println!(
        "compact objective, graded 2x, 0.99 dt_max: max |U − U0|/U0 over 1e5 steps = {worst:.3e}"
    );
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}

#[test]
fn compact_objective_on_the_jittered_line_current_is_within_1_5_of_yee() {
    let jittered = std::fs::read_to_string("data/scenes/irregular_2d_line_current_compact.toml")
        .expect("scene file");
    let yee = std::fs::read_to_string("data/scenes/validation_2d_line_current_tmz.toml")
        .expect("scene file");
    let (e_jit, e_yee) = (line_current_error(&jittered), line_current_error(&yee));
    println!(
        "TMz line current, 20 ppw: compact, 20 % jitter, hat volumes {e_jit:.4} against Yee {e_yee:.4} ({:.2}x)",
        e_jit / e_yee
    );
    assert!(e_jit <= 1.5 * e_yee, "{e_jit} > 1.5 x {e_yee}");
}

#[test]
fn compact_objective_without_the_global_correction_is_refused() {
    let text = patch_2d(0.1).replace("correction = \"global\"\n", "");
    match Model::build(&scene(&text)) {
        Err(Error::Scene { key, reason }) => {
            assert_eq!(key, "kernel.correction_objective");
            assert!(
                reason.contains("kernel.correction = \"global\""),
                "{reason}"
            );
        }
        other => panic!("expected a kernel.correction_objective error, got {other:?}"),
    }
}

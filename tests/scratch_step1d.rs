use sph_op::kernel::KernelKind;
use sph_op::maxwell::{assemble_curl, Medium};
use sph_op::particles::{Arrangement, Layout, Polarization};
use sph_op::scan::SmoothingLength;
use sph_op::stepper::{stable_dt, Stepper};

#[test]
fn scratch() {
    for (kernel, ratio) in [
        (KernelKind::Cubic, None),
        (KernelKind::Cubic, Some(0.92)),
        (KernelKind::Gaussian { sigma: 4.0 }, None),
    ] {
        for ppw in [10usize, 20, 40] {
            let lambda = 1.0;
            let dx = lambda / ppw as f64;
            let cells = 40 * ppw;
            let arr =
                Arrangement::lattice(Layout::Staggered, Polarization::OneD, &[cells], dx, &[0.0])
                    .unwrap();
            let r = match ratio {
                Some(r) => r,
                None => SmoothingLength::Auto
                    .ratio(kernel, Layout::Staggered, 1)
                    .unwrap(),
            };
            let k = kernel.kernel();
            let med = Medium::vacuum();
            let (mut ops, _rep) = assemble_curl(&arr, k.as_ref(), r * dx, med, 0.0);
            let ew: Vec<f64> = vec![med.eps * dx; ops.e_len()];
            let hw: Vec<f64> = vec![med.mu * dx; ops.h_len()];
            let est = stable_dt(&ops, &ew, &hw);
            let dt = 0.5 * est.dt_max;
            ops.set_dt(dt);
            let c = med.c();
            let g = |z: f64| (-((z - 10.0) / 0.5).powi(2)).exp();
            let mut st = Stepper::new(ops, ew, hw);
            let ez = arr.set(sph_op::particles::Component::Ex).axis(0).to_vec();
            let hz = arr.set(sph_op::particles::Component::Hy).axis(0).to_vec();
            let eta = (med.mu / med.eps).sqrt();
            for (i, z) in ez.iter().enumerate() {
                st.e_mut()[i] = g(z + c * dt / 2.0);
            }
            for (i, z) in hz.iter().enumerate() {
                st.h_mut()[i] = g(*z) / eta;
            }
            let t_end = 10.0 / c;
            let steps = (t_end / dt).round() as usize;
            let mut u0 = 0.0;
            let mut u1 = 0.0;
            for s in 0..steps {
                let u = st.step_with_energy().unwrap();
                if s == 0 {
                    u0 = u;
                }
                u1 = u;
            }
            let t = st.time_e();
            let (mut num, mut den) = (0.0, 0.0);
            for (i, z) in ez.iter().enumerate() {
                let ex = g(z - c * t);
                num += (st.e()[i] - ex).powi(2);
                den += ex * ex;
            }
            println!("{} r={r:.4} ppw={ppw} dt_max*c/dx={:.5} it={} {} steps={steps} relL2={:.3e} dU={:.2e} defect={:.1e}", kernel.name(), est.dt_max*c/dx, est.iterations, est.method, (num/den).sqrt(), (u1-u0)/u0, est.skew_defect);
        }
    }
}

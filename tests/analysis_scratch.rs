use sph_op::analysis::*;
use sph_op::kernel::KernelKind;
#[test]
fn scratch() {
    let config = StressConfig::default();
    let case = StressCase { geometry: Geometry::ALL[0], kernel: KernelKind::Cubic, b: BSpec::Ratio(0.92), jitter: 0.0, variant: OperatorVariant::parse("linear","x").unwrap() };
    let arr = stress_arrangement(&case, &config).unwrap();
    let v = case.variant;
    let model = sph_op::simulation::Model::assemble_with(arr, case.kernel, 0.92, sph_op::maxwell::Medium::vacuum(), 0.0, v.correction, v.pairing, std::time::Instant::now());
    let sp = LeapfrogSpectrum::of(&model.operators);
    let mut ev = sp.eigenvalues.clone();
    ev.sort_by(|a,b| a.re.total_cmp(&b.re));
    println!("n={} first {:?}", ev.len(), &ev[..5]);
    println!("last {:?}", &ev[ev.len()-3..]);
    println!("{:?}", sp.summary());
    // dense check via nalgebra on E side too
    let a = sph_op::operator::sparse_to_dense(&model.operators.c_eh);
    let b = sph_op::operator::sparse_to_dense(&model.operators.c_he);
    let k = -(&b * &a);
    println!("K dims {:?}", k.shape());
    let ke = -(&a * &b);
    let mut e2: Vec<_> = ke.complex_eigenvalues().iter().copied().collect();
    e2.sort_by(|a,b| a.re.total_cmp(&b.re));
    println!("E side first {:?}", &e2[..5]);
    let mut e3: Vec<_> = k.complex_eigenvalues().iter().copied().collect();
    e3.sort_by(|a,b| a.norm().total_cmp(&b.norm()));
    println!("H side by norm last {:?}", &e3[e3.len()-3..]);
    let imax = e3.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
    println!("imax {imax}");
}
#[test]
fn scratch2() {
    let config = StressConfig::default();
    for var in ["linear", "plain"] {
    let case = StressCase { geometry: Geometry::ALL[0], kernel: KernelKind::Cubic, b: BSpec::Ratio(0.92), jitter: 0.0, variant: OperatorVariant::parse(var,"x").unwrap() };
    let arr = stress_arrangement(&case, &config).unwrap();
    let v = case.variant;
    let model = sph_op::simulation::Model::assemble_with(arr, case.kernel, 0.92, sph_op::maxwell::Medium::vacuum(), 0.0, v.correction, v.pairing, std::time::Instant::now());
    let (ew, hw) = model.energy_weights();
    let mut o = model.operators.clone(); o.set_dt(0.5 * model.stability.dt_max);
    let mut st = sph_op::stepper::Stepper::new(o, ew, hw);
    randomize_fields(&mut st, 5);
    let mut line = String::new();
    for n in 0..8001 { let u = st.step_with_energy().unwrap(); if n % 1000 == 0 { line.push_str(&format!("{:.3e} ", u)); } }
    println!("{var}: {line}");
    let h = st.h(); println!("H first/last {:?} {:?}", &h[..3], &h[h.len()-3..]);
    let e = st.e(); println!("E first/last {:?} {:?}", &e[..3], &e[e.len()-3..]);
    }
}

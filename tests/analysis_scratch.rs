use sph_op::maxwell::{all_terms, CurlOperators};
use sph_op::operator::SparseMatrix;
use sph_op::particles::{Arrangement, ParticleSet};
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, Simulation, RunOptions};
use sph_op::stepper::stable_dt;
use std::path::Path;

fn sph_vol(set: &ParticleSet, k: &dyn sph_op::kernel::SmoothingKernel, b: f64) -> ParticleSet {
    let n = set.len(); let d = set.dim();
    let mut v = vec![0.0; n];
    for i in 0..n { let p = set.position(i); let mut s = 0.0;
        for j in 0..n { let q = set.position(j); let r2: f64 = (0..d).map(|a| (p[a]-q[a]).powi(2)).sum(); s += k.value(r2.sqrt(), b, d); }
        v[i] = 1.0/s; }
    ParticleSet::new((0..d).map(|a| set.axis(a).to_vec()).collect(), v)
}

fn correct(ops: &mut CurlOperators, arr: &Arrangement, mode: u8) {
    let terms = all_terms(ops);
    for t in terms {
        let electric = t.target.is_electric();
        let rb = ops.block(t.target).unwrap(); let cb = ops.block(t.source).unwrap();
        let ts = &arr.sets[rb.set]; let ss = &arr.sets[cb.set];
        let m: &mut SparseMatrix = if electric { &mut ops.c_eh } else { &mut ops.c_he };
        let indptr: Vec<usize> = m.indptr().raw_storage().to_vec();
        let indices: Vec<u32> = m.indices().to_vec();
        let data = m.data_mut();
        for i in 0..rb.len {
            let row = rb.offset + i;
            let xi = ts.position(i)[t.axis];
            let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
            let range = indptr[row]..indptr[row+1];
            for k in range.clone() { let j = indices[k] as usize; if j < cb.offset || j >= cb.offset+cb.len {continue;} let d = ss.position(j-cb.offset)[t.axis]-xi; let g = data[k]; s0 += g; s1 += g*d; s2 += g*d*d; }
            // target: s0' = 0, s1' = s1_nominal where nominal is sign*dt/material... we want s1' = f; f unknown -> use sign of s1 and magnitude ... use f = s1 sign * |f|.
            let f = ops_factor(t.sign, electric);
            let dd = s0*s2 - s1*s1; let (a, b) = if mode == 1 || dd.abs() <= 1e-8 * s1*s1 { (f / s1, 0.0) } else { (-s1*f/dd, s0*f/dd) };
            for k in range { let j = indices[k] as usize; if j < cb.offset || j >= cb.offset+cb.len {continue;} let d = ss.position(j-cb.offset)[t.axis]-xi; data[k] *= a + b*d; }
        }
    }
}
fn ops_factor(sign: i8, electric: bool) -> f64 { let m = if electric { sph_op::units::EPS0 } else { sph_op::units::MU0 }; f64::from(sign) / m }

fn skew(ops: &mut CurlOperators, ew: &[f64], hw: &[f64], mean: bool) {
    let t: SparseMatrix = ops.c_eh.transpose_view().to_csr();
    let mut nt = t.clone();
    let ip: Vec<usize> = nt.indptr().raw_storage().to_vec(); let ix: Vec<u32> = nt.indices().to_vec();
    for i in 0..nt.rows() { for k in ip[i]..ip[i+1] { let j = ix[k] as usize; nt.data_mut()[k] *= -ew[j]/hw[i]; } }
    if mean {
        let s = &(&nt + &ops.c_he) * 0.5;
        ops.c_he = s.clone();
        let t2: SparseMatrix = s.transpose_view().to_csr();
        let mut ne = t2.clone(); let ip: Vec<usize> = ne.indptr().raw_storage().to_vec(); let ix: Vec<u32> = ne.indices().to_vec();
        for i in 0..ne.rows() { for k in ip[i]..ip[i+1] { let j = ix[k] as usize; ne.data_mut()[k] *= -hw[j]/ew[i]; } }
        ops.c_eh = ne;
    } else { ops.c_he = nt; }
}

#[test]
fn scratch() {
    let base = std::fs::read_to_string("data/scenes/validation_1d_pulse.toml").unwrap();
    for &j in &[0.0, 0.1, 0.2, 0.3] {
      for &b in &[0.6, 0.92, 1.2] {
      for &sph in &[false, true] {
        for &(corr, sk) in &[(0u8, 0u8), (1, 0), (2, 0), (2, 1), (2, 2)] {
            let text = base.replace("\ndx = 0.1\n", &format!("\ndx = 0.1\njitter = {j}\n")).replace("b = 0.92", &format!("b = {b}"));
            let scene = parse_scene(&text, "x", Path::new(".")).unwrap();
            let mut model = Model::build(&scene).unwrap();
            if sph { let k = model.kernel.kernel(); for s in model.arrangement.sets.iter_mut() { *s = sph_vol(s, k.as_ref(), 0.1); }
                let m = Model::assemble(model.arrangement.clone(), model.kernel, model.b_over_dx, model.medium, 0.0, std::time::Instant::now()); model = m; }
            if corr > 0 { correct(&mut model.operators, &model.arrangement, corr); }
            let (ew, hw) = model.energy_weights();
            if sk > 0 { skew(&mut model.operators, &ew, &hw, sk == 2); }
            model.stability = stable_dt(&model.operators, &ew, &hw);
            let st = model.stability;
            let mut sim = Simulation::from_model(scene.clone(), model).unwrap();
            let r = sim.run(&RunOptions::default());
            match r { Ok(s) => println!("j={j} b={b} sph={sph} corr={corr} skew={sk} defect={:.2e} dtmax={:.3e} {} err={:.3e} drift={:?}", st.skew_defect, st.dt_max, st.method, s.error.unwrap().rel_l2, s.energy_drift),
              Err(e) => println!("j={j} b={b} sph={sph} corr={corr} skew={sk} defect={:.2e} dtmax={:.3e} {} FAIL {}", st.skew_defect, st.dt_max, st.method, e.to_string().chars().take(80).collect::<String>()) }
        }
      }}
    }
}

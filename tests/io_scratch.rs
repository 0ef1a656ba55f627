#[test]
fn show() {
    for dir in ["bad_npy", "bad_npz", "bad_mtx", "bad_particles"] {
        let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(dir);
        let mut names: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()).collect();
        names.sort();
        for p in names {
            let r = match dir {
                "bad_npy" => sph_op::io::read_npy_f64(&p).map(|_| ()),
                "bad_npz" => sph_op::io::read_scipy_csr_npz(&p).map(|_| ()),
                "bad_mtx" => sph_op::io::read_matrix_market(&p).map(|_| ()),
                _ => sph_op::io::read_particles(&p, 2, None).map(|_| ()),
            };
            println!("{}", match r { Ok(()) => format!("OK {}", p.display()), Err(e) => e.to_string() });
        }
    }
}

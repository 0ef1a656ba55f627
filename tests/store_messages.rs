//! A damaged operator-file header gives an error in words, never the decoder's debug
//! dump (`Utf8 { inner: … }`, `LimitExceeded`, `OtherString(…)`).

use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::store::{read_operator_file, write_operator_file};
use std::path::Path;

const SCENE: &str = r#"
name = "msg"
[domain]
polarization = "1d"
size = [1.0]
dx = 0.1
[time]
steps = 5
"#;

#[test]
fn every_damaged_header_byte_gives_a_worded_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = parse_scene(SCENE, "<test>", Path::new(".")).unwrap();
    let mut model = Model::build(&scene).unwrap();
    let dt = 0.9 * model.dt_max();
    model.operators.set_dt(dt);
    let good = dir.path().join("good.sphop");
    write_operator_file(&good, &model, SCENE).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let hlen = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let bad = dir.path().join("bad.sphop");
    let mut cases = 0;
    for pos in 20..20 + hlen {
        for x in [0x01u8, 0x80, 0xff] {
            let mut b = bytes.clone();
            b[pos] ^= x;
            std::fs::write(&bad, &b).unwrap();
            let Err(e) = read_operator_file(&bad) else {
                continue;
            };
            let m = e.to_string();
            for dump in [
                "Utf8 {",
                "LimitExceeded",
                "OtherString",
                "UnexpectedEnd",
                "{ ",
            ] {
                assert!(!m.contains(dump), "byte {pos} ^ {x:#x}: {m}");
            }
            assert!(m.contains("bad.sphop"), "{m}");
            cases += 1;
        }
    }
    assert!(cases > 100, "only {cases} damaged headers were refused");
    println!("{cases} damaged headers refused with worded errors");
}

//! Running DFTs larger than the memory limit are refused before allocating, naming
//! the `[[dft]]` table's frequencies.

use sph_op::error::Error;
use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use std::path::Path;

#[test]
fn dfts_above_the_memory_limit_are_refused_naming_the_key() {
    sph_op::memory::set_memory_limit(1 << 30);
    let freqs: Vec<String> = (1..=200_000).map(|k| format!("{}e3", k)).collect();
    let text = format!(
        r#"
[domain]
polarization = "tmz"
size = [3.0, 2.0]
dx = 0.1
[time]
steps = 10
[[source]]
component = "Ez"
type = "current"
position = [1.3, 0.7]
profile = {{ kind = "ricker", frequency = 1.5e8 }}
[[dft]]
frequencies = [{}]
"#,
        freqs.join(", ")
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("parses");
    match Simulation::new(scene) {
        Err(Error::Scene { key, reason }) => {
            println!("{key}: {reason}");
            assert_eq!(key, "dft[0].frequencies");
            assert!(reason.contains("memory limit"), "{reason}");
        }
        Err(other) => panic!("wrong error: {other}"),
        Ok(_) => panic!("a 6 GB DFT was accepted under a 1 GiB limit"),
    }
}

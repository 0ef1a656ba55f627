//! Writes the corpus of bad operator files in `tests/data/bad_ops/` (or the folder
//! given as the first argument), with its README.md.
//!
//! ```text
//! cargo run --release --example make_bad_ops [-- DIR]
//! ```
//! Every file is derived from one valid operator file of a tiny 1-D scene (11 + 10
//! particles, 76 nonzeros, about 2 kB); edits meant for the checks behind the
//! checksum are re-checksummed (CRC-32 of bytes 8 … end−4), so that the structure
//! check, not the checksum, has to catch them. `tests/store_hostile.rs` checks that
//! each one is refused, and with which reason.

use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::store::{read_operator_file, write_operator_file, OperatorHeader};
use std::path::{Path, PathBuf};

const SCENE: &str = r#"
name = "bad_ops_1d"
[domain]
polarization = "1d"
layout = "staggered"
size = [1.0]
dx = 0.1
[kernel]
name = "cubic"
b = 0.92
[time]
steps = 3
"#;

/// One payload array: name, offset of its u64 length prefix, element size, count.
struct Field {
    name: String,
    len_at: usize,
    elem: usize,
    count: usize,
}

impl Field {
    fn data_at(&self) -> usize {
        self.len_at + 8
    }
}

struct Valid {
    bytes: Vec<u8>,
    header: OperatorHeader,
    hlen: usize,
    fields: Vec<Field>,
}

impl Valid {
    fn field(&self, name: &str) -> &Field {
        self.fields.iter().find(|f| f.name == name).expect("field")
    }
    fn payload(&self) -> &[u8] {
        &self.bytes[20 + self.hlen..self.bytes.len() - 4]
    }
    fn u64_at(&self, at: usize) -> u64 {
        u64::from_le_bytes(self.bytes[at..at + 8].try_into().unwrap())
    }
    fn u32_at(&self, at: usize) -> u32 {
        u32::from_le_bytes(self.bytes[at..at + 4].try_into().unwrap())
    }
    fn indptr(&self, name: &str) -> Vec<u64> {
        let f = self.field(name);
        (0..f.count)
            .map(|k| self.u64_at(f.data_at() + 8 * k))
            .collect()
    }
    /// First row of `m` with two or more entries: (start, end).
    fn row_with_two(&self, m: &str) -> (usize, usize) {
        self.indptr(&format!("{m} indptr"))
            .windows(2)
            .map(|w| (w[0] as usize, w[1] as usize))
            .find(|(a, b)| b - a >= 2)
            .expect("a row with two entries")
    }
}

fn header_config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
}

fn rechecksum(b: &mut [u8]) {
    let n = b.len();
    let crc = crc32fast::hash(&b[8..n - 4]);
    b[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

fn put_u64(b: &mut [u8], at: usize, v: u64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

fn put_u32(b: &mut [u8], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

fn assemble(version: u32, header: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(&sph_op::store::MAGIC);
    b.extend_from_slice(&version.to_le_bytes());
    b.extend_from_slice(&(header.len() as u64).to_le_bytes());
    b.extend_from_slice(header);
    b.extend_from_slice(payload);
    b.extend_from_slice(&[0; 4]);
    rechecksum(&mut b);
    b
}

fn encode(h: &OperatorHeader) -> Vec<u8> {
    bincode::serde::encode_to_vec(h, header_config()).expect("header encodes")
}

fn valid(dir: &Path) -> Valid {
    let scene = parse_scene(SCENE, "<make_bad_ops>", Path::new(".")).expect("scene");
    let mut model = Model::build(&scene).expect("model");
    let dt = 0.9 * model.dt_max();
    model.operators.set_dt(dt);
    let path = dir.join(".valid.sphop.tmp");
    write_operator_file(&path, &model, SCENE).expect("write");
    let bytes = std::fs::read(&path).expect("read back");
    let header = read_operator_file(&path).expect("valid").header;
    std::fs::remove_file(&path).expect("remove");
    let hlen = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let mut names = Vec::new();
    for k in 0..header.set_sizes.len() {
        for a in 0..header.dim {
            names.push((format!("particle set {k}, axis {a}"), 8));
        }
        names.push((format!("particle set {k}, volumes"), 8));
    }
    for m in &header.matrices {
        names.push((format!("{} indptr", m.name), 8));
        names.push((format!("{} indices", m.name), 4));
        names.push((format!("{} data", m.name), 8));
    }
    let mut at = 20 + hlen;
    let mut fields = Vec::new();
    for (name, elem) in names {
        let count = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        fields.push(Field {
            name,
            len_at: at,
            elem,
            count,
        });
        at += 8 + count * elem;
    }
    assert_eq!(at, bytes.len() - 4);
    Valid {
        bytes,
        header,
        hlen,
        fields,
    }
}

fn main() {
    let dir: PathBuf = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_ops"));
    std::fs::create_dir_all(&dir).expect("output folder");
    let v = valid(&dir);
    let n = v.bytes.len();
    let mut out: Vec<(&str, String, Vec<u8>)> = Vec::new();
    let mut add = |name: &'static str, how: String, bytes: Vec<u8>| out.push((name, how, bytes));

    add("empty.sphop", "0 bytes.".into(), Vec::new());
    add(
        "magic_only.sphop",
        "The 8 magic bytes and nothing else.".into(),
        v.bytes[..8].to_vec(),
    );
    let mut b = v.bytes.clone();
    b[0] = b'X';
    add(
        "wrong_magic.sphop",
        "First byte `S` changed to `X`.".into(),
        b,
    );
    let mut b = v.bytes[..6].to_vec();
    b.push(b'\n');
    b.extend_from_slice(&v.bytes[8..]);
    add(
        "crlf_to_lf.sphop",
        "The magic's CR LF turned into LF, as a text-mode transfer would.".into(),
        b,
    );
    for (name, version) in [("version_3.sphop", 3u32), ("version_0.sphop", 0)] {
        let mut b = v.bytes.clone();
        put_u32(&mut b, 8, version);
        rechecksum(&mut b);
        add(
            name,
            format!("Format version set to {version}; re-checksummed."),
            b,
        );
    }
    add(
        "truncated_in_header.sphop",
        format!(
            "Cut to {} bytes, halfway through the header.",
            20 + v.hlen / 2
        ),
        v.bytes[..20 + v.hlen / 2].to_vec(),
    );
    let data = v.field("C_EH data");
    let cut = data.data_at() + data.count * data.elem / 2;
    add(
        "truncated_in_payload.sphop",
        format!("Cut to {cut} bytes, halfway through the C_EH data array."),
        v.bytes[..cut].to_vec(),
    );
    add(
        "checksum_missing.sphop",
        format!("The last 4 bytes (the checksum) removed: {} bytes.", n - 4),
        v.bytes[..n - 4].to_vec(),
    );
    let at = data.data_at() + 8 * 5 + 3;
    let mut b = v.bytes.clone();
    b[at] ^= 0x01;
    add(
        "flipped_byte.sphop",
        format!(
            "One bit flipped at byte {at} (a low mantissa byte of C_EH data[5]); checksum kept."
        ),
        b,
    );
    let mut b = v.bytes.clone();
    put_u64(&mut b, 12, u64::MAX);
    rechecksum(&mut b);
    add(
        "header_length_huge.sphop",
        "Header length set to 2^64 − 1; re-checksummed.".into(),
        b,
    );
    let idx = v.field("C_EH indices");
    let mut b = v.bytes.clone();
    put_u64(&mut b, idx.len_at, 1 << 60);
    rechecksum(&mut b);
    add(
        "array_length_2pow60.sphop",
        "Length prefix of C_EH indices set to 2^60 (the header still says the true nnz); \
         re-checksummed."
            .into(),
        b,
    );
    let mut h = v.header.clone();
    h.matrices[0].nnz = 1 << 60;
    let mut b = assemble(1, &encode(&h), v.payload());
    put_u64(&mut b, idx.len_at, 1 << 60);
    rechecksum(&mut b);
    add(
        "nnz_2pow60.sphop",
        "Header nnz of C_EH and the length prefix of its indices both set to 2^60, so only the \
         check against the bytes left refuses it; re-checksummed."
            .into(),
        b,
    );
    let (_, end) = v.row_with_two("C_EH");
    let mut b = v.bytes.clone();
    put_u32(
        &mut b,
        idx.data_at() + 4 * (end - 1),
        v.header.matrices[0].cols as u32,
    );
    rechecksum(&mut b);
    add(
        "index_out_of_range.sphop",
        format!(
            "C_EH indices[{}] (last of a row) set to the column count {}; re-checksummed.",
            end - 1,
            v.header.matrices[0].cols
        ),
        b,
    );
    let hidx = v.field("C_HE indices");
    let (start, _) = v.row_with_two("C_HE");
    let (i0, i1) = (hidx.data_at() + 4 * start, hidx.data_at() + 4 * (start + 1));
    let mut b = v.bytes.clone();
    let (a, c) = (v.u32_at(i0), v.u32_at(i1));
    put_u32(&mut b, i0, c);
    put_u32(&mut b, i1, a);
    rechecksum(&mut b);
    add(
        "unsorted_indices.sphop",
        format!(
            "C_HE indices[{start}] and [{}] swapped, so a row is unsorted; re-checksummed.",
            start + 1
        ),
        b,
    );
    let ptr = v.field("C_EH indptr");
    let mut b = v.bytes.clone();
    for (k, p) in v.indptr("C_EH indptr").into_iter().enumerate() {
        put_u64(&mut b, ptr.data_at() + 8 * k, p + 1);
    }
    rechecksum(&mut b);
    add(
        "indptr_shifted.sphop",
        "Every C_EH indptr entry plus 1 (rows keep their lengths, the first no longer starts \
         at 0); re-checksummed. Loaded before the indptr[0] check in `src/store/read.rs`; \
         `check` and `export` then panicked on an out-of-range slice."
            .into(),
        b,
    );
    let mut b = v.bytes.clone();
    put_u64(&mut b, data.data_at() + 8 * 7, f64::NAN.to_bits());
    rechecksum(&mut b);
    add(
        "nan_data.sphop",
        "C_EH data[7] set to NaN; re-checksummed.".into(),
        b,
    );
    let vol = v.field("particle set 0, volumes");
    let mut b = v.bytes.clone();
    put_u64(&mut b, vol.data_at(), 0f64.to_bits());
    rechecksum(&mut b);
    add(
        "zero_volume.sphop",
        "Volume of particle 0 of set 0 set to 0; re-checksummed.".into(),
        b,
    );
    let mut b = v.bytes.clone();
    b.extend_from_slice(b"garbage\n");
    add(
        "trailing_garbage.sphop",
        "8 bytes `garbage\\n` appended after the checksum.".into(),
        b,
    );
    add(
        "header_garbage.sphop",
        "The header replaced by 300 bytes 0xff (header length 300); re-checksummed.".into(),
        assemble(1, &[0xff; 300], v.payload()),
    );
    let mut h = v.header.clone();
    h.dt_max = f64::INFINITY;
    add(
        "dt_max_infinite.sphop",
        "Header dt_max set to +inf; re-checksummed. Loaded before dt_max had to be finite; \
         `step --ops` then panicked in `set_dt`."
            .into(),
        assemble(1, &encode(&h), v.payload()),
    );
    let mut h = v.header.clone();
    h.b_over_dx = 5e-324;
    add(
        "b_inconsistent.sphop",
        "Header b_over_dx set to 5e-324, so b_over_dx · dx (the model's b) underflows to 0 and \
         differs from the stored b; re-checksummed."
            .into(),
        assemble(1, &encode(&h), v.payload()),
    );
    let mut h = v.header.clone();
    h.kernel = "gaussian".into();
    h.sigma = 0.0;
    add(
        "gaussian_sigma_zero.sphop",
        "Header kernel `gaussian` with sigma 0; re-checksummed. Loaded before as a Gaussian of \
         sigma 4."
            .into(),
        assemble(1, &encode(&h), v.payload()),
    );
    let mut h = v.header.clone();
    {
        use sph_op::maxwell::ComponentBlock;
        use sph_op::particles::{Component, Layout, Polarization};
        let big = 1usize << 63;
        let hz = h.set_sizes[0];
        h.polarization = Polarization::TEz;
        h.layout = Some(Layout::Yee);
        h.dim = 2;
        h.set_sizes = vec![hz, big as u64, big as u64];
        h.component_set = vec![(Component::Hz, 0), (Component::Ex, 1), (Component::Ey, 2)];
        let blk = |component, set, offset, len| ComponentBlock {
            component,
            set,
            offset,
            len,
        };
        h.e_blocks = vec![
            blk(Component::Ex, 1, 0, big),
            blk(Component::Ey, 2, big, big),
        ];
        h.h_blocks = vec![blk(Component::Hz, 0, 0, hz as usize)];
        (h.matrices[0].rows, h.matrices[0].cols) = (0, hz);
        (h.matrices[1].rows, h.matrices[1].cols) = (hz, 0);
    }
    add(
        "blocks_overflow.sphop",
        "Header turned into TEz with two E blocks of 2^63 entries, whose lengths sum to 2^64 \
         (0 when wrapped, matching 0-row C_EH); re-checksummed. Passed the header check \
         (and panicked in debug builds) before the sum was checked."
            .into(),
        assemble(1, &encode(&h), v.payload()),
    );

    let mut readme = String::from(
        "# Bad operator files\n\n\
         Each file is refused by `sph_op::store::read_operator_file` with `Error::BadFile`\n\
         (checked by `every_file_of_the_bad_ops_corpus_is_refused` and, through the CLI, by\n\
         `the_cli_refuses_bad_files_with_exit_code_2_and_one_error_line` in\n\
         `tests/store_hostile.rs`).\n\n\
         Made by `cargo run --release --example make_bad_ops` from one valid operator file\n\
         of a 1-D scene (Ex/Hy, staggered, 1 m at dx = 0.1 m: 11 + 10 particles, cubic\n\
         kernel b = 0.92 dx, 76 nonzeros, ",
    );
    readme.push_str(&format!(
        "{n} bytes). \"Re-checksummed\" means the CRC-32 trailer was\n\
         recomputed over bytes 8 … end−4 after the edit, so the structure check behind the\n\
         checksum, not the checksum, has to refuse the file.\n\n\
         | file | bytes | how it was made |\n|---|---|---|\n"
    ));
    for (name, how, bytes) in &out {
        std::fs::write(dir.join(name), bytes).expect("write corpus file");
        readme.push_str(&format!("| `{name}` | {} | {how} |\n", bytes.len()));
    }
    std::fs::write(dir.join("README.md"), readme).expect("write README.md");
    println!(
        "wrote {} files and README.md to {}",
        out.len(),
        dir.display()
    );
}

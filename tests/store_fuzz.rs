//! Property test of the operator-file reader: a valid file mutated at random (byte
//! flips, truncations, insertions, removals, length fields overwritten with random
//! u64s, values and indices overwritten, header fields changed), then optionally
//! re-checksummed so that the checks behind the checksum are reached. The reader must
//! never panic; an error must be `BadFile` naming the file; and whatever it accepts
//! must be a self-consistent model (shapes match the blocks, CSR well formed, every
//! number finite) that the stepper and the exporter handle without panicking.

use proptest::prelude::*;
use proptest::sample::Index;
use sph_op::kernel::KernelKind;
use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::store::{read_operator_file, write_operator_file, LoadedOperators, OperatorHeader};
use sph_op::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::OnceLock;

const SCENE_1D: &str = r#"
name = "fuzz_1d"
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

/// 6 × 6 TEz cells (Hz, Ex, Ey on the Yee layout), Gaussian kernel.
const SCENE_2D: &str = r#"
name = "fuzz_tez"
[domain]
polarization = "tez"
layout = "yee"
size = [0.6, 0.6]
dx = 0.1
[kernel]
name = "gaussian"
b = 0.6
[time]
steps = 3
"#;

/// One payload array: where its length prefix is, element size, count.
#[derive(Debug, Clone)]
struct Field {
    len_at: usize,
    elem: usize,
    count: usize,
    /// Holds f64 values (coordinates, volumes, matrix data).
    float: bool,
}

struct Fixture {
    bytes: Vec<u8>,
    header: OperatorHeader,
    hlen: usize,
    fields: Vec<Field>,
}

impl Fixture {
    fn payload(&self) -> &[u8] {
        &self.bytes[20 + self.hlen..self.bytes.len() - 4]
    }
}

fn build(scene: &'static str, file: &str) -> Fixture {
    let s = parse_scene(scene, "<store_fuzz>", Path::new(".")).expect("scene parses");
    let mut model = Model::build(&s).expect("model builds");
    let dt = 0.9 * model.dt_max();
    model.operators.set_dt(dt);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file);
    write_operator_file(&path, &model, scene).expect("write");
    let bytes = std::fs::read(&path).unwrap();
    let header = read_operator_file(&path).expect("valid file loads").header;
    let hlen = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let mut kinds = Vec::new();
    for _ in &header.set_sizes {
        for _ in 0..=header.dim {
            kinds.push((8, true));
        }
    }
    for _ in &header.matrices {
        kinds.extend([(8, false), (4, false), (8, true)]);
    }
    let mut at = 20 + hlen;
    let mut fields = Vec::new();
    for (elem, float) in kinds {
        let count = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        fields.push(Field {
            len_at: at,
            elem,
            count,
            float,
        });
        at += 8 + elem * count;
    }
    assert_eq!(at, bytes.len() - 4);
    Fixture {
        bytes,
        header,
        hlen,
        fields,
    }
}

fn fixtures() -> &'static [Fixture; 2] {
    static F: OnceLock<[Fixture; 2]> = OnceLock::new();
    F.get_or_init(|| [build(SCENE_1D, "f1.sphop"), build(SCENE_2D, "f2.sphop")])
}

fn header_config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
}

fn rechecksum(b: &mut [u8]) {
    let n = b.len();
    if n >= 12 {
        let crc = crc32fast::hash(&b[8..n - 4]);
        b[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }
}

fn put(b: &mut [u8], at: usize, bytes: &[u8]) {
    if at + bytes.len() <= b.len() {
        b[at..at + bytes.len()].copy_from_slice(bytes);
    }
}

/// An edit of the raw bytes.
#[derive(Debug, Clone)]
enum Mutation {
    Flip(Index, u8),
    Truncate(Index),
    Insert(Index, Vec<u8>),
    Remove(Index, usize),
    /// A length field (the header length or an array prefix) set to a value.
    Length(Index, u64),
    /// Any 8 bytes set to a value.
    Word(Index, u64),
    /// An element of a float array set to a value.
    Float(Index, Index, f64),
    /// An element of an integer array (indptr or indices) set to a value.
    Integer(Index, Index, u64),
}

fn interesting_u64() -> impl Strategy<Value = u64> {
    prop_oneof![
        0u64..8,
        any::<u64>(),
        Just(1u64 << 60),
        Just(1u64 << 63),
        Just(u64::MAX),
        Just(u32::MAX as u64),
        Just(u32::MAX as u64 + 1),
        1u64..5000,
    ]
}

fn interesting_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e300),
        Just(f64::MAX),
        any::<f64>(),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 1u8..=255).prop_map(|(i, m)| Mutation::Flip(i, m)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        1 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(i, b)| Mutation::Insert(i, b)),
        1 => (any::<Index>(), 1usize..16).prop_map(|(i, n)| Mutation::Remove(i, n)),
        2 => (any::<Index>(), interesting_u64()).prop_map(|(i, v)| Mutation::Length(i, v)),
        1 => (any::<Index>(), interesting_u64()).prop_map(|(i, v)| Mutation::Word(i, v)),
        2 => (any::<Index>(), any::<Index>(), interesting_f64())
            .prop_map(|(a, k, v)| Mutation::Float(a, k, v)),
        2 => (any::<Index>(), any::<Index>(), interesting_u64())
            .prop_map(|(a, k, v)| Mutation::Integer(a, k, v)),
    ]
}

/// Applies `m` to `b`, a mutated copy of `fx.bytes`. Field positions are those of
/// the unmutated file, so after an insertion or a removal they point at other bytes,
/// which is fine for a fuzzer.
fn apply(fx: &Fixture, b: &mut Vec<u8>, m: &Mutation) {
    let n = b.len();
    match m {
        Mutation::Flip(i, mask) => {
            if n > 0 {
                b[i.index(n)] ^= mask;
            }
        }
        Mutation::Truncate(i) => b.truncate(i.index(n + 1)),
        Mutation::Insert(i, bytes) => {
            let at = i.index(n + 1);
            b.splice(at..at, bytes.iter().copied());
        }
        Mutation::Remove(i, k) => {
            if n > 0 {
                let at = i.index(n);
                b.drain(at..(at + k).min(n));
            }
        }
        Mutation::Length(i, v) => {
            let at = match i.index(fx.fields.len() + 1) {
                0 => 12,
                k => fx.fields[k - 1].len_at,
            };
            put(b, at, &v.to_le_bytes());
        }
        Mutation::Word(i, v) => {
            if n >= 8 {
                put(b, i.index(n - 7), &v.to_le_bytes());
            }
        }
        Mutation::Float(a, k, v) => {
            let floats: Vec<&Field> = fx
                .fields
                .iter()
                .filter(|f| f.float && f.count > 0)
                .collect();
            let f = floats[a.index(floats.len())];
            put(
                b,
                f.len_at + 8 + 8 * k.index(f.count),
                &v.to_bits().to_le_bytes(),
            );
        }
        Mutation::Integer(a, k, v) => {
            let ints: Vec<&Field> = fx
                .fields
                .iter()
                .filter(|f| !f.float && f.count > 0)
                .collect();
            let f = ints[a.index(ints.len())];
            let at = f.len_at + 8 + f.elem * k.index(f.count);
            put(b, at, &v.to_le_bytes()[..f.elem]);
        }
    }
}

/// A change of one header field; the header is re-encoded and the file re-checksummed.
#[derive(Debug, Clone)]
enum HeaderEdit {
    Float(usize, f64),
    Dim(u32),
    Polarization(usize),
    Layout(Option<usize>),
    Kernel(usize),
    SetSize(Index, u64),
    PushSet(u64),
    PopSet,
    ComponentSet(Index, u64),
    BlockLen(bool, Index, u64),
    BlockOffset(bool, Index, u64),
    BlockSet(bool, Index, u64),
    Matrix(Index, usize, u64),
    Scene(String),
}

fn header_edit() -> impl Strategy<Value = HeaderEdit> {
    prop_oneof![
        3 => (0usize..8, interesting_f64()).prop_map(|(k, v)| HeaderEdit::Float(k, v)),
        1 => prop_oneof![Just(0u32), Just(1), Just(2), Just(3), any::<u32>()].prop_map(HeaderEdit::Dim),
        1 => (0usize..3).prop_map(HeaderEdit::Polarization),
        1 => prop::option::of(0usize..4).prop_map(HeaderEdit::Layout),
        1 => (0usize..4).prop_map(HeaderEdit::Kernel),
        2 => (any::<Index>(), interesting_u64()).prop_map(|(i, v)| HeaderEdit::SetSize(i, v)),
        1 => interesting_u64().prop_map(HeaderEdit::PushSet),
        1 => Just(HeaderEdit::PopSet),
        1 => (any::<Index>(), 0u64..8).prop_map(|(i, v)| HeaderEdit::ComponentSet(i, v)),
        1 => (any::<bool>(), any::<Index>(), interesting_u64()).prop_map(|(e, i, v)| HeaderEdit::BlockLen(e, i, v)),
        1 => (any::<bool>(), any::<Index>(), interesting_u64()).prop_map(|(e, i, v)| HeaderEdit::BlockOffset(e, i, v)),
        1 => (any::<bool>(), any::<Index>(), 0u64..8).prop_map(|(e, i, v)| HeaderEdit::BlockSet(e, i, v)),
        3 => (any::<Index>(), 0usize..3, interesting_u64()).prop_map(|(i, w, v)| HeaderEdit::Matrix(i, w, v)),
        1 => "[ -~\n]{0,40}".prop_map(HeaderEdit::Scene),
    ]
}

fn edit_header(h: &mut OperatorHeader, e: &HeaderEdit) {
    use sph_op::particles::{Layout, Polarization};
    fn pick<'a, T>(v: &'a mut [T], i: &Index) -> Option<&'a mut T> {
        if v.is_empty() {
            None
        } else {
            let k = i.index(v.len());
            v.get_mut(k)
        }
    }
    match e {
        HeaderEdit::Float(k, v) => {
            let f = [
                &mut h.sigma,
                &mut h.b,
                &mut h.b_over_dx,
                &mut h.dx,
                &mut h.dt,
                &mut h.dt_max,
                &mut h.eps,
                &mut h.mu,
            ];
            if let Some(x) = f.into_iter().nth(*k) {
                *x = *v;
            }
        }
        HeaderEdit::Dim(d) => h.dim = *d,
        HeaderEdit::Polarization(k) => {
            h.polarization = [Polarization::OneD, Polarization::TMz, Polarization::TEz][*k]
        }
        HeaderEdit::Layout(k) => h.layout = k.map(|k| Layout::ALL[k]),
        HeaderEdit::Kernel(k) => h.kernel = ["cubic", "gaussian", "bspline", "septic"][*k].into(),
        HeaderEdit::SetSize(i, v) => {
            if let Some(s) = pick(&mut h.set_sizes, i) {
                *s = *v
            }
        }
        HeaderEdit::PushSet(v) => h.set_sizes.push(*v),
        HeaderEdit::PopSet => {
            h.set_sizes.pop();
        }
        HeaderEdit::ComponentSet(i, v) => {
            if let Some(c) = pick(&mut h.component_set, i) {
                c.1 = *v
            }
        }
        HeaderEdit::BlockLen(e, i, v) => {
            let blocks = if *e { &mut h.e_blocks } else { &mut h.h_blocks };
            if let Some(b) = pick(blocks, i) {
                b.len = *v as usize
            }
        }
        HeaderEdit::BlockOffset(e, i, v) => {
            let blocks = if *e { &mut h.e_blocks } else { &mut h.h_blocks };
            if let Some(b) = pick(blocks, i) {
                b.offset = *v as usize
            }
        }
        HeaderEdit::BlockSet(e, i, v) => {
            let blocks = if *e { &mut h.e_blocks } else { &mut h.h_blocks };
            if let Some(b) = pick(blocks, i) {
                b.set = *v as usize
            }
        }
        HeaderEdit::Matrix(i, which, v) => {
            if let Some(m) = pick(&mut h.matrices, i) {
                match which {
                    0 => m.rows = *v,
                    1 => m.cols = *v,
                    _ => m.nnz = *v,
                }
            }
        }
        HeaderEdit::Scene(s) => h.scene = s.clone(),
    }
}

fn assemble(header: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(&sph_op::store::MAGIC);
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&(header.len() as u64).to_le_bytes());
    b.extend_from_slice(header);
    b.extend_from_slice(payload);
    b.extend_from_slice(&[0; 4]);
    rechecksum(&mut b);
    b
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// Runs `f`, turning a panic into a test-case failure that says `what` panicked.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    catch_unwind(AssertUnwindSafe(f))
        .map_err(|p| TestCaseError::fail(format!("{what} panicked: {}", panic_text(p))))
}

/// Everything the reader promises about a model it returns.
fn assert_consistent(l: &LoadedOperators) -> Result<(), TestCaseError> {
    let (h, m) = (&l.header, &l.model);
    let ops = &m.operators;
    let arr = &m.arrangement;
    let pol = ops.polarization;
    prop_assert_eq!(arr.polarization, pol);
    prop_assert_eq!(h.polarization, pol);
    prop_assert_eq!(h.dim as usize, pol.dim());
    for (name, v) in [
        ("dt", ops.dt),
        ("dt_max", m.dt_max()),
        ("eps", m.medium.eps),
        ("mu", m.medium.mu),
        ("b_over_dx", m.b_over_dx),
        ("dx", arr.dx),
        ("b", m.b()),
    ] {
        prop_assert!(v.is_finite() && v > 0.0, "{} = {} accepted", name, v);
    }
    prop_assert_eq!(ops.dt.to_bits(), h.dt.to_bits());
    prop_assert!(m.kernel.validate("kernel").is_ok(), "kernel {:?}", m.kernel);
    if let KernelKind::Gaussian { sigma } = m.kernel {
        prop_assert_eq!(
            sigma.to_bits(),
            h.sigma.to_bits(),
            "the stored sigma is used"
        );
    }
    prop_assert_eq!(arr.sets.len(), h.set_sizes.len());
    for (k, s) in arr.sets.iter().enumerate() {
        prop_assert_eq!(s.dim(), pol.dim(), "set {}", k);
        prop_assert_eq!(s.len() as u64, h.set_sizes[k]);
        for a in 0..s.dim() {
            prop_assert!(
                s.axis(a).iter().all(|v| v.is_finite()),
                "set {} axis {}",
                k,
                a
            );
        }
        prop_assert!(
            s.volumes().iter().all(|v| v.is_finite() && *v > 0.0),
            "set {} volumes",
            k
        );
    }
    let tile = |blocks: &[sph_op::maxwell::ComponentBlock],
                comps: &[sph_op::particles::Component]|
     -> Result<usize, TestCaseError> {
        prop_assert_eq!(blocks.len(), comps.len());
        let mut offset = 0;
        for (b, c) in blocks.iter().zip(comps) {
            prop_assert_eq!(b.component, *c);
            prop_assert_eq!(b.offset, offset);
            prop_assert!(b.set < arr.sets.len());
            prop_assert_eq!(arr.sets[b.set].len(), b.len);
            prop_assert!(arr.component_set.contains(&(b.component, b.set)));
            offset += b.len;
        }
        Ok(offset)
    };
    let e_len = tile(&ops.e_blocks, pol.e_components())?;
    let h_len = tile(&ops.h_blocks, pol.h_components())?;
    for (name, mat, shape, info) in [
        ("C_EH", &ops.c_eh, (e_len, h_len), &h.matrices[0]),
        ("C_HE", &ops.c_he, (h_len, e_len), &h.matrices[1]),
    ] {
        prop_assert_eq!(mat.shape(), shape, "{} shape", name);
        prop_assert_eq!(
            (info.rows, info.cols, info.nnz),
            (shape.0 as u64, shape.1 as u64, mat.nnz() as u64)
        );
        prop_assert!(mat.is_csr());
        let ptr = mat.indptr();
        let ptr = ptr.raw_storage();
        prop_assert_eq!(ptr.len(), shape.0 + 1);
        prop_assert_eq!(ptr[0], 0, "{} indptr starts at 0", name);
        prop_assert_eq!(ptr[shape.0], mat.indices().len());
        prop_assert_eq!(mat.indices().len(), mat.data().len());
        for r in 0..shape.0 {
            prop_assert!(ptr[r] <= ptr[r + 1]);
            let row = &mat.indices()[ptr[r]..ptr[r + 1]];
            prop_assert!(
                row.windows(2).all(|w| w[0] < w[1]),
                "{} row {} sorted",
                name,
                r
            );
            prop_assert!(row.iter().all(|&j| (j as usize) < shape.1));
        }
        prop_assert!(
            mat.data().iter().all(|v| v.is_finite()),
            "{} data finite",
            name
        );
    }
    Ok(())
}

/// What the CLI does with a loaded file, none of which may panic: the stability
/// estimate of `check`, the scipy export of `export`, a few leapfrog steps.
fn exercise(l: &LoadedOperators) -> Result<(), TestCaseError> {
    let m = &l.model;
    let (ew, hw) = m.energy_weights();
    no_panic("stable_dt", || {
        sph_op::stepper::stable_dt(&m.operators, &ew, &hw, None);
    })?;
    let dir = tempfile::tempdir().unwrap();
    no_panic("write_scipy_csr_npz", || {
        let _ = sph_op::io::write_scipy_csr_npz(&dir.path().join("a.npz"), &m.operators.c_eh);
        let _ = sph_op::io::write_scipy_csr_npz(&dir.path().join("b.npz"), &m.operators.c_he);
    })?;
    no_panic("stepper", || {
        let mut st = sph_op::stepper::Stepper::new(m.operators.clone(), ew, hw);
        st.e_mut().iter_mut().for_each(|v| *v = 1.0);
        for _ in 0..3 {
            if st.step().is_err() {
                break;
            }
        }
    })?;
    Ok(())
}

/// Writes `bytes`, reads them; refusals must be `BadFile` naming the file, anything
/// accepted must be consistent and usable. Returns whether the file loaded.
fn check(bytes: &[u8]) -> Result<Option<LoadedOperators>, TestCaseError> {
    let file = tempfile::Builder::new()
        .suffix(".sphop")
        .tempfile()
        .expect("temp file");
    std::fs::write(file.path(), bytes).unwrap();
    let path = file.path();
    match no_panic("read_operator_file", || read_operator_file(path))? {
        Err(Error::BadFile { path: p, reason }) => {
            prop_assert_eq!(p, path.display().to_string());
            prop_assert!(!reason.is_empty());
            Ok(None)
        }
        Err(e) => Err(TestCaseError::fail(format!("expected BadFile, got {e:?}"))),
        Ok(l) => {
            assert_consistent(&l)?;
            exercise(&l)?;
            Ok(Some(l))
        }
    }
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn raw_mutations_never_panic_and_what_loads_is_consistent(
        which in 0usize..2,
        muts in prop::collection::vec(mutation(), 1..4),
        recrc in any::<bool>(),
    ) {
        let fx = &fixtures()[which];
        let mut b = fx.bytes.clone();
        for m in &muts {
            apply(fx, &mut b, m);
        }
        if recrc {
            rechecksum(&mut b);
        }
        let loaded = check(&b)?;
        // without a fresh checksum only an identity edit can load
        if !recrc && b != fx.bytes {
            prop_assert!(loaded.is_none(), "an edit with a stale checksum loaded");
        }
    }

    #[test]
    fn header_edits_never_panic_and_what_loads_is_consistent(
        which in 0usize..2,
        edits in prop::collection::vec(header_edit(), 1..4),
    ) {
        let fx = &fixtures()[which];
        let mut h = fx.header.clone();
        for e in &edits {
            edit_header(&mut h, e);
        }
        let hb = bincode::serde::encode_to_vec(&h, header_config()).unwrap();
        check(&assemble(&hb, fx.payload()))?;
    }
}

/// A finite value for an f64 array: any finite number for coordinates and matrix
/// data, a positive one for volumes.
fn finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        -10.0f64..10.0,
        Just(0.0),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
    ]
}

proptest! {
    #![proptest_config(config(500))]

    /// The reader refuses only what is wrong: finite values (positive for volumes)
    /// written behind a fresh checksum load, as written.
    #[test]
    fn finite_value_edits_behind_a_fresh_checksum_load_as_written(
        which in 0usize..2,
        field in any::<Index>(),
        k in any::<Index>(),
        v in finite_f64(),
    ) {
        let fx = &fixtures()[which];
        let floats: Vec<(usize, &Field)> =
            fx.fields.iter().enumerate().filter(|(_, f)| f.float).collect();
        let (fi, f) = floats[field.index(floats.len())];
        let per_set = fx.header.dim as usize + 1;
        let sets = fx.header.set_sizes.len();
        let is_volume = fi < sets * per_set && fi % per_set == per_set - 1;
        let v = if is_volume { v.abs().max(f64::MIN_POSITIVE) } else { v };
        let i = k.index(f.count);
        let mut b = fx.bytes.clone();
        put(&mut b, f.len_at + 8 + 8 * i, &v.to_bits().to_le_bytes());
        rechecksum(&mut b);
        let l = check(&b)?;
        prop_assert!(l.is_some(), "a finite edit was refused");
        let l = l.unwrap();
        let m = &l.model;
        let got = if fi < sets * per_set {
            let set = &m.arrangement.sets[fi / per_set];
            let a = fi % per_set;
            if a == per_set - 1 { set.volumes()[i] } else { set.axis(a)[i] }
        } else if fi < sets * per_set + 3 {
            m.operators.c_eh.data()[i]
        } else {
            m.operators.c_he.data()[i]
        };
        prop_assert_eq!(got.to_bits(), v.to_bits());
    }
}

//! Damaged and hostile operator files (`sph_op::store`): every one is refused with
//! `Error::BadFile` (or `Error::Io` for a missing file) whose text names the file and
//! the specific problem, without a panic and without an allocation sized by a length
//! read from the file. The same files through the CLI (`check`, `export`,
//! `step --ops`) give exit code 2 and one `error: ...` line.
//!
//! Edits that should reach the structure checks behind the checksum are
//! re-checksummed (CRC-32 of bytes 8 … end−4), so it is the structure check, not the
//! checksum, that must reject them.

use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::store::{read_operator_file, write_operator_file, LoadedOperators, OperatorHeader};
use sph_op::Error;
use std::os::unix::fs::FileExt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// A global allocator that keeps, per thread, the bytes held and their peak, and the
/// largest single request (granted or not), so a test can show that reading a hostile
/// file neither allocates nor asks for anything near what a length field in it claims.
mod peak {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static LIVE: Cell<isize> = const { Cell::new(0) };
        static PEAK: Cell<isize> = const { Cell::new(0) };
        static LARGEST: Cell<usize> = const { Cell::new(0) };
    }

    fn asked(n: usize) {
        let _ = LARGEST.try_with(|l| l.set(l.get().max(n)));
    }

    fn add(n: isize) {
        let _ = LIVE.try_with(|l| {
            let v = l.get() + n;
            l.set(v);
            let _ = PEAK.try_with(|p| {
                if v > p.get() {
                    p.set(v)
                }
            });
        });
    }

    pub struct Counting;

    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            asked(layout.size());
            let p = System.alloc(layout);
            if !p.is_null() {
                add(layout.size() as isize);
            }
            p
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            asked(layout.size());
            let p = System.alloc_zeroed(layout);
            if !p.is_null() {
                add(layout.size() as isize);
            }
            p
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout);
            add(-(layout.size() as isize));
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            asked(new_size);
            let p = System.realloc(ptr, layout, new_size);
            if !p.is_null() {
                add(new_size as isize - layout.size() as isize);
            }
            p
        }
    }

    /// Runs `f`; returns its value and the most bytes this thread held during the
    /// call beyond what it held before.
    pub fn measure<T>(f: impl FnOnce() -> T) -> (T, usize) {
        let start = LIVE.with(|l| l.get());
        PEAK.with(|p| p.set(start));
        LARGEST.with(|l| l.set(0));
        let r = f();
        let top = PEAK.with(|p| p.get());
        (r, (top - start).max(0) as usize)
    }

    /// The largest single allocation this thread requested during the last
    /// [`measure`], including a request the system refused (so a fallible
    /// `try_reserve` of the claimed length shows here even when it fails).
    pub fn largest_request() -> usize {
        LARGEST.with(|l| l.get())
    }
}

#[global_allocator]
static COUNTING: peak::Counting = peak::Counting;

/// Heap a read may use whatever the file claims: the reader's 1 MiB buffer plus a
/// few copies of these (≤ 51 kB) files.
const READ_BUDGET: usize = 2 << 20;

const SCENE_1D: &str = r#"
name = "hostile_1d"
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

/// 10 × 10 cells, 341 particles, 3272 nonzeros: a 51 kB file.
const SCENE_2D: &str = r#"
name = "hostile_tmz"
[domain]
polarization = "tmz"
layout = "yee"
size = [1.0, 1.0]
dx = 0.1
[kernel]
name = "cubic"
b = 0.9
[time]
steps = 3
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5]
profile = { kind = "ricker", frequency = 1.5e9 }
"#;

/// One payload array of the file.
#[derive(Debug, Clone)]
struct Field {
    /// As the reader names it: `particle set 0, axis 1`, `C_EH indices`, …
    name: String,
    /// Offset of its u64 length prefix.
    len_at: usize,
    /// Bytes per element.
    elem: usize,
    /// Elements.
    count: usize,
}

impl Field {
    fn data_at(&self) -> usize {
        self.len_at + 8
    }
    fn end(&self) -> usize {
        self.data_at() + self.count * self.elem
    }
}

/// A valid operator file, its header and the position of every array.
struct Fixture {
    scene: &'static str,
    bytes: Vec<u8>,
    header: OperatorHeader,
    hlen: usize,
    fields: Vec<Field>,
}

impl Fixture {
    fn field(&self, name: &str) -> &Field {
        self.fields
            .iter()
            .find(|f| f.name == name)
            .unwrap_or_else(|| panic!("no field {name}"))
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
    /// Elements `[k]` of a u64 array (indptr) of the file.
    fn indptr(&self, name: &str) -> Vec<u64> {
        let f = self.field(name);
        (0..f.count)
            .map(|k| self.u64_at(f.data_at() + 8 * k))
            .collect()
    }
}

fn build(scene: &'static str, file: &str) -> Fixture {
    let s = parse_scene(scene, "<store_hostile>", Path::new(".")).expect("scene parses");
    let mut model = Model::build(&s).expect("model builds");
    let dt = 0.9 * model.dt_max();
    model.operators.set_dt(dt);
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(file);
    write_operator_file(&path, &model, scene).expect("write");
    let bytes = std::fs::read(&path).unwrap();
    let header = read_operator_file(&path).expect("valid file loads").header;
    let hlen = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let fields = walk(&bytes, &header, hlen);
    Fixture {
        scene,
        bytes,
        header,
        hlen,
        fields,
    }
}

/// The payload arrays in file order, found by following the length prefixes.
fn walk(bytes: &[u8], h: &OperatorHeader, hlen: usize) -> Vec<Field> {
    let mut names = Vec::new();
    for k in 0..h.set_sizes.len() {
        for a in 0..h.dim {
            names.push((format!("particle set {k}, axis {a}"), 8));
        }
        names.push((format!("particle set {k}, volumes"), 8));
    }
    for m in &h.matrices {
        names.push((format!("{} indptr", m.name), 8));
        names.push((format!("{} indices", m.name), 4));
        names.push((format!("{} data", m.name), 8));
    }
    let mut at = 20 + hlen;
    let mut out = Vec::new();
    for (name, elem) in names {
        let count = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        let f = Field {
            name,
            len_at: at,
            elem,
            count,
        };
        at = f.end();
        out.push(f);
    }
    assert_eq!(at, bytes.len() - 4, "arrays end at the checksum");
    out
}

fn fx1() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| build(SCENE_1D, "fixture_1d.sphop"))
}

fn fx2() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| build(SCENE_2D, "fixture_2d.sphop"))
}

fn header_config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
}

/// Rewrites the CRC-32 trailer over bytes 8 … end−4.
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

/// A complete file (magic, version, header, payload, fresh checksum).
fn assemble(version: u32, header: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(b"SPHOP\0\r\n");
    b.extend_from_slice(&version.to_le_bytes());
    b.extend_from_slice(&(header.len() as u64).to_le_bytes());
    b.extend_from_slice(header);
    b.extend_from_slice(payload);
    b.extend_from_slice(&[0; 4]);
    rechecksum(&mut b);
    b
}

/// The fixture with its header changed by `f` (payload kept, checksum recomputed).
fn with_header(fx: &Fixture, f: impl FnOnce(&mut OperatorHeader)) -> Vec<u8> {
    let mut h = fx.header.clone();
    f(&mut h);
    let hb = bincode::serde::encode_to_vec(&h, header_config()).expect("header encodes");
    assemble(1, &hb, fx.payload())
}

/// A scratch folder of one test.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        Scratch {
            dir: tempfile::tempdir().expect("temp dir"),
        }
    }
    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// `read_operator_file`, failing the test (with the case named) if it panics.
fn load(path: &Path, case: &str) -> sph_op::Result<LoadedOperators> {
    catch_unwind(AssertUnwindSafe(|| read_operator_file(path)))
        .unwrap_or_else(|p| panic!("{case}: read_operator_file panicked: {}", panic_text(p)))
}

/// The reason of the `BadFile` error `r`, after checking that it names `path`.
fn bad_reason(path: &Path, r: sph_op::Result<LoadedOperators>, case: &str) -> String {
    match r {
        Ok(_) => panic!("{case}: the file loaded; expected it to be refused"),
        Err(e @ Error::BadFile { .. }) => {
            let text = e.to_string();
            let Error::BadFile { path: p, reason } = e else {
                unreachable!()
            };
            assert_eq!(
                p,
                path.display().to_string(),
                "{case}: error names the file"
            );
            assert!(
                text.starts_with(&path.display().to_string()),
                "{case}: message {text:?} starts with the file name"
            );
            reason
        }
        Err(e) => panic!("{case}: expected Error::BadFile, got {e:?}"),
    }
}

/// Writes `bytes`, reads them back and checks the refusal mentions every fragment.
fn expect_bad(s: &Scratch, case: &str, bytes: &[u8], fragments: &[&str]) -> String {
    let path = s.write("case.sphop", bytes);
    let reason = bad_reason(&path, load(&path, case), case);
    for f in fragments {
        assert!(reason.contains(f), "{case}: reason {reason:?} lacks {f:?}");
    }
    reason
}

#[test]
fn the_fixtures_are_valid_and_walk_to_the_checksum() {
    for fx in [fx1(), fx2()] {
        let s = Scratch::new();
        let p = s.write("ok.sphop", &fx.bytes);
        let l = load(&p, "valid").expect("valid file loads");
        assert_eq!(l.header, fx.header);
        assert_eq!(l.bytes, fx.bytes.len() as u64);
        assert_eq!(l.header.scene, fx.scene);
        let sets = l.model.arrangement.sets.len();
        assert_eq!(fx.fields.len(), sets * (fx.header.dim as usize + 1) + 6);
    }
    assert!(fx2().bytes.len() > 40_000, "2-D fixture is not trivial");
    // The allocation counter sees a read: it holds at least the arrays.
    let s = Scratch::new();
    let p = s.write("ok.sphop", &fx2().bytes);
    let (r, used) = peak::measure(|| load(&p, "valid 2-D"));
    assert!(r.is_ok());
    assert!(used > fx2().bytes.len(), "counted {used} bytes");
    assert!(used < READ_BUDGET, "a valid read takes {used} bytes");
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let s = Scratch::new();
    let p = s.dir.path().join("absent.sphop");
    match load(&p, "missing") {
        Err(e @ Error::Io { .. }) => {
            assert!(e.to_string().starts_with(&p.display().to_string()), "{e}");
        }
        other => panic!("missing file: {other:?}"),
    }
}

#[test]
fn an_empty_file_is_too_short() {
    let s = Scratch::new();
    expect_bad(&s, "empty", &[], &["0 bytes is too short", "operator file"]);
    expect_bad(&s, "magic only", b"SPHOP\0\r\n", &["8 bytes is too short"]);
}

/// What the reader must say about the fixture cut to `len` bytes. The last four
/// bytes of whatever is left are taken as the checksum, so the payload seen ends at
/// `len − 4`.
fn truncation_reason(fx: &Fixture, len: usize) -> Vec<String> {
    if len < 24 {
        return vec![format!("{len} bytes is too short")];
    }
    let end = len - 4;
    if end < 20 + fx.hlen {
        return vec![format!(
            "header length {} exceeds the {} bytes left",
            fx.hlen,
            len - 24
        )];
    }
    for f in &fx.fields {
        if end < f.data_at() {
            return vec![format!(
                "{}: truncated: the file ends inside the payload",
                f.name
            )];
        }
        if end < f.end() {
            return vec![
                format!(
                    "{}: array of {} elements needs more bytes than the",
                    f.name, f.count
                ),
                format!("{} left in the file", end - f.data_at()),
            ];
        }
    }
    unreachable!("cut at {len} of {}", fx.bytes.len())
}

fn check_truncation(s: &Scratch, fx: &Fixture, len: usize) {
    let case = format!("cut to {len} of {} bytes", fx.bytes.len());
    let want = truncation_reason(fx, len);
    let want: Vec<&str> = want.iter().map(String::as_str).collect();
    expect_bad(s, &case, &fx.bytes[..len], &want);
}

#[test]
fn truncation_at_every_section_boundary() {
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        let n = fx.bytes.len();
        // after the magic, the version, the header length; inside and after the header
        let mut cuts = vec![
            0,
            1,
            7,
            8,
            11,
            12,
            19,
            20,
            21,
            20 + fx.hlen / 2,
            20 + fx.hlen,
        ];
        for f in &fx.fields {
            // at, inside and after each length prefix; inside and after each array
            cuts.extend([f.len_at, f.len_at + 4, f.data_at()]);
            cuts.extend([f.data_at() + f.count * f.elem / 2, f.end()]);
        }
        // before the checksum and inside it
        cuts.extend([n - 4, n - 3, n - 1]);
        let mut all: Vec<usize> = cuts.iter().flat_map(|&c| [c, c + 1, c + 4]).collect();
        all.retain(|&c| c < n);
        all.sort_unstable();
        all.dedup();
        for len in all {
            check_truncation(&s, fx, len);
        }
    }
}

#[test]
fn truncation_at_every_offset_of_the_1d_file_and_random_offsets_of_the_2d_file() {
    use rand::{RngExt, SeedableRng};
    let s = Scratch::new();
    let fx = fx1();
    for len in 0..fx.bytes.len() {
        check_truncation(&s, fx, len);
    }
    let fx = fx2();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    for _ in 0..400 {
        check_truncation(&s, fx, rng.random_range(0..fx.bytes.len()));
    }
}

#[test]
fn wrong_magic_is_not_an_operator_file() {
    let s = Scratch::new();
    let fx = fx1();
    let mut b = fx.bytes.clone();
    b[0] = b'X';
    expect_bad(
        &s,
        "first byte",
        &b,
        &["not an sph-op operator file", "magic"],
    );
    // A text-mode transfer that turned CR LF into LF: the magic is built to show it.
    let mut lf = fx.bytes[..6].to_vec();
    lf.extend_from_slice(b"\n");
    lf.extend_from_slice(&fx.bytes[8..]);
    expect_bad(&s, "CRLF to LF", &lf, &["wrong magic"]);
    expect_bad(
        &s,
        "text",
        b"this is some text file, long enough to pass the size test\n",
        &["wrong magic"],
    );
    expect_bad(&s, "zeros", &[0; 64], &["wrong magic"]);
}

#[test]
fn format_versions_other_than_1_and_2_are_refused() {
    let s = Scratch::new();
    let fx = fx1();
    for v in [3u32, 7, u32::MAX] {
        let mut b = fx.bytes.clone();
        put_u32(&mut b, 8, v);
        rechecksum(&mut b);
        let r = expect_bad(
            &s,
            &format!("version {v}"),
            &b,
            &[
                &format!("format version {v} is not supported"),
                "newer sph-op",
            ],
        );
        assert!(r.contains("reads versions 1 to 2"), "{r}");
    }
    let mut b = fx.bytes.clone();
    put_u32(&mut b, 8, 0);
    rechecksum(&mut b);
    let r = expect_bad(&s, "version 0", &b, &["format version 0 is not supported"]);
    assert!(
        !r.contains("newer"),
        "version 0 is not from a newer sph-op: {r}"
    );
}

/// Flips `mask` into each byte at `positions` in place, reads, restores; returns the
/// reasons in order.
fn flip_each(fx: &Fixture, positions: &[usize], mask: u8) -> Vec<String> {
    let s = Scratch::new();
    let path = s.write("flip.sphop", &fx.bytes);
    let file = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    let mut out = Vec::with_capacity(positions.len());
    for &at in positions {
        let case = format!("byte {at} ^ {mask:#04x} of {}", fx.bytes.len());
        file.write_all_at(&[fx.bytes[at] ^ mask], at as u64)
            .unwrap();
        out.push(bad_reason(&path, load(&path, &case), &case));
        file.write_all_at(&[fx.bytes[at]], at as u64).unwrap();
    }
    out
}

#[test]
fn every_single_flipped_byte_is_rejected() {
    // The 1-D file: every byte with three masks; the 2-D file: every byte once.
    let fx = fx1();
    let all: Vec<usize> = (0..fx.bytes.len()).collect();
    for mask in [0x01, 0x80, 0xff] {
        let reasons = flip_each(fx, &all, mask);
        let n = fx.bytes.len();
        for (at, r) in reasons.iter().enumerate() {
            let want = match at {
                0..=7 => "wrong magic",
                8..=11 => "format version",
                _ if at >= n - 4 => "checksum mismatch",
                _ => "",
            };
            assert!(
                r.contains(want),
                "byte {at} ^ {mask:#x}: {r:?} lacks {want:?}"
            );
        }
        // A flip in an element of a value array that keeps it a positive finite
        // number is only visible to the checksum.
        let data = fx.field("C_EH data");
        let at = data.data_at() + 3;
        assert!(reasons[at].contains("checksum mismatch"), "{}", reasons[at]);
    }
    let fx = fx2();
    let all: Vec<usize> = (0..fx.bytes.len()).collect();
    let reasons = flip_each(fx, &all, 0x10);
    assert_eq!(reasons.len(), fx.bytes.len());
}

#[test]
fn a_header_length_beyond_the_file_is_refused_fast() {
    let s = Scratch::new();
    let fx = fx2();
    let n = fx.bytes.len() as u64;
    for hlen in [
        n - 20 - 4 + 1,
        n,
        64 << 20,
        (64 << 20) + 1,
        1 << 60,
        u64::MAX,
    ] {
        let mut b = fx.bytes.clone();
        put_u64(&mut b, 12, hlen);
        rechecksum(&mut b);
        let path = s.write("hlen.sphop", &b);
        let case = format!("header length {hlen}");
        let (r, used) = peak::measure(|| load(&path, &case));
        let reason = bad_reason(&path, r, &case);
        let want = format!("header length {hlen} exceeds the {} bytes left", n - 24);
        assert!(reason.contains(&want), "{case}: {reason:?}");
        assert!(used < READ_BUDGET, "{case}: {used} bytes allocated");
    }
}

#[test]
fn an_array_length_of_2_pow_60_is_refused_without_allocating() {
    let s = Scratch::new();
    let huge: u64 = 1 << 60;
    for fx in [fx1(), fx2()] {
        // The prefix alone: it disagrees with the header.
        for f in &fx.fields {
            let mut b = fx.bytes.clone();
            put_u64(&mut b, f.len_at, huge);
            rechecksum(&mut b);
            let path = s.write("huge.sphop", &b);
            let (r, used) = peak::measure(|| load(&path, &f.name));
            let asked = peak::largest_request();
            let reason = bad_reason(&path, r, &f.name);
            let want = format!(
                "{}: array claims {huge} elements where the header says {}",
                f.name, f.count
            );
            assert!(reason.contains(&want), "{reason:?} lacks {want:?}");
            assert!(used < READ_BUDGET, "{}: {used} bytes allocated", f.name);
            // Refused from the lengths alone: no request for the claimed array was
            // made, not even one that failed.
            assert!(
                asked < READ_BUDGET,
                "{}: a {asked}-byte allocation was requested",
                f.name
            );
        }
        // Header and prefix agree: the size check against the bytes left must refuse
        // it before allocating 8 EiB.
        // (nnz is a fixed-width u64, so the header keeps its length and the arrays
        // their offsets.)
        let mut b = with_header(fx, |h| h.matrices[0].nnz = huge);
        let f = fx.field("C_EH indices");
        put_u64(&mut b, f.len_at, huge);
        rechecksum(&mut b);
        let path = s.write("huge_nnz.sphop", &b);
        let (r, used) = peak::measure(|| load(&path, "nnz 2^60"));
        let asked = peak::largest_request();
        let reason = bad_reason(&path, r, "nnz 2^60");
        let left = fx.bytes.len() - 4 - f.data_at();
        for want in [
            format!("C_EH indices: array of {huge} elements needs more bytes than the"),
            format!("the {left} left in the file"),
        ] {
            assert!(reason.contains(&want), "{reason:?} lacks {want:?}");
        }
        assert!(used < READ_BUDGET, "nnz 2^60: {used} bytes allocated");
        assert!(
            asked < READ_BUDGET,
            "nnz 2^60: a {asked}-byte allocation was requested"
        );
    }
    // An extra particle set no component uses, of 2^60 particles.
    let fx = fx1();
    let mut h = fx.header.clone();
    h.set_sizes.push(huge);
    let hb = bincode::serde::encode_to_vec(&h, header_config()).unwrap();
    let first = fx
        .fields
        .iter()
        .position(|f| f.name.starts_with("C_EH"))
        .unwrap();
    let split = fx.fields[first].len_at - 20 - fx.hlen;
    let mut payload = fx.payload()[..split].to_vec();
    payload.extend_from_slice(&huge.to_le_bytes());
    payload.extend_from_slice(&fx.payload()[split..]);
    let b = assemble(1, &hb, &payload);
    let path = s.write("huge_set.sphop", &b);
    let (r, used) = peak::measure(|| load(&path, "set of 2^60"));
    let asked = peak::largest_request();
    let reason = bad_reason(&path, r, "set of 2^60");
    assert!(
        reason.contains(&format!(
            "particle set 2, axis 0: array of {huge} elements needs more bytes than the"
        )),
        "{reason:?}"
    );
    assert!(used < READ_BUDGET, "set of 2^60: {used} bytes allocated");
    assert!(
        asked < READ_BUDGET,
        "set of 2^60: a {asked}-byte allocation was requested"
    );
}

/// Index `k` of the stored index array `name` (u32).
fn index_at(fx: &Fixture, name: &str, k: usize) -> usize {
    fx.field(name).data_at() + 4 * k
}

/// The first row of matrix `m` with at least two entries: (row start, row end).
fn row_with_two(fx: &Fixture, m: &str) -> (usize, usize) {
    let ptr = fx.indptr(&format!("{m} indptr"));
    ptr.windows(2)
        .map(|w| (w[0] as usize, w[1] as usize))
        .find(|(a, b)| b - a >= 2)
        .expect("a row with two entries")
}

#[test]
fn indices_out_of_range_are_refused_by_the_structure_check() {
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        for (m, cols) in [
            ("C_EH", fx.header.matrices[0].cols),
            ("C_HE", fx.header.matrices[1].cols),
        ] {
            // the last entry of a row is its largest index
            let (_, end) = row_with_two(fx, m);
            for bad in [cols as u32, cols as u32 + 1, u32::MAX] {
                let mut b = fx.bytes.clone();
                put_u32(&mut b, index_at(fx, &format!("{m} indices"), end - 1), bad);
                rechecksum(&mut b);
                expect_bad(
                    &s,
                    &format!("{m} index {bad}"),
                    &b,
                    &[&format!("{m}: invalid CSR structure"), "out of range"],
                );
            }
        }
    }
}

#[test]
fn unsorted_or_repeated_indices_are_refused_by_the_structure_check() {
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        for m in ["C_EH", "C_HE"] {
            let (start, _) = row_with_two(fx, m);
            let name = format!("{m} indices");
            let (i0, i1) = (index_at(fx, &name, start), index_at(fx, &name, start + 1));
            let (a, c) = (fx.u32_at(i0), fx.u32_at(i1));
            let mut swapped = fx.bytes.clone();
            put_u32(&mut swapped, i0, c);
            put_u32(&mut swapped, i1, a);
            rechecksum(&mut swapped);
            expect_bad(
                &s,
                "swapped",
                &swapped,
                &[&format!("{m}: invalid CSR structure"), "unsorted"],
            );
            let mut repeated = fx.bytes.clone();
            put_u32(&mut repeated, i1, a);
            rechecksum(&mut repeated);
            expect_bad(
                &s,
                "repeated",
                &repeated,
                &[&format!("{m}: invalid CSR structure"), "unsorted"],
            );
        }
    }
}

#[test]
fn inconsistent_row_pointers_are_refused() {
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        for m in ["C_EH", "C_HE"] {
            let name = format!("{m} indptr");
            let f = fx.field(&name);
            let ptr = fx.indptr(&name);
            let nnz = *ptr.last().unwrap();
            let at = |k: usize| f.data_at() + 8 * k;
            // decreasing
            let k = ptr.windows(2).position(|w| w[1] > w[0]).unwrap() + 1;
            let mut b = fx.bytes.clone();
            put_u64(&mut b, at(k), ptr[k - 1] - 1);
            rechecksum(&mut b);
            expect_bad(
                &s,
                "decreasing indptr",
                &b,
                &[&format!("{m}: invalid CSR structure")],
            );
            // last entry is not the number of nonzeros
            for last in [nnz - 1, nnz + 1, u64::MAX] {
                let mut b = fx.bytes.clone();
                put_u64(&mut b, at(ptr.len() - 1), last);
                rechecksum(&mut b);
                expect_bad(
                    &s,
                    &format!("indptr last {last}"),
                    &b,
                    &[&format!("{m}: invalid CSR structure")],
                );
            }
            // every entry shifted by one: the rows keep their lengths, but the first
            // row no longer starts at the first stored entry
            let mut b = fx.bytes.clone();
            for (k, &p) in ptr.iter().enumerate() {
                put_u64(&mut b, at(k), p + 1);
            }
            rechecksum(&mut b);
            expect_bad(
                &s,
                "indptr not starting at 0",
                &b,
                &[&format!(
                    "{m}: invalid CSR structure: indptr starts at 1, not 0"
                )],
            );
        }
    }
}

#[test]
fn non_finite_numbers_and_bad_volumes_are_refused() {
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        let f64_at = |name: &str, k: usize| fx.field(name).data_at() + 8 * k;
        for (m, v) in [
            ("C_EH", f64::NAN),
            ("C_HE", f64::INFINITY),
            ("C_EH", f64::NEG_INFINITY),
        ] {
            let mut b = fx.bytes.clone();
            let k = fx.field(&format!("{m} data")).count / 2;
            put_u64(&mut b, f64_at(&format!("{m} data"), k), v.to_bits());
            rechecksum(&mut b);
            expect_bad(
                &s,
                &format!("{m} data {v}"),
                &b,
                &[&format!("{m}: non-finite value")],
            );
        }
        for axis in 0..fx.header.dim {
            for v in [f64::NAN, f64::INFINITY] {
                let name = format!("particle set 1, axis {axis}");
                let mut b = fx.bytes.clone();
                put_u64(&mut b, f64_at(&name, 0), v.to_bits());
                rechecksum(&mut b);
                expect_bad(&s, &name, &b, &[&format!("{name}: non-finite coordinate")]);
            }
        }
        for v in [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut b = fx.bytes.clone();
            put_u64(
                &mut b,
                f64_at("particle set 0, volumes", 3),
                f64::to_bits(v),
            );
            rechecksum(&mut b);
            expect_bad(
                &s,
                &format!("volume {v}"),
                &b,
                &["particle set 0: a volume is not a positive number"],
            );
        }
        // A NaN without re-checksumming is refused too (by whichever check comes first).
        let mut b = fx.bytes.clone();
        put_u64(&mut b, f64_at("C_HE data", 0), f64::NAN.to_bits());
        expect_bad(&s, "NaN, stale checksum", &b, &["C_HE: non-finite value"]);
    }
}

#[test]
fn trailing_bytes_after_the_checksum_are_refused() {
    let s = Scratch::new();
    let fx = fx2();
    for extra in [1usize, 3, 4, 5, 1000] {
        let mut b = fx.bytes.clone();
        b.extend(std::iter::repeat_n(0xa5, extra));
        expect_bad(
            &s,
            &format!("{extra} bytes appended"),
            &b,
            &[&format!("{extra} unexpected bytes after the payload")],
        );
        // also with a checksum that covers them
        let mut b = fx.bytes.clone();
        b.extend(std::iter::repeat_n(0x00, extra));
        rechecksum(&mut b);
        expect_bad(
            &s,
            &format!("{extra} bytes appended, re-checksummed"),
            &b,
            &[&format!("{extra} unexpected bytes after the payload")],
        );
    }
}

#[test]
fn inconsistent_headers_are_refused() {
    type Edit = fn(&mut OperatorHeader);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "dim",
            |h| h.dim = 3,
            "dimension 3 does not match polarization",
        ),
        (
            "dt NaN",
            |h| h.dt = f64::NAN,
            "dt = NaN is not a positive number",
        ),
        ("dt 0", |h| h.dt = 0.0, "dt = 0 is not a positive number"),
        (
            "dx inf",
            |h| h.dx = f64::INFINITY,
            "dx = inf is not a positive number",
        ),
        ("eps", |h| h.eps = -1.0, "eps = -1 is not a positive number"),
        (
            "mu",
            |h| h.mu = f64::NAN,
            "mu = NaN is not a positive number",
        ),
        ("b", |h| h.b = 0.0, "b = 0 is not a positive number"),
        ("dt_max 0", |h| h.dt_max = 0.0, "dt_max"),
        ("dt_max NaN", |h| h.dt_max = f64::NAN, "dt_max"),
        ("dt_max inf", |h| h.dt_max = f64::INFINITY, "dt_max"),
        ("b_over_dx NaN", |h| h.b_over_dx = f64::NAN, "b_over_dx"),
        (
            "b_over_dx tiny",
            |h| h.b_over_dx = 5e-324,
            "is not b_over_dx · dx",
        ),
        ("b inconsistent", |h| h.b *= 2.0, "is not b_over_dx · dx"),
        ("b_over_dx negative", |h| h.b_over_dx = -0.9, "b_over_dx"),
        ("sigma NaN", |h| h.sigma = f64::NAN, "sigma"),
        ("no sets", |h| h.set_sizes.clear(), "0 particle sets"),
        (
            "seven sets",
            |h| h.set_sizes = vec![1; 7],
            "7 particle sets",
        ),
        ("empty set", |h| h.set_sizes[0] = 0, "header"),
        (
            "component set",
            |h| h.component_set[0].1 = 9,
            "component → set map",
        ),
        (
            "component missing",
            |h| {
                h.component_set.pop();
            },
            "component → set map",
        ),
        (
            "block offset",
            |h| h.e_blocks[0].offset = 1,
            "does not tile",
        ),
        ("block length", |h| h.e_blocks[0].len += 1, "does not tile"),
        ("block set", |h| h.e_blocks[0].set = 1, "does not tile"),
        (
            "blocks missing",
            |h| h.h_blocks.clear(),
            "wrong number of component blocks",
        ),
        (
            "one matrix",
            |h| {
                h.matrices.pop();
            },
            "1 matrices (expected C_EH and C_HE)",
        ),
        (
            "rows",
            |h| h.matrices[0].rows += 1,
            "matrix shapes do not match",
        ),
        (
            "cols",
            |h| h.matrices[1].cols -= 1,
            "matrix shapes do not match",
        ),
        (
            "nnz",
            |h| h.matrices[0].nnz += 1,
            "C_EH indices: array claims",
        ),
        (
            "kernel",
            |h| h.kernel = "septic".into(),
            "unknown kernel `septic`",
        ),
        (
            "gaussian sigma 0",
            |h| {
                h.kernel = "gaussian".into();
                h.sigma = 0.0
            },
            "sigma",
        ),
    ];
    let s = Scratch::new();
    for fx in [fx1(), fx2()] {
        for (case, edit, want) in &cases {
            let b = with_header(fx, *edit);
            expect_bad(&s, case, &b, &[want]);
        }
        // TEz whose two E blocks of 2^63 entries sum to 2^64: the E length wraps to 0
        // unless the sum is checked; refused either way, and no arithmetic panic.
        let b = with_header(fx, |h| {
            use sph_op::maxwell::ComponentBlock;
            use sph_op::particles::{Component, Polarization};
            let big = 1usize << 63;
            let hz = h.set_sizes[0];
            h.polarization = Polarization::TEz;
            h.layout = Some(sph_op::particles::Layout::Yee);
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
            h.matrices[0].rows = 0;
            h.matrices[0].cols = hz;
            h.matrices[1].rows = hz;
            h.matrices[1].cols = 0;
        });
        expect_bad(
            &s,
            "overflowing blocks",
            &b,
            &["header: block of Ey does not tile its vector"],
        );
    }
}

#[test]
fn malformed_header_bytes_are_refused() {
    let s = Scratch::new();
    let fx = fx1();
    let hb = bincode::serde::encode_to_vec(&fx.header, header_config()).unwrap();
    // trailing bytes inside the declared header
    let mut longer = hb.clone();
    longer.extend_from_slice(&[0; 8]);
    expect_bad(
        &s,
        "header trailing bytes",
        &assemble(1, &longer, fx.payload()),
        &["malformed header: trailing bytes"],
    );
    // cut short inside the declared header
    expect_bad(
        &s,
        "header cut",
        &assemble(1, &hb[..hb.len() / 2], fx.payload()),
        &["malformed header"],
    );
    // garbage
    expect_bad(
        &s,
        "header garbage",
        &assemble(1, &[0xff; 300], fx.payload()),
        &["malformed header"],
    );
    // an enum tag out of range (polarization is a u32 variant index)
    let mut h = fx.header.clone();
    h.scene.clear();
    let hb = bincode::serde::encode_to_vec(&h, header_config()).unwrap();
    assert_eq!(
        &hb[hb.len() - 8..],
        &[0; 8],
        "the scene's length ends the header"
    );
    // The scene string claims far more bytes than the header holds. bincode checks the
    // claim against its 64 MiB limit; under the limit it allocates the claim (zeroed,
    // untouched) before finding the header too short.
    for (claim, budget) in [
        (1u64 << 40, READ_BUDGET),
        (u64::MAX, READ_BUDGET),
        (60 << 20, (64 << 20) + READ_BUDGET),
    ] {
        let mut hb = hb.clone();
        let at = hb.len() - 8;
        put_u64(&mut hb, at, claim);
        let path = s.write("claim.sphop", &assemble(1, &hb, fx.payload()));
        let case = format!("scene claims {claim} bytes");
        let (r, used) = peak::measure(|| load(&path, &case));
        let reason = bad_reason(&path, r, &case);
        assert!(reason.contains("malformed header"), "{case}: {reason}");
        assert!(used < budget, "{case}: {used} bytes allocated");
    }
}

/// Files in `tests/data/bad_ops/` and a fragment each refusal must contain.
const CORPUS: &[(&str, &str)] = &[
    ("empty.sphop", "0 bytes is too short"),
    ("magic_only.sphop", "8 bytes is too short"),
    ("wrong_magic.sphop", "wrong magic"),
    ("crlf_to_lf.sphop", "wrong magic"),
    ("version_3.sphop", "newer sph-op"),
    ("version_0.sphop", "format version 0"),
    ("truncated_in_header.sphop", "header length"),
    ("truncated_in_payload.sphop", "needs more bytes than the"),
    ("checksum_missing.sphop", "needs more bytes than the"),
    ("flipped_byte.sphop", "checksum mismatch"),
    ("header_length_huge.sphop", "exceeds the"),
    (
        "array_length_2pow60.sphop",
        "array claims 1152921504606846976 elements",
    ),
    ("nnz_2pow60.sphop", "needs more bytes than the"),
    ("index_out_of_range.sphop", "C_EH: invalid CSR structure"),
    ("unsorted_indices.sphop", "C_HE: invalid CSR structure"),
    (
        "indptr_shifted.sphop",
        "C_EH: invalid CSR structure: indptr starts at 1, not 0",
    ),
    ("nan_data.sphop", "C_EH: non-finite value"),
    ("zero_volume.sphop", "a volume is not a positive number"),
    (
        "trailing_garbage.sphop",
        "unexpected bytes after the payload",
    ),
    ("header_garbage.sphop", "malformed header"),
    (
        "dt_max_infinite.sphop",
        "dt_max = inf is not a positive number",
    ),
    ("b_inconsistent.sphop", "is not b_over_dx · dx"),
    (
        "gaussian_sigma_zero.sphop",
        "gaussian sigma must be a positive number",
    ),
    (
        "blocks_overflow.sphop",
        "block of Ey does not tile its vector",
    ),
];

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_ops")
}

#[test]
fn every_file_of_the_bad_ops_corpus_is_refused() {
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(corpus_dir()).expect("tests/data/bad_ops exists") {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name == "README.md" {
            continue;
        }
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(
            size < 50_000,
            "{name}: {size} bytes (corpus files stay small)"
        );
        let reason = bad_reason(&path, load(&path, &name), &name);
        if let Some((_, want)) = CORPUS.iter().find(|(n, _)| *n == name) {
            assert!(reason.contains(want), "{name}: {reason:?} lacks {want:?}");
        }
        seen.push(name);
    }
    for (name, _) in CORPUS {
        assert!(
            seen.iter().any(|n| n == name),
            "corpus file {name} is missing"
        );
    }
    let readme = std::fs::read_to_string(corpus_dir().join("README.md")).expect("README.md");
    for name in &seen {
        assert!(
            readme.contains(name.as_str()),
            "README.md does not describe {name}"
        );
    }
}

fn sph_op(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .expect("run sph-op")
}

/// Exit code 2, exactly one `error: ` line on stderr that names `file`, nothing on
/// stdout, no panic.
fn assert_cli_refusal(o: &Output, what: &str, file: &Path) {
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        !err.contains("panicked") && !out.contains("panicked"),
        "{what}: {err}"
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: status {:?}, stderr {err}",
        o.status
    );
    assert_eq!(
        err.lines().count(),
        1,
        "{what}: stderr is one line: {err:?}"
    );
    assert!(err.starts_with("error: "), "{what}: {err:?}");
    assert!(
        err.contains(&file.display().to_string()),
        "{what}: {err:?} does not name the file"
    );
    assert!(out.is_empty(), "{what}: stdout {out:?}");
}

fn entries(dir: &Path) -> Vec<PathBuf> {
    match std::fs::read_dir(dir) {
        Ok(rd) => rd.map(|e| e.unwrap().path()).collect(),
        Err(_) => Vec::new(),
    }
}

#[test]
fn the_cli_refuses_bad_files_with_exit_code_2_and_one_error_line() {
    let s = Scratch::new();
    // A good file works (so the refusals below are about the files).
    let good = s.write("good.sphop", &fx1().bytes);
    let o = sph_op(&[&"check", &good]);
    assert!(
        o.status.success(),
        "check good: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let run_dir = s.dir.path().join("run_good");
    let o = sph_op(&[&"step", &"-q", &"--ops", &good, &"-o", &run_dir]);
    assert!(
        o.status.success(),
        "step good: {}",
        String::from_utf8_lossy(&o.stderr)
    );

    let mut files: Vec<PathBuf> = CORPUS.iter().map(|(n, _)| corpus_dir().join(n)).collect();
    files.push(s.dir.path().join("does_not_exist.sphop"));
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let o = sph_op(&[&"check", file]);
        assert_cli_refusal(&o, &format!("check {name}"), file);

        let out = s.dir.path().join(format!("export_{name}"));
        std::fs::create_dir_all(&out).unwrap();
        let o = sph_op(&[&"export", file, &"--format", &"npz", &"-o", &out]);
        assert_cli_refusal(&o, &format!("export {name}"), file);
        assert!(
            entries(&out).is_empty(),
            "export {name} wrote {:?}",
            entries(&out)
        );
        let absent = s.dir.path().join(format!("export_new_{name}"));
        let o = sph_op(&[&"export", file, &"--format", &"mtx", &"-o", &absent]);
        assert_cli_refusal(&o, &format!("export mtx {name}"), file);
        assert!(!absent.exists(), "export {name} created its output folder");

        let run = s.dir.path().join(format!("step_{name}"));
        let o = sph_op(&[&"step", &"--ops", file, &"-o", &run]);
        assert_cli_refusal(&o, &format!("step --ops {name}"), file);
        assert!(
            entries(&run).is_empty(),
            "step --ops {name} wrote {:?}",
            entries(&run)
        );
    }
}

/// A consistent 1-D file whose two particle sets are empty (0 × 0 operators).
fn empty_sets_file(fx: &Fixture) -> Vec<u8> {
    let mut h = fx.header.clone();
    h.set_sizes = vec![0, 0];
    for blk in h.e_blocks.iter_mut().chain(h.h_blocks.iter_mut()) {
        blk.len = 0;
    }
    for m in h.matrices.iter_mut() {
        (m.rows, m.cols, m.nnz) = (0, 0, 0);
    }
    let mut payload = Vec::new();
    for v in [0u64, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0] {
        // 4 empty particle arrays; per matrix indptr [0], no indices, no data
        payload.extend_from_slice(&v.to_le_bytes());
    }
    let hb = bincode::serde::encode_to_vec(&h, header_config()).unwrap();
    assemble(1, &hb, &payload)
}

#[test]
fn a_degenerate_but_consistent_file_does_not_panic_the_reader_or_the_cli() {
    let s = Scratch::new();
    let fx = fx1();
    let path = s.write("empty_sets.sphop", &empty_sets_file(fx));
    if let Ok(l) = load(&path, "empty sets") {
        assert_eq!(l.model.operators.nnz(), 0);
        assert!(l.model.arrangement.sets.iter().all(|s| s.is_empty()));
    }
    let out = s.dir.path().join("export");
    let run = s.dir.path().join("run");
    let commands: [Vec<&dyn AsRef<std::ffi::OsStr>>; 3] = [
        vec![&"check", &path],
        vec![&"export", &path, &"--format", &"npz", &"-o", &out],
        vec![&"step", &"-q", &"--ops", &path, &"-o", &run],
    ];
    for args in &commands {
        let o = sph_op(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            matches!(o.status.code(), Some(0) | Some(2)),
            "{:?}: {err}",
            o.status
        );
    }
}

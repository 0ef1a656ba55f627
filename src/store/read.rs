//! Reading and validating an operator file.

use super::format::{OperatorHeader, FORMAT_VERSION, MAGIC};
use super::wire::{decode_header, CrcReader, MAX_HEADER_BYTES};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::maxwell::{ComponentBlock, CurlOperators, Medium};
use crate::model::Model;
use crate::operator::SparseMatrix;
use crate::particles::{Arrangement, ParticleSet};
use crate::stepper::StabilityEstimate;
use std::io::{BufReader, Read};
use std::path::Path;

// The payload is the in-memory representation of little-endian 64-bit machines.
const _: () = assert!(cfg!(target_endian = "little") && usize::BITS == 64);

/// An operator file read back.
#[derive(Debug, Clone)]
pub struct LoadedOperators {
    /// Its header.
    pub header: OperatorHeader,
    /// The model (particles, operators with `header.dt` folded in, dt_max).
    pub model: Model,
    /// File size in bytes.
    pub bytes: u64,
}

/// Reads `path`, verifying magic, version, every length (against the file size,
/// before allocating), the checksum, the CSR structure and that every number is
/// finite. Errors name the file and what is wrong.
pub fn read_operator_file(path: &Path) -> Result<LoadedOperators> {
    let t0 = std::time::Instant::now();
    let bad = |reason: String| Error::bad_file(path, reason);
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let minimum = (MAGIC.len() + 4 + 8 + 4) as u64;
    if size < minimum {
        return Err(bad(format!(
            "{size} bytes is too short to be an sph-op operator file (at least {minimum})"
        )));
    }
    let mut r = BufReader::with_capacity(1 << 20, file);
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic).map_err(|e| Error::io(path, e))?;
    if magic != MAGIC {
        return Err(bad("not an sph-op operator file (wrong magic bytes)".into()));
    }
    let mut cr = CrcReader::new(r, size - MAGIC.len() as u64 - 4);
    let mut word = [0u8; 4];
    cr.take(&mut word)
        .map_err(|_| bad("truncated before the version".into()))?;
    let version = u32::from_le_bytes(word);
    if version == 0 || version > FORMAT_VERSION {
        return Err(bad(format!(
            "format version {version} is not supported by this build (reads versions \
             1 to {FORMAT_VERSION}{})",
            if version > FORMAT_VERSION {
                "; the file was written by a newer sph-op"
            } else {
                ""
            }
        )));
    }
    let mut long = [0u8; 8];
    cr.take(&mut long)
        .map_err(|_| bad("truncated before the header".into()))?;
    let hlen = u64::from_le_bytes(long);
    if hlen > MAX_HEADER_BYTES as u64 || hlen > cr.remaining {
        return Err(bad(format!(
            "header length {hlen} exceeds the {} bytes left in the file",
            cr.remaining
        )));
    }
    let mut hbytes = vec![0u8; hlen as usize];
    cr.take(&mut hbytes)
        .map_err(|_| bad("truncated inside the header".into()))?;
    let (header, used): (OperatorHeader, usize) =
        decode_header(&hbytes).map_err(|e| bad(format!("malformed header: {e}")))?;
    if used != hbytes.len() {
        return Err(bad("malformed header: trailing bytes".into()));
    }
    check_header(&header).map_err(bad)?;

    let dim = header.dim as usize;
    let mut sets = Vec::new();
    for (k, &n) in header.set_sizes.iter().enumerate() {
        let mut coords = Vec::new();
        for a in 0..dim {
            let c: Vec<f64> = cr
                .take_array(n)
                .map_err(|e| bad(format!("particle set {k}, axis {a}: {e}")))?;
            if c.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "particle set {k}, axis {a}: non-finite coordinate"
                )));
            }
            coords.push(c);
        }
        let vol: Vec<f64> = cr
            .take_array(n)
            .map_err(|e| bad(format!("particle set {k}, volumes: {e}")))?;
        if vol.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad(format!(
                "particle set {k}: a volume is not a positive number"
            )));
        }
        sets.push(ParticleSet::new(coords, vol));
    }
    let mut mats = Vec::new();
    for m in &header.matrices {
        let ptr: Vec<usize> = cr
            .take_array(m.rows + 1)
            .map_err(|e| bad(format!("{} indptr: {e}", m.name)))?;
        // sprs accepts an indptr that starts above 0 (a view into a larger matrix), but
        // the SpMV and the exporters index the arrays with the raw entries.
        if let Some(&first) = ptr.first().filter(|&&p| p != 0) {
            return Err(bad(format!(
                "{}: invalid CSR structure: indptr starts at {first}, not 0",
                m.name
            )));
        }
        let idx: Vec<u32> = cr
            .take_array(m.nnz)
            .map_err(|e| bad(format!("{} indices: {e}", m.name)))?;
        let val: Vec<f64> = cr
            .take_array(m.nnz)
            .map_err(|e| bad(format!("{} data: {e}", m.name)))?;
        if val.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!("{}: non-finite value", m.name)));
        }
        let mat = SparseMatrix::try_new((m.rows as usize, m.cols as usize), ptr, idx, val)
            .map_err(|(_, _, _, e)| bad(format!("{}: invalid CSR structure: {e}", m.name)))?;
        mats.push(mat);
    }
    let mut file_order = Vec::new();
    if version >= 2 {
        for (k, &n) in header.set_sizes.iter().enumerate() {
            let order: Option<Vec<u64>> = cr
                .take_optional_array(n)
                .map_err(|e| bad(format!("particle set {k}, order given: {e}")))?;
            let order = match order {
                Some(o) => Some(permutation(&o).ok_or_else(|| {
                    bad(format!(
                        "particle set {k}: the order given is not a permutation of its {n} \
                         particles"
                    ))
                })?),
                None => None,
            };
            file_order.push(order);
        }
    }
    if cr.remaining != 0 {
        return Err(bad(format!(
            "{} unexpected bytes after the payload",
            cr.remaining
        )));
    }
    let computed = cr.crc.clone().finalize();
    let mut inner = cr.into_inner();
    let mut trailer = [0u8; 4];
    inner
        .read_exact(&mut trailer)
        .map_err(|_| bad("truncated: checksum missing".into()))?;
    if u32::from_le_bytes(trailer) != computed {
        return Err(bad(
            "checksum mismatch: the file is damaged (a byte differs from what was written)".into(),
        ));
    }

    // Only the Gaussian reads sigma; a Gaussian's must be valid as stored.
    let kernel = KernelKind::parse(&header.kernel, header.sigma, "kernel")
        .map_err(|e| bad(format!("header: {e}")))?;
    let c_he = mats.pop().expect("two matrices");
    let c_eh = mats.pop().expect("two matrices");
    let arrangement = Arrangement {
        polarization: header.polarization,
        layout: header.layout,
        dx: header.dx,
        sets,
        component_set: header
            .component_set
            .iter()
            .map(|&(c, s)| (c, s as usize))
            .collect(),
        periodicity: Default::default(),
        file_order,
        lattice_sites: Vec::new(),
    };
    let operators = CurlOperators {
        polarization: header.polarization,
        e_blocks: header.e_blocks.clone(),
        h_blocks: header.h_blocks.clone(),
        c_eh,
        c_he,
        dt: header.dt,
    };
    let model = Model {
        arrangement,
        kernel,
        b_over_dx: header.b_over_dx,
        medium: Medium {
            eps: header.eps,
            mu: header.mu,
        },
        operators,
        report: None,
        stability: StabilityEstimate {
            dt_max: header.dt_max,
            lambda_max: f64::NAN,
            iterations: 0,
            method: "stored",
            skew_defect: f64::NAN,
            seconds: 0.0,
        },
        global_correction: None,
        walls: None,
        build_seconds: t0.elapsed().as_secs_f64(),
        materials: None,
    };
    Ok(LoadedOperators {
        header,
        model,
        bytes: size,
    })
}

/// `order` as indices when it holds every index below its length exactly once.
fn permutation(order: &[u64]) -> Option<Vec<usize>> {
    let n = order.len();
    let mut seen = vec![false; n];
    for &i in order {
        let slot = seen.get_mut(usize::try_from(i).ok()?)?;
        if *slot {
            return None;
        }
        *slot = true;
    }
    Some(order.iter().map(|&i| i as usize).collect())
}

/// Consistency of the header's own fields (shapes, block tiling, numbers).
fn check_header(h: &OperatorHeader) -> std::result::Result<(), String> {
    let dim = h.dim as usize;
    if dim != h.polarization.dim() {
        return Err(format!(
            "header: dimension {dim} does not match polarization {}",
            h.polarization.name()
        ));
    }
    for (name, v) in [
        ("b", h.b),
        ("b_over_dx", h.b_over_dx),
        ("dx", h.dx),
        ("dt", h.dt),
        ("dt_max", h.dt_max),
        ("eps", h.eps),
        ("mu", h.mu),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("header: {name} = {v} is not a positive number"));
        }
    }
    // The model derives b from these two, as the writer did.
    if h.b != h.b_over_dx * h.dx {
        return Err(format!(
            "header: b = {} is not b_over_dx · dx = {}",
            h.b,
            h.b_over_dx * h.dx
        ));
    }
    if !(h.sigma.is_finite() && h.sigma >= 0.0) {
        return Err(format!("header: sigma = {} is not a number ≥ 0", h.sigma));
    }
    if h.set_sizes.is_empty() || h.set_sizes.len() > 6 {
        return Err(format!("header: {} particle sets", h.set_sizes.len()));
    }
    let expected_components =
        h.polarization.e_components().len() + h.polarization.h_components().len();
    if h.component_set.len() != expected_components
        || h.component_set
            .iter()
            .any(|&(_, s)| s as usize >= h.set_sizes.len())
    {
        return Err("header: component → set map does not fit the particle sets".into());
    }
    let tile = |blocks: &[ComponentBlock],
                comps: &[crate::particles::Component]|
     -> std::result::Result<u64, String> {
        if blocks.len() != comps.len() {
            return Err("header: wrong number of component blocks".into());
        }
        let mut offset = 0usize;
        for (b, c) in blocks.iter().zip(comps) {
            let set_ok = h
                .component_set
                .iter()
                .any(|&(k, s)| k == b.component && s as usize == b.set);
            let size = h.set_sizes.get(b.set).copied().unwrap_or(u64::MAX);
            // checked: block lengths come from the file and may overflow the sum
            let next = offset.checked_add(b.len);
            if b.component != *c
                || !set_ok
                || b.offset != offset
                || b.len as u64 != size
                || next.is_none()
            {
                return Err(format!(
                    "header: block of {} does not tile its vector",
                    c.name()
                ));
            }
            offset = next.unwrap_or(offset);
        }
        Ok(offset as u64)
    };
    let e_len = tile(&h.e_blocks, h.polarization.e_components())?;
    let h_len = tile(&h.h_blocks, h.polarization.h_components())?;
    if h.matrices.len() != 2 {
        return Err(format!(
            "header: {} matrices (expected C_EH and C_HE)",
            h.matrices.len()
        ));
    }
    let (a, b) = (&h.matrices[0], &h.matrices[1]);
    if (a.rows, a.cols, b.rows, b.cols) != (e_len, h_len, h_len, e_len) {
        return Err("header: matrix shapes do not match the field vectors".into());
    }
    if a.cols > u32::MAX as u64 || b.cols > u32::MAX as u64 {
        return Err("header: more columns than 32-bit indices address".into());
    }
    Ok(())
}

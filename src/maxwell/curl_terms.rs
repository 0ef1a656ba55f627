//! The terms of the curl equations per polarization, with signs from the PDEs.

use crate::particles::{Component, Polarization};

/// One term `sign · ∂_axis (source)` of the update of `target`.
///
/// E updates read `∂E_t/∂t = (1/ε) Σ sign · ∂_axis H_s` and H updates
/// `∂H_t/∂t = (1/μ) Σ sign · ∂_axis E_s`. The signs are those of the PDEs (paper eqs.
/// 11 and 12), not of the printed discrete updates (13)–(14), which use the
/// source-gradient convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurlTerm {
    /// Updated component.
    pub target: Component,
    /// Differentiated component.
    pub source: Component,
    /// Axis of the derivative (0 = x, or z in 1-D; 1 = y; 2 = z).
    pub axis: usize,
    /// +1 or −1.
    pub sign: i8,
}

const fn term(target: Component, source: Component, axis: usize, sign: i8) -> CurlTerm {
    CurlTerm {
        target,
        source,
        axis,
        sign,
    }
}

/// Terms of the E update.
///
/// - 1-D: `∂Ex/∂t = −(1/ε) ∂Hy/∂z`
/// - TMz: `∂Ez/∂t = (1/ε)(∂Hy/∂x − ∂Hx/∂y)`
/// - TEz: `∂Ex/∂t = (1/ε) ∂Hz/∂y`, `∂Ey/∂t = −(1/ε) ∂Hz/∂x`
/// - 3-D, `∂E/∂t = (1/ε) ∇×H`: `∂Ex/∂t = (1/ε)(∂Hz/∂y − ∂Hy/∂z)`,
///   `∂Ey/∂t = (1/ε)(∂Hx/∂z − ∂Hz/∂x)`, `∂Ez/∂t = (1/ε)(∂Hy/∂x − ∂Hx/∂y)`
///
/// TMz and TEz are the 3-D terms of their components with ∂/∂z = 0.
pub fn e_terms(p: Polarization) -> &'static [CurlTerm] {
    use Component::*;
    const ONE_D: [CurlTerm; 1] = [term(Ex, Hy, 0, -1)];
    const TMZ: [CurlTerm; 2] = [term(Ez, Hy, 0, 1), term(Ez, Hx, 1, -1)];
    const TEZ: [CurlTerm; 2] = [term(Ex, Hz, 1, 1), term(Ey, Hz, 0, -1)];
    const THREE_D: [CurlTerm; 6] = [
        term(Ex, Hz, 1, 1),
        term(Ex, Hy, 2, -1),
        term(Ey, Hx, 2, 1),
        term(Ey, Hz, 0, -1),
        term(Ez, Hy, 0, 1),
        term(Ez, Hx, 1, -1),
    ];
    match p {
        Polarization::OneD => &ONE_D,
        Polarization::TMz => &TMZ,
        Polarization::TEz => &TEZ,
        Polarization::ThreeD => &THREE_D,
    }
}

/// Terms of the H update.
///
/// - 1-D: `∂Hy/∂t = −(1/μ) ∂Ex/∂z`
/// - TMz: `∂Hx/∂t = −(1/μ) ∂Ez/∂y`, `∂Hy/∂t = (1/μ) ∂Ez/∂x`
/// - TEz: `∂Hz/∂t = −(1/μ)(∂Ey/∂x − ∂Ex/∂y)`
/// - 3-D, `∂H/∂t = −(1/μ) ∇×E`: `∂Hx/∂t = −(1/μ)(∂Ez/∂y − ∂Ey/∂z)`,
///   `∂Hy/∂t = −(1/μ)(∂Ex/∂z − ∂Ez/∂x)`, `∂Hz/∂t = −(1/μ)(∂Ey/∂x − ∂Ex/∂y)`
pub fn h_terms(p: Polarization) -> &'static [CurlTerm] {
    use Component::*;
    const ONE_D: [CurlTerm; 1] = [term(Hy, Ex, 0, -1)];
    const TMZ: [CurlTerm; 2] = [term(Hx, Ez, 1, -1), term(Hy, Ez, 0, 1)];
    const TEZ: [CurlTerm; 2] = [term(Hz, Ey, 0, -1), term(Hz, Ex, 1, 1)];
    const THREE_D: [CurlTerm; 6] = [
        term(Hx, Ez, 1, -1),
        term(Hx, Ey, 2, 1),
        term(Hy, Ex, 2, -1),
        term(Hy, Ez, 0, 1),
        term(Hz, Ey, 0, -1),
        term(Hz, Ex, 1, 1),
    ];
    match p {
        Polarization::OneD => &ONE_D,
        Polarization::TMz => &TMZ,
        Polarization::TEz => &TEZ,
        Polarization::ThreeD => &THREE_D,
    }
}

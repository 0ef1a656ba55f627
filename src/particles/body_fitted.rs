//! Body-fitted 2-D particle sets: rings of particles conforming to a circle, set into
//! the Yee lattice away from it, so that a circular interface is resolved by particles
//! sitting on it instead of a staircase of lattice particles.
//!
//! For a circle of centre c and radius a, `n` rings on either side and spacing Δx:
//!
//! ```text
//! node rings        r_k = a + k Δx,        k = −n … n          (r_0 = a: on the circle)
//! staggered rings   s_k = a + (k + ½) Δx,  k = −n − 1 … n
//! particles per ring   N(r) = round(2π r / Δx),   Δθ = 2π / N
//! node-ring angles       θ_j = j Δθ,        staggered-ring angles   θ_j = (j + ½) Δθ
//! volume of a ring particle   V = r Δθ Δx   (its annular cell [r − Δx/2, r + Δx/2])
//! ```
//! The node rings replace the set of the lattice nodes (Ez in TMz, Hz in TEz) in the
//! band |r − a| < (n + ½) Δx; the staggered rings replace both half-offset sets (Hx and
//! Hy in TMz, Ex and Ey in TEz: each keeps its own lattice particles outside the band
//! and gets the same ring particles inside it) in the band |r − a| < (n + 1) Δx. The
//! rings are staggered half a spacing against each other in radius and in angle, as
//! the Yee lattice staggers its sets. Every band edge lies half a radial spacing beyond
//! its set's outermost ring, so the ring cells tile the band exactly
//! (Σ N r Δθ Δx = 2π r Δx per ring) and every lattice particle kept is at least Δx/2
//! from every ring particle of its set. Lattice particles keep Δx² and the lattice
//! inside the inner band edge is kept.

use super::{Arrangement, Component, ParticleSet};

/// Two radii closer than this fraction of Δx are the same ring.
const ON_RING_FRACTION: f64 = 1e-9;

/// The rings of a body-fitted set around one circle.
///
/// # Invariants
/// `radius ≥ (rings + 2)·dx` (the innermost staggered ring has radius ≥ 1.5 Δx and at
/// least nine particles); `dx > 0`. Scenes check this (`domain.body_fitted`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFitted {
    /// Centre of the circle (m).
    pub center: [f64; 2],
    /// Radius a of the circle (m).
    pub radius: f64,
    /// Number n of node rings on either side of the one on the circle.
    pub rings: usize,
    /// Radial spacing of the rings, the lattice spacing Δx (m).
    pub dx: f64,
    /// Which sets get the node rings (one of them on the circle): `Some(true)` the E
    /// components' sets, `Some(false)` the H components' sets, `None` the set of the
    /// lattice nodes (Ez in TMz, Hz in TEz).
    pub e_on_circle: Option<bool>,
}

/// Which rings a set gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RingKind {
    /// Radii a + kΔx (the set of the lattice nodes).
    Node,
    /// Radii a + (k + ½)Δx (the half-offset sets).
    Staggered,
}

impl BodyFitted {
    /// Distance of `p` from the centre.
    fn radius_of(&self, p: [f64; 3]) -> f64 {
        (p[0] - self.center[0]).hypot(p[1] - self.center[1])
    }

    /// Ring radii of `kind`, innermost first.
    fn radii(&self, kind: RingKind) -> Vec<f64> {
        let n = self.rings as i64;
        let (first, shift) = match kind {
            RingKind::Node => (-n, 0.0),
            RingKind::Staggered => (-n - 1, 0.5),
        };
        (first..=n)
            .map(|k| self.radius + (k as f64 + shift) * self.dx)
            .collect()
    }

    /// Radii of the node rings a + kΔx, k = −n … n.
    pub fn node_radii(&self) -> Vec<f64> {
        self.radii(RingKind::Node)
    }

    /// Radii of the staggered rings a + (k + ½)Δx, k = −n − 1 … n.
    pub fn staggered_radii(&self) -> Vec<f64> {
        self.radii(RingKind::Staggered)
    }

    /// Half-width of the band a set of `kind` has its lattice replaced in: (n + ½)Δx
    /// for node rings, (n + 1)Δx for staggered rings.
    fn half_band(&self, kind: RingKind) -> f64 {
        let n = self.rings as f64;
        match kind {
            RingKind::Node => (n + 0.5) * self.dx,
            RingKind::Staggered => (n + 1.0) * self.dx,
        }
    }

    /// Largest distance of a ring particle's cell from the centre, a + (n + 1)Δx: the
    /// disc the rings need inside the domain.
    pub fn outer_radius(&self) -> f64 {
        self.radius + self.half_band(RingKind::Staggered)
    }

    /// Whether `p` lies on one of the rings (node or staggered), to
    /// 10⁻⁹ Δx.
    pub fn on_a_ring(&self, p: [f64; 3]) -> bool {
        // Ring radii are a + hΔx with h a multiple of ½ in [−n − ½, n + ½].
        let t = (self.radius_of(p) - self.radius) / self.dx;
        let h = (2.0 * t).round() / 2.0;
        let n = self.rings as f64;
        (t - h).abs() <= ON_RING_FRACTION && h.abs() <= n + 0.5
    }

    /// The ring particles of `kind` (see the module docs).
    fn ring_particles(&self, kind: RingKind) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let phase = match kind {
            RingKind::Node => 0.0,
            RingKind::Staggered => 0.5,
        };
        let (mut x, mut y, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for r in self.radii(kind) {
            let count = (std::f64::consts::TAU * r / self.dx).round() as usize;
            let dtheta = std::f64::consts::TAU / count as f64;
            for j in 0..count {
                let theta = (j as f64 + phase) * dtheta;
                x.push(self.center[0] + r * theta.cos());
                y.push(self.center[1] + r * theta.sin());
                v.push(r * dtheta * self.dx);
            }
        }
        (x, y, v)
    }

    /// `set` without its particles in the band of `kind`, with the rings of `kind`
    /// appended.
    fn fit_set(&self, set: &ParticleSet, kind: RingKind) -> ParticleSet {
        let half = self.half_band(kind);
        let (mut x, mut y, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..set.len() {
            let p = set.position(i);
            if (self.radius_of(p) - self.radius).abs() >= half {
                x.push(p[0]);
                y.push(p[1]);
                v.push(set.volumes()[i]);
            }
        }
        let (rx, ry, rv) = self.ring_particles(kind);
        x.extend(rx);
        y.extend(ry);
        v.extend(rv);
        ParticleSet::new(vec![x, y], v)
    }

    /// The 2-D Yee arrangement `arr` with its sets fitted to the circle: the sets
    /// chosen by `e_on_circle` get the node rings, every other set the staggered
    /// rings.
    ///
    /// # Panics
    /// If `arr` is not two-dimensional (scenes refuse other dimensions first).
    pub fn apply(&self, arr: &Arrangement) -> Arrangement {
        assert_eq!(arr.polarization.dim(), 2, "body-fitted rings: 2-D only");
        let pol = arr.polarization;
        let node_components: Vec<Component> = match self.e_on_circle {
            Some(true) => pol.e_components().to_vec(),
            Some(false) => pol.h_components().to_vec(),
            None => vec![match pol.e_components() {
                [Component::Ez] => Component::Ez,
                _ => Component::Hz,
            }],
        };
        let node_sets: Vec<usize> = node_components.iter().map(|&c| arr.set_of(c)).collect();
        let mut out = arr.clone();
        for (k, set) in out.sets.iter_mut().enumerate() {
            let kind = if node_sets.contains(&k) {
                RingKind::Node
            } else {
                RingKind::Staggered
            };
            *set = self.fit_set(set, kind);
        }
        out
    }
}

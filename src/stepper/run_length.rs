//! The energy weights of a stepper, stored as runs of equal values.
//!
//! The weights `w = ε V` (or `μ V`) of a lattice are one value over each line of
//! interior particles, with other values only at the faces, at material interfaces
//! and in layers; stored as runs `(end, value)`, the 8 bytes per entry of a plain
//! vector shrink to 16 bytes per run (TMz 2000²: 12 M entries, some 10⁴ runs). The
//! values are the same bits as the vector's, so the discrete energy
//! `½ Σ w_i x_i y_i` is summed from the same products in the same order.

/// A vector of `f64` stored as consecutive runs of bitwise-equal values.
///
/// # Invariants
/// `ends` is strictly increasing, its last element is the length, and `values` has
/// one value per run; two consecutive runs have bitwise-different values.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLengthWeights {
    ends: Vec<usize>,
    values: Vec<f64>,
}

impl RunLengthWeights {
    /// The runs of `w`.
    pub fn from_slice(w: &[f64]) -> Self {
        let (mut ends, mut values) = (Vec::new(), Vec::new());
        for (i, &v) in w.iter().enumerate() {
            if values
                .last()
                .is_some_and(|&last: &f64| last.to_bits() == v.to_bits())
            {
                *ends.last_mut().expect("a run") = i + 1;
            } else {
                ends.push(i + 1);
                values.push(v);
            }
        }
        RunLengthWeights { ends, values }
    }

    /// The vector of `len` copies of `value` for each `(len, value)` of `runs`, in
    /// order (runs of length zero skipped, bitwise-equal neighbours joined), without
    /// the vector ever being formed.
    pub fn from_runs(runs: impl IntoIterator<Item = (usize, f64)>) -> Self {
        let (mut ends, mut values): (Vec<usize>, Vec<f64>) = (Vec::new(), Vec::new());
        let mut len = 0;
        for (n, v) in runs.into_iter().filter(|r| r.0 > 0) {
            len += n;
            if values
                .last()
                .is_some_and(|last| last.to_bits() == v.to_bits())
            {
                *ends.last_mut().expect("a run") = len;
            } else {
                ends.push(len);
                values.push(v);
            }
        }
        RunLengthWeights { ends, values }
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.ends.last().copied().unwrap_or(0)
    }

    /// True when there is no entry.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.values.len()
    }

    /// The entries in order.
    pub fn iter(&self) -> impl Iterator<Item = f64> + '_ {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts
            .zip(self.ends.iter().zip(&self.values))
            .flat_map(|(start, (&end, &v))| std::iter::repeat_n(v, end - start))
    }

    /// The entries as a plain vector.
    pub fn to_vec(&self) -> Vec<f64> {
        self.iter().collect()
    }

    /// Entry `i`.
    ///
    /// # Panics
    /// If `i` is not below the length.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        self.values[self.ends.partition_point(|&end| end <= i)]
    }

    /// Bytes held by the runs.
    pub fn bytes(&self) -> usize {
        self.ends.len() * std::mem::size_of::<usize>() + self.values.len() * 8
    }
}

/// Energy weights read one entry at a time, from a plain vector or from runs.
pub trait EntryWeights: Sync {
    /// Number of entries.
    fn entries(&self) -> usize;
    /// Entry `i`.
    fn at(&self, i: usize) -> f64;
}

impl EntryWeights for &[f64] {
    fn entries(&self) -> usize {
        self.len()
    }

    #[inline]
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl EntryWeights for RunLengthWeights {
    fn entries(&self) -> usize {
        self.len()
    }

    #[inline]
    fn at(&self, i: usize) -> f64 {
        RunLengthWeights::at(self, i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_given_as_lengths_are_the_runs_of_their_vector() {
        let runs = [(3, 1.5), (0, 9.0), (2, 1.5), (4, -0.0), (1, 0.0)];
        let w: Vec<f64> = runs
            .iter()
            .flat_map(|&(n, v)| std::iter::repeat_n(v, n))
            .collect();
        assert_eq!(
            RunLengthWeights::from_runs(runs),
            RunLengthWeights::from_slice(&w)
        );
        assert_eq!(RunLengthWeights::from_runs(runs).runs(), 3);
    }

    #[test]
    fn runs_give_back_the_vector_bit_for_bit() {
        let w = vec![0.5, 1.0, 1.0, 1.0, 0.1 + 0.2, 0.3, 0.3, -0.0, 0.0, 2.0];
        let r = RunLengthWeights::from_slice(&w);
        let back = r.to_vec();
        assert_eq!(back.len(), w.len());
        for (a, b) in back.iter().zip(&w) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        // 0.1 + 0.2 and 0.3 differ in the last bit, −0 and +0 in the sign.
        assert_eq!(r.runs(), 7);
        assert_eq!(r.len(), 10);
        for (i, b) in w.iter().enumerate() {
            assert_eq!(r.at(i).to_bits(), b.to_bits(), "entry {i}");
            let plain: &[f64] = &w;
            assert_eq!(EntryWeights::at(&r, i).to_bits(), plain.at(i).to_bits());
        }
    }

    #[test]
    fn an_empty_vector_has_no_run() {
        let r = RunLengthWeights::from_slice(&[]);
        assert!(r.is_empty());
        assert_eq!(r.len(), 0);
        assert_eq!(r.iter().count(), 0);
    }
}

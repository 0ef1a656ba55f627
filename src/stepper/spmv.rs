//! The hot kernel: `y ← y + A·x` for CSR `A`, parallel over rows balanced by nonzeros.
//!
//! faer 0.24's `sparse_dense_matmul` and sprs 0.11's SpMV run on one thread, so the
//! kernel is written here on top of rayon. See `sph-op bench` for its bandwidth
//! against a STREAM triad.

use crate::operator::SparseMatrix;

/// A stored matrix value: `f64`, or `f32` to cut the matrix traffic from 12 to 8 bytes
/// per nonzero (the products are still summed in f64).
pub trait StoredValue: Copy + Send + Sync {
    /// The value as f64.
    fn widen(self) -> f64;
}

impl StoredValue for f64 {
    #[inline(always)]
    fn widen(self) -> f64 {
        self
    }
}

impl StoredValue for f32 {
    #[inline(always)]
    fn widen(self) -> f64 {
        f64::from(self)
    }
}

/// Row ranges of roughly equal nonzero counts.
///
/// # Invariants
/// `bounds[0] == 0`, `bounds.last() == rows`, non-decreasing.
#[derive(Debug, Clone)]
pub struct RowPartition {
    bounds: Vec<usize>,
}

/// Target number of nonzeros per task; small enough for balance, large enough to
/// amortise scheduling.
const NNZ_PER_TASK: usize = 1 << 16;

impl RowPartition {
    /// Splits the rows of `a` into parts of about `NNZ_PER_TASK` nonzeros, at least
    /// one part per thread when the matrix is large enough.
    pub fn new(a: &SparseMatrix) -> Self {
        let rows = a.rows();
        let indptr = a.indptr();
        let ptr = indptr.raw_storage();
        let nnz = a.nnz();
        let threads = rayon::current_num_threads().max(1);
        let parts = (nnz / NNZ_PER_TASK).max(threads).min(rows.max(1));
        let mut bounds = vec![0usize];
        for p in 1..parts {
            let want = nnz * p / parts;
            let r = ptr.partition_point(|&x| x < want).min(rows);
            if r > *bounds.last().unwrap() {
                bounds.push(r);
            }
        }
        if *bounds.last().unwrap() != rows {
            bounds.push(rows);
        }
        RowPartition { bounds }
    }

    /// Part boundaries.
    pub fn bounds(&self) -> &[usize] {
        &self.bounds
    }
}

/// A CSR matrix with its row partition, ready for repeated products.
#[derive(Debug, Clone)]
pub struct SpmvKernel {
    partition: RowPartition,
}

impl SpmvKernel {
    /// Prepares the partition of `a`.
    pub fn new(a: &SparseMatrix) -> Self {
        SpmvKernel {
            partition: RowPartition::new(a),
        }
    }

    /// `y ← y + A·x`; returns the sum of the updated `y` entries (NaN or infinite iff
    /// an updated entry is, barring overflow of the sum of finite values), which the
    /// stepper uses as its non-finite guard at no extra pass over memory.
    ///
    /// # Panics
    /// If the shapes do not match.
    pub fn apply_add(&self, a: &SparseMatrix, x: &[f64], y: &mut [f64]) -> f64 {
        self.apply_add_values(a, a.data(), x, y)
    }

    /// [`SpmvKernel::apply_add`] with the pattern of `a` and the values `values`
    /// (e.g. an `f32` copy of `a.data()`, see [`StoredValue`]).
    ///
    /// # Panics
    /// If the shapes do not match or `values.len() != a.nnz()`.
    pub fn apply_add_values<V: StoredValue>(
        &self,
        a: &SparseMatrix,
        values: &[V],
        x: &[f64],
        y: &mut [f64],
    ) -> f64 {
        assert_eq!(values.len(), a.nnz(), "spmv: values length");
        assert_eq!(
            a.cols(),
            x.len(),
            "spmv: x has length {} for {} columns",
            x.len(),
            a.cols()
        );
        assert_eq!(
            a.rows(),
            y.len(),
            "spmv: y has length {} for {} rows",
            y.len(),
            a.rows()
        );
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let idx = a.indices();
        let val = values;
        split(self.partition.bounds(), y, &|first, ys| {
            rows_add(ptr, idx, val, x, first, ys)
        })
    }
}

impl SpmvKernel {
    /// `y ← y + A·x` with the values of `a` taken from the dictionary `d` (built from
    /// `a`), over all rows or over `listed = (rows, cuts)`.
    ///
    /// # Panics
    /// If the shapes do not match.
    pub fn apply_add_dictionary(
        &self,
        a: &SparseMatrix,
        d: &super::ValueDictionary,
        x: &[f64],
        y: &mut [f64],
        listed_rows: Option<(&[u32], &[usize])>,
    ) -> f64 {
        assert_eq!(a.cols(), x.len(), "spmv: x length");
        assert_eq!(a.rows(), y.len(), "spmv: y length");
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let idx = a.indices();
        match listed_rows {
            None => split(self.partition.bounds(), y, &|first, ys| {
                let mut sum = 0.0;
                for (k, yi) in ys.iter_mut().enumerate() {
                    let i = first + k;
                    let (s, e) = (ptr[i], ptr[i + 1]);
                    *yi += row_dot(&idx[s..e], d.row(i, e - s), x);
                    sum += *yi;
                }
                sum
            }),
            Some((rows, cuts)) => {
                if rows.is_empty() {
                    return 0.0;
                }
                listed(rows, cuts, 0, y, &|list, first, ys| {
                    let mut sum = 0.0;
                    for &r in list {
                        let i = r as usize;
                        let (s, e) = (ptr[i], ptr[i + 1]);
                        let yi = &mut ys[i - first];
                        *yi += row_dot(&idx[s..e], d.row(i, e - s), x);
                        sum += *yi;
                    }
                    sum
                })
            }
        }
    }

    /// `y_i ← y_i + (A·x)_i` for the listed rows only (ascending, distinct), in
    /// parallel over the chunks `rows[cuts[k]..cuts[k+1]]`. Returns the sum of the
    /// updated entries (the non-finite guard).
    ///
    /// # Panics
    /// If the shapes do not match or `rows` is not ascending.
    pub fn apply_add_listed(
        &self,
        a: &SparseMatrix,
        x: &[f64],
        y: &mut [f64],
        rows: &[u32],
        cuts: &[usize],
    ) -> f64 {
        self.apply_add_listed_values(a, a.data(), x, y, rows, cuts)
    }

    /// [`SpmvKernel::apply_add_listed`] with separate values (see
    /// [`SpmvKernel::apply_add_values`]).
    pub fn apply_add_listed_values<V: StoredValue>(
        &self,
        a: &SparseMatrix,
        values: &[V],
        x: &[f64],
        y: &mut [f64],
        rows: &[u32],
        cuts: &[usize],
    ) -> f64 {
        assert_eq!(values.len(), a.nnz(), "spmv: values length");
        assert_eq!(a.cols(), x.len(), "spmv: x length");
        assert_eq!(a.rows(), y.len(), "spmv: y length");
        if rows.is_empty() {
            return 0.0;
        }
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let (idx, val) = (a.indices(), values);
        listed(rows, cuts, 0, y, &|list, first, ys| {
            let mut sum = 0.0;
            for &r in list {
                let i = r as usize;
                let (s, e) = (ptr[i], ptr[i + 1]);
                let yi = &mut ys[i - first];
                *yi += row_dot(&idx[s..e], &val[s..e], x);
                sum += *yi;
            }
            sum
        })
    }
}

/// A leaf of [`listed`]: `(rows, first row of the y slice, y slice) → Σ updated y`.
type ListedRows<'a> = dyn Fn(&[u32], usize, &mut [f64]) -> f64 + Sync + 'a;

/// Splits the listed rows at the middle cut and `y` at the first row of the right
/// half, recursively; leaves process their rows with `y` offset by `first`.
fn listed(rows: &[u32], cuts: &[usize], first: usize, y: &mut [f64], f: &ListedRows<'_>) -> f64 {
    let parts = cuts.len() - 1;
    if parts == 1 {
        return f(&rows[cuts[0]..cuts[1]], first, y);
    }
    let mid = parts / 2;
    let split_row = rows[cuts[mid]] as usize;
    let (lo, hi) = y.split_at_mut(split_row - first);
    let (a, b) = rayon::join(
        || listed(rows, &cuts[..=mid], first, lo, f),
        || listed(rows, &cuts[mid..], split_row, hi, f),
    );
    a + b
}

/// Recursively halves the list of parts and runs the halves with `rayon::join`; no
/// allocation.
fn split(bounds: &[usize], y: &mut [f64], f: &(dyn Fn(usize, &mut [f64]) -> f64 + Sync)) -> f64 {
    let parts = bounds.len() - 1;
    if parts == 1 {
        return f(bounds[0], y);
    }
    let mid = parts / 2;
    let (lo, hi) = y.split_at_mut(bounds[mid] - bounds[0]);
    let (a, b) = rayon::join(
        || split(&bounds[..=mid], lo, f),
        || split(&bounds[mid..], hi, f),
    );
    a + b
}

/// Serial CSR rows `first..first + ys.len()`.
#[inline]
fn rows_add<V: StoredValue>(
    ptr: &[usize],
    idx: &[u32],
    val: &[V],
    x: &[f64],
    first: usize,
    ys: &mut [f64],
) -> f64 {
    let mut sum = 0.0;
    for (k, y) in ys.iter_mut().enumerate() {
        let i = first + k;
        let (s, e) = (ptr[i], ptr[i + 1]);
        *y += row_dot(&idx[s..e], &val[s..e], x);
        sum += *y;
    }
    sum
}

/// `Σ_k val[k] · x[idx[k]]`, summed in index order (the same order as a plain loop,
/// so results do not depend on this kernel).
#[inline(always)]
fn row_dot<V: StoredValue>(idx: &[u32], val: &[V], x: &[f64]) -> f64 {
    let mut acc = 0.0;
    for (&j, &v) in idx.iter().zip(val) {
        let v = v.widen();
        debug_assert!((j as usize) < x.len());
        // SAFETY: every stored column index of a `SparseMatrix` is below its column
        // count (checked when the matrix is built or loaded), and the callers assert
        // `x.len() == a.cols()`.
        acc += v * unsafe { *x.get_unchecked(j as usize) };
    }
    acc
}

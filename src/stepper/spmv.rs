//! The hot kernel: `y ← y + A·x` for CSR `A`, parallel over rows balanced by nonzeros.
//!
//! faer 0.24's `sparse_dense_matmul` and sprs 0.11's SpMV run on one thread, so the
//! kernel is written here on top of rayon. See `sph-op bench` for its bandwidth
//! against a STREAM triad.

use crate::operator::SparseMatrix;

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
        let indptr = a.indptr();
        let ptr = indptr.raw_storage();
        Self::by_nnz(a.rows(), a.nnz(), |want| {
            ptr.partition_point(|&x| x < want).min(a.rows())
        })
    }

    /// The partition of [`RowPartition::new`] for a matrix of `rows` rows and `nnz`
    /// nonzeros given by `row_at(want)`, the first row with at least `want` nonzeros
    /// before it (e.g. [`super::StencilOperator::row_at_nnz`]).
    pub fn by_nnz(rows: usize, nnz: usize, row_at: impl Fn(usize) -> usize) -> Self {
        let threads = rayon::current_num_threads().max(1);
        let parts = (nnz / NNZ_PER_TASK).max(threads).min(rows.max(1));
        let mut bounds = vec![0usize];
        for p in 1..parts {
            let want = nnz * p / parts;
            let r = row_at(want).min(rows);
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

    /// Prepares the partition of the matrix that `op` stores (the same as
    /// [`SpmvKernel::new`] on it).
    pub fn for_stencil(op: &super::StencilOperator) -> Self {
        SpmvKernel {
            partition: {
                let prefix = op.piece_nnz_prefix();
                RowPartition::by_nnz(op.rows(), op.nnz(), |w| op.row_at_nnz(&prefix, w))
            },
        }
    }

    /// The row partition of the parallel product.
    pub fn partition(&self) -> &RowPartition {
        &self.partition
    }

    /// `y ← y + A·x` with the values of `a`; returns the sum of the updated `y`
    /// entries (NaN or infinite iff an updated entry is, barring overflow of the sum
    /// of finite values), which the stepper uses as its non-finite guard at no extra
    /// pass over memory.
    ///
    /// # Panics
    /// If the shapes do not match.
    pub fn apply_add(&self, a: &SparseMatrix, x: &[f64], y: &mut [f64]) -> f64 {
        self.product(a, x, y, false)
    }

    /// `y ← A·x`: [`SpmvKernel::apply_add`] on a zeroed `y`, each part of the row
    /// partition zeroed by the task that sums it (while it is in cache), bitwise the
    /// same as zeroing `y` first.
    ///
    /// # Panics
    /// If the shapes do not match.
    pub fn apply(&self, a: &SparseMatrix, x: &[f64], y: &mut [f64]) -> f64 {
        self.product(a, x, y, true)
    }

    /// [`SpmvKernel::apply_add`], on `y` zeroed part by part first when `overwrite`.
    fn product(&self, a: &SparseMatrix, x: &[f64], y: &mut [f64], overwrite: bool) -> f64 {
        check_shapes(a, x, y);
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let (idx, values) = (a.indices(), a.data());
        split(self.partition.bounds(), y, &|first, ys| {
            if overwrite {
                ys.fill(0.0);
            }
            rows_add(ptr, idx, values, x, first, ys)
        })
    }

    /// `y_i ← y_i + (A·x)_i` for the listed rows only
    /// (ascending, distinct), in parallel over the chunks `rows[cuts[k]..cuts[k+1]]`.
    /// Returns the sum of the updated entries (the non-finite guard).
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
        check_shapes(a, x, y);
        if rows.is_empty() {
            return 0.0;
        }
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let (idx, values) = (a.indices(), a.data());
        listed(rows, cuts, 0, y, &|list, first, ys| {
            let mut sum = 0.0;
            for &r in list {
                let i = r as usize;
                let (s, e) = (ptr[i], ptr[i + 1]);
                let yi = &mut ys[i - first];
                *yi += row_dot(&idx[s..e], &values[s..e], x);
                sum += *yi;
            }
            sum
        })
    }
}

/// Asserts that `x` and `y` fit `a`.
fn check_shapes(a: &SparseMatrix, x: &[f64], y: &[f64]) {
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
}

/// A leaf of [`listed`]: `(rows, first row of the y slice, y slice) → Σ updated y`.
pub(super) type ListedRows<'a> = dyn Fn(&[u32], usize, &mut [f64]) -> f64 + Sync + 'a;

/// Splits the listed rows at the middle cut and `y` at the first row of the right
/// half, recursively; leaves process their rows with `y` offset by `first`.
pub(super) fn listed(
    rows: &[u32],
    cuts: &[usize],
    first: usize,
    y: &mut [f64],
    f: &ListedRows<'_>,
) -> f64 {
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
pub(super) fn split(
    bounds: &[usize],
    y: &mut [f64],
    f: &(dyn Fn(usize, &mut [f64]) -> f64 + Sync),
) -> f64 {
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

/// Read access to the input vector of a product: a slice, or the fused step's view
/// of a vector whose other parts other threads write ([`super::SharedField`]).
pub(super) trait Gather: Sync {
    /// Entries of the vector.
    fn len(&self) -> usize;
    /// Entry `j`; `j < len()` is the caller's promise (checked in debug builds).
    fn at(&self, j: usize) -> f64;
    /// Entries `j .. j + LANES`; `j + LANES <= len()` is the caller's promise
    /// (checked in debug builds).
    fn lanes(&self, j: usize) -> [f64; super::LANES];
    /// Entries `j .. j + n`, which no other thread writes while the slice lives.
    ///
    /// # Panics
    /// If they pass the end of the vector.
    fn window(&self, j: usize, n: usize) -> &[f64];
}

impl Gather for [f64] {
    #[inline(always)]
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    #[inline(always)]
    fn at(&self, j: usize) -> f64 {
        debug_assert!(j < <[f64]>::len(self));
        // SAFETY: every stored column index of a `SparseMatrix` is below its column
        // count (checked when the matrix is built or loaded), and the callers assert
        // `x.len() == a.cols()`.
        unsafe { *self.get_unchecked(j) }
    }
    #[inline(always)]
    fn lanes(&self, j: usize) -> [f64; super::LANES] {
        debug_assert!(j + super::LANES <= <[f64]>::len(self));
        // SAFETY: the run kernel checks once per run that every lane group it reads
        // lies inside the vector (`run_add`).
        unsafe { std::ptr::read_unaligned(self.as_ptr().add(j) as *const [f64; super::LANES]) }
    }
    #[inline(always)]
    fn window(&self, j: usize, n: usize) -> &[f64] {
        &self[j..j + n]
    }
}

/// Serial CSR rows `first..first + ys.len()`; returns the sum of the updated entries.
#[inline]
pub(super) fn rows_add<X: Gather + ?Sized>(
    ptr: &[usize],
    idx: &[u32],
    values: &[f64],
    x: &X,
    first: usize,
    ys: &mut [f64],
) -> f64 {
    let mut sum = 0.0;
    for (k, y) in ys.iter_mut().enumerate() {
        let i = first + k;
        let (s, e) = (ptr[i], ptr[i + 1]);
        *y += row_dot(&idx[s..e], &values[s..e], x);
        sum += *y;
    }
    sum
}

/// `Σ_k val[k] · x[idx[k]]`, summed in index order (the same order as a plain loop,
/// so results do not depend on this kernel).
#[inline(always)]
pub(super) fn row_dot<X: Gather + ?Sized>(idx: &[u32], val: &[f64], x: &X) -> f64 {
    let mut acc = 0.0;
    for (&j, &v) in idx.iter().zip(val) {
        acc += v * x.at(j as usize);
    }
    acc
}

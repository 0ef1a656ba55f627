//! A field vector that the threads of the fused step read and write in disjoint
//! parts at the same time.
//!
//! The fused step ([`super::fused_step`]) lets one thread update rows of E and H
//! while another reads other rows of the same vectors. A `&[f64]` of the whole vector
//! would promise that nothing in it changes, so the readers go through a raw pointer
//! instead: [`SharedField`] reads single entries and lane groups, and hands out
//! `&mut` slices of the rows a thread owns. The schedule
//! ([`super::fused_schedule::FusedSchedule`]) is what makes the parts disjoint.

use super::spmv::Gather;
use super::LANES;
use std::marker::PhantomData;

/// Raw shared access to a field vector for the duration of one fused step.
///
/// # Safety contract
/// Made by [`SharedField::new`] (unsafe): the caller promises that, while the view
/// lives, no entry is written by one thread while another thread reads or writes it.
#[derive(Clone, Copy)]
pub(super) struct SharedField<'a> {
    ptr: *mut f64,
    len: usize,
    _field: PhantomData<&'a mut [f64]>,
}

// SAFETY: the view is only a pointer and a length; the contract of `new` rules out
// data races on the entries.
unsafe impl Send for SharedField<'_> {}
// SAFETY: as above.
unsafe impl Sync for SharedField<'_> {}

impl<'a> SharedField<'a> {
    /// A view of `field`, which stays mutably borrowed while the view lives.
    ///
    /// # Safety
    /// While the view (or a copy) lives, no entry may be written through it by one
    /// thread while another thread reads or writes that entry.
    pub(super) unsafe fn new(field: &'a mut [f64]) -> Self {
        SharedField {
            ptr: field.as_mut_ptr(),
            len: field.len(),
            _field: PhantomData,
        }
    }

    /// Rows `start .. end` as a slice to update.
    ///
    /// # Safety
    /// No other thread reads or writes these rows while the slice lives, and the
    /// calling thread does not read them through the view meanwhile.
    ///
    /// # Panics
    /// If the rows pass the end of the vector.
    pub(super) unsafe fn rows_mut(self, start: usize, end: usize) -> &'a mut [f64] {
        assert!(
            start <= end && end <= self.len,
            "shared field: rows {start}..{end}"
        );
        // SAFETY: in bounds (asserted); exclusive by the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }

    /// `f(entry i)`: updates one entry in place.
    ///
    /// # Safety
    /// No other thread reads or writes entry `i` meanwhile.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub(super) unsafe fn update(&self, i: usize, f: impl FnOnce(f64) -> f64) {
        assert!(i < self.len, "shared field: entry {i}");
        // SAFETY: in bounds (asserted); exclusive by the caller's promise.
        unsafe {
            let p = self.ptr.add(i);
            *p = f(*p);
        }
    }
}

impl Gather for SharedField<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    fn at(&self, j: usize) -> f64 {
        debug_assert!(j < self.len);
        // SAFETY: the products read only column indices below the column count,
        // which the callers assert equals `len`; no thread writes an entry another
        // reads (the contract of `new`).
        unsafe { *self.ptr.add(j) }
    }

    #[inline(always)]
    fn lanes(&self, j: usize) -> [f64; LANES] {
        debug_assert!(j + LANES <= self.len, "shared field: lanes at {j}");
        // SAFETY: in bounds (the run kernel checks its lane groups once per run); not
        // written meanwhile (the contract of `new`).
        unsafe { std::ptr::read_unaligned(self.ptr.add(j) as *const [f64; LANES]) }
    }

    #[inline(always)]
    fn window(&self, j: usize, n: usize) -> &[f64] {
        assert!(
            j <= self.len && n <= self.len - j,
            "shared field: window {j}..{}",
            j + n
        );
        // SAFETY: in bounds (asserted); the products read only entries no thread
        // writes meanwhile (the contract of `new`), and a window holds exactly the
        // entries one pattern entry reads for a block of rows.
        unsafe { std::slice::from_raw_parts(self.ptr.add(j), n) }
    }
}

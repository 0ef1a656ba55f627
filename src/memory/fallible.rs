//! Allocation of input-sized buffers that ends in an error instead of an abort.

use crate::error::{Error, Result};

/// An empty vector with room for `n` elements, or an error naming `what` when the
/// allocator refuses.
pub fn try_with_capacity<T>(n: usize, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| out_of_memory::<T>(n, what))?;
    Ok(v)
}

/// A vector of `n` copies of `value`, or an error naming `what`.
pub fn try_vec<T: Clone>(n: usize, value: T, what: &str) -> Result<Vec<T>> {
    let mut v = try_with_capacity(n, what)?;
    v.resize(n, value);
    Ok(v)
}

fn out_of_memory<T>(n: usize, what: &str) -> Error {
    let bytes = n as f64 * std::mem::size_of::<T>() as f64;
    Error::arg(
        what,
        format!(
            "cannot allocate {} for {n} elements (out of memory)",
            super::format_bytes(bytes)
        ),
    )
}

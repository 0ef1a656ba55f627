//! `sph_op.SphOpError`: the library's [`sph_op::Error`] as a Python exception.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    sph_op,
    SphOpError,
    PyValueError,
    "Bad input or a failed run: a scene key, a file, an argument or a numerical guard. \
     The message is the one-line message `sph-op` prints after `error: `."
);

/// The Python exception of a library error: `SphOpError` with the error's message.
pub fn to_py(e: sph_op::Error) -> PyErr {
    SphOpError::new_err(e.to_string())
}

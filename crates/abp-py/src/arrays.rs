//! numpy arrays in: any array-like becomes a C-contiguous array of the wanted dtype,
//! borrowed without a copy when it already is one.

use numpy::{Element, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyAnyMethods;

use crate::error::{PyAbpError, Result};

/// A read-only, C-contiguous view of `obj` as a `T` array.
///
/// A C-contiguous numpy array of dtype `T` is borrowed as is (no copy); anything else
/// (another dtype, a strided view, a list) goes through `numpy.ascontiguousarray(obj,
/// dtype)`, and a failure there is an error naming `argument`.
pub(crate) fn contiguous<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    argument: &str,
    dtype: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<T>>()
        && array.is_c_contiguous()
        && let Ok(view) = array.try_readonly()
    {
        return Ok(view);
    }
    let py = obj.py();
    let converted = py
        .import("numpy")
        .and_then(|np| np.call_method1("ascontiguousarray", (obj, dtype)))
        .map_err(|e| {
            PyAbpError::arg(
                argument,
                format!("cannot be read as a {dtype} array: {}", e.value(py)),
            )
        })?;
    let array = converted
        .cast::<PyArrayDyn<T>>()
        .map_err(|_| PyAbpError::arg(argument, format!("cannot be read as a {dtype} array")))?;
    Ok(array
        .try_readonly()
        .map_err(|e| PyAbpError::arg(argument, e.to_string()))?)
}

/// The values of a C-contiguous view (always available for views made by [`contiguous`]).
pub(crate) fn values<'a, T: Element>(
    view: &'a PyReadonlyArrayDyn<'_, T>,
    argument: &str,
) -> Result<&'a [T]> {
    view.as_slice()
        .map_err(|e| PyAbpError::arg(argument, e.to_string()))
}

/// Checks that `shape` has `rank` dimensions.
pub(crate) fn check_rank(shape: &[usize], rank: usize, argument: &str, layout: &str) -> Result<()> {
    if shape.len() == rank {
        Ok(())
    } else {
        Err(PyAbpError::arg(
            argument,
            format!("must be a {rank}-dimensional array {layout}, got shape {shape:?}"),
        ))
    }
}

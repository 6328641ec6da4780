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

/// The values of `obj` (a `[taps, samples, channels]`-like array) as an owned `f64`
/// vector in C order, with its shape: the copy a `ContactSet` needs, made in one pass.
///
/// A C-contiguous float64 or float32 numpy array is read in place (float32 widened
/// exactly), one contiguous part per thread, so numpy makes no intermediate array;
/// anything else goes through [`contiguous`] first.
pub(crate) fn owned_f64(
    obj: &Bound<'_, PyAny>,
    argument: &str,
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f32>>()
        && array.is_c_contiguous()
        && let Ok(view) = array.try_readonly()
    {
        let shape = view.shape().to_vec();
        let xs = values(&view, argument)?;
        return Ok((obj.py().detach(|| widen(xs)), shape));
    }
    let view = contiguous::<f64>(obj, argument, "float64")?;
    let shape = view.shape().to_vec();
    let xs = values(&view, argument)?;
    Ok((obj.py().detach(|| widen(xs)), shape))
}

/// `xs` widened to `f64` into a new vector, large inputs split into one contiguous
/// part per available thread (a plain copy for `f64`: the same values for any
/// thread count).
fn widen<T: Copy + Into<f64> + Sync>(xs: &[T]) -> Vec<f64> {
    const PARALLEL_FROM: usize = 1 << 20;
    // Zeroed pages from the allocator (not touched here): each thread faults in its part.
    let mut out = vec![0.0; xs.len()];
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if xs.len() < PARALLEL_FROM || threads == 1 {
        fill(&mut out, xs);
    } else {
        let per = xs.len().div_ceil(threads);
        std::thread::scope(|scope| {
            for (o, x) in out.chunks_mut(per).zip(xs.chunks(per)) {
                scope.spawn(move || fill(o, x));
            }
        });
    }
    out
}

fn fill<T: Copy + Into<f64>>(out: &mut [f64], xs: &[T]) {
    for (o, &x) in out.iter_mut().zip(xs) {
        *o = x.into();
    }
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

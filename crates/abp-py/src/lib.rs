//! Python bindings of abp: the extension module `abp._abp` behind the `abp` package
//! (`crates/abp-py/python/abp`). Build and install with `pip install ./crates/abp-py`.
//!
//! Every function takes and returns numpy arrays; C-contiguous inputs of the right
//! dtype are borrowed without a copy, outputs are moved into numpy without a copy.
//! Every error is an `abp.AbpError` (a `ValueError`) with the Rust error's message.

mod arrays;
mod belief;
mod dataset;
mod error;
mod model;
mod session;
mod sweep;

use pyo3::prelude::*;

pub use error::{AbpError, PyAbpError, Result};

/// The extension module `abp._abp`; the package `abp` re-exports it.
#[pymodule]
fn _abp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AbpError", m.py().get_type::<AbpError>())?;
    m.add_class::<dataset::PyDataset>()?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<belief::PyBelief>()?;
    m.add_class::<session::PySession>()?;
    m.add_function(wrap_pyfunction!(dataset::read_dataset, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::run_sweep, m)?)?;
    Ok(())
}

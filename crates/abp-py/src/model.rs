//! `abp.HistogramModel`: the histogram measurement model [P000 Eqs. 1-2].

use std::path::PathBuf;
use std::sync::Arc;

use abp_core::{ContactRef, ContactSet, JointClass};
use abp_model::{BinRange, DEFAULT_BINS, DEFAULT_EPSILON, HistogramModel, HistogramParams};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::arrays::{check_rank, contiguous, owned_f64, values};
use crate::dataset::{PyDataset, axes_tuples};
use crate::error::PyAbpError;

/// A trained histogram measurement model over a dataset's joint classes.
#[pyclass(name = "HistogramModel", module = "abp", frozen)]
pub struct PyModel {
    pub(crate) inner: Arc<HistogramModel>,
}

/// The bin-range choice from its Python spelling.
pub(crate) fn bin_range(range: &str) -> Result<BinRange, PyAbpError> {
    match range {
        "per-channel" | "per_channel" => Ok(BinRange::PerChannel),
        "global" => Ok(BinRange::Global),
        other => Err(PyAbpError::arg(
            "range",
            format!("must be \"per-channel\" or \"global\", got {other:?}"),
        )),
    }
}

impl PyModel {
    /// A borrowed contact of the model's shape from `tap` (`[samples, channels]`).
    fn contact<'a>(&self, tap: &'a [f64], shape: &[usize]) -> Result<ContactRef<'a>, PyAbpError> {
        check_rank(shape, 2, "tap", "[samples, channels]")?;
        self.check_shape(shape[0], shape[1], "tap")?;
        ContactRef::new(shape[0], shape[1], tap).map_err(|e| PyAbpError::arg("tap", e.to_string()))
    }

    pub(crate) fn check_shape(
        &self,
        samples: usize,
        channels: usize,
        argument: &str,
    ) -> Result<(), PyAbpError> {
        let m = &self.inner;
        if (samples, channels) != (m.samples(), m.channels()) {
            return Err(PyAbpError::arg(
                argument,
                format!(
                    "has {samples} samples x {channels} channels per tap; the model expects {} x {}",
                    m.samples(),
                    m.channels()
                ),
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl PyModel {
    /// Trains the model on the dataset's training split [P000 Eq. 1].
    ///
    /// `bins`: equal-width bins per channel (>= 2); `epsilon`: regulariser added to every
    /// bin count (finite, > 0); `range`: `"per-channel"` (each channel's own training range)
    /// or `"global"`. The defaults are `cargo xtask likelihood`'s.
    #[staticmethod]
    #[pyo3(signature = (dataset, bins = DEFAULT_BINS, epsilon = DEFAULT_EPSILON, range = "per-channel"))]
    fn fit(
        py: Python<'_>,
        dataset: &PyDataset,
        bins: usize,
        epsilon: f64,
        range: &str,
    ) -> PyResult<Self> {
        let params = HistogramParams {
            bins,
            epsilon,
            range: bin_range(range)?,
        }
        .check()
        .map_err(PyAbpError::from)?;
        let data = Arc::clone(&dataset.inner);
        let model = py
            .detach(|| HistogramModel::train(&data.space, &data.train, &params))
            .map_err(PyAbpError::from)?;
        Ok(Self {
            inner: Arc::new(model),
        })
    }

    /// `log P(z | c_n)` of one contact `tap` (`[samples, channels]`) for every joint class
    /// [P000 Eq. 2], float64 `[n_classes]`, location-major (`n = l * n_id + i`).
    fn log_likelihood<'py>(
        &self,
        py: Python<'py>,
        tap: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let view = contiguous::<f64>(tap, "tap", "float64")?;
        let contact = self.contact(values(&view, "tap")?, view.shape())?;
        let row = self
            .inner
            .log_likelihood(contact)
            .map_err(PyAbpError::from)?;
        Ok(row.into_pyarray(py))
    }

    /// The likelihood matrix `log P(z_t | c_n)`, float64 `[taps, n_classes]`: of a taps
    /// array `[taps, samples, channels]`, or of a `Dataset`'s test split (the numbers of
    /// `cargo xtask likelihood`). Runs without the GIL.
    fn log_likelihood_matrix<'py>(
        &self,
        py: Python<'py>,
        taps: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let model = Arc::clone(&self.inner);
        let matrix = if let Ok(dataset) = taps.cast::<PyDataset>() {
            let data = Arc::clone(&dataset.get().inner);
            self.check_shape(data.test.samples(), data.test.channels(), "taps")?;
            py.detach(move || model.likelihood_matrix(&data.test))
        } else {
            // ContactSet owns its values: one copy (the model has no borrowed batch API),
            // straight from a float64 or float32 array, on all threads.
            let (values, shape) = owned_f64(taps, "taps")?;
            check_rank(&shape, 3, "taps", "[taps, samples, channels]")?;
            self.check_shape(shape[1], shape[2], "taps")?;
            let set = ContactSet::new(shape[1], shape[2], values, vec![JointClass(0); shape[0]])
                .map_err(|e| PyAbpError::arg("taps", e.to_string()))?;
            py.detach(move || model.likelihood_matrix(&set))
        }
        .map_err(PyAbpError::from)?;
        let (rows, cols) = (matrix.rows(), matrix.cols());
        let array = Array2::from_shape_vec((rows, cols), matrix.into_vec())
            .map_err(|e| PyAbpError::arg("taps", e.to_string()))?;
        Ok(array.into_pyarray(py))
    }

    /// Saves the model to file `path` (atomic write; the format of `abp-model`).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let model = Arc::clone(&self.inner);
        py.detach(move || model.save(&path))
            .map_err(PyAbpError::from)?;
        Ok(())
    }

    /// Loads and validates a model saved by `save`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let model = py
            .detach(|| HistogramModel::load(&path))
            .map_err(PyAbpError::from)?;
        Ok(Self {
            inner: Arc::new(model),
        })
    }

    /// Number of joint classes `N`.
    #[getter]
    fn n_classes(&self) -> usize {
        self.inner.n_classes()
    }

    /// Number of location classes `N_loc`.
    #[getter]
    fn n_loc(&self) -> usize {
        self.inner.space().n_loc()
    }

    /// Number of identity classes `N_id`.
    #[getter]
    fn n_id(&self) -> usize {
        self.inner.space().n_id()
    }

    /// Bins per channel.
    #[getter]
    fn bins(&self) -> usize {
        self.inner.bins()
    }

    /// Regulariser added to every bin count.
    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.params().epsilon()
    }

    /// `"per-channel"` or `"global"`.
    #[getter]
    fn range(&self) -> &'static str {
        match self.inner.params().range() {
            BinRange::PerChannel => "per-channel",
            BinRange::Global => "global",
        }
    }

    /// Time samples per contact.
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples()
    }

    /// Sensor channels per contact.
    #[getter]
    fn channels(&self) -> usize {
        self.inner.channels()
    }

    /// Location axes, first slowest: a list of `(name, unit, origin, step, classes)`.
    #[getter]
    fn location_axes(&self) -> Vec<(String, String, f64, f64, usize)> {
        axes_tuples(self.inner.space())
    }

    /// Identity labels, in identity-index order.
    #[getter]
    fn identity_labels(&self) -> Vec<String> {
        self.inner.space().identity().labels.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "HistogramModel({} joint classes, {} samples x {} channels, {} bins, epsilon {:e})",
            self.inner.n_classes(),
            self.inner.samples(),
            self.inner.channels(),
            self.inner.bins(),
            self.inner.params().epsilon()
        )
    }
}

//! `abp.Belief`: the joint where-what posterior [P000 Eqs. 3-10].

use abp_core::ClassMove;
use abp_filter::{Belief, stop_decision};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::arrays::{contiguous, values};
use crate::error::PyAbpError;
use crate::model::PyModel;

/// The joint posterior `P(x_l, w_i | z_1:t)` over a model's `N = N_loc * N_id` classes,
/// location-major (`n = l * n_id + i`); always finite, non-negative and normalised.
#[pyclass(name = "Belief", module = "abp")]
pub struct PyBelief {
    inner: Belief,
}

#[pymethods]
impl PyBelief {
    /// The uniform prior `P(c_n) = 1/N` over `model`'s joint classes.
    #[staticmethod]
    fn uniform(model: &PyModel) -> Self {
        Self {
            inner: Belief::uniform(model.inner.space()),
        }
    }

    /// Bayes' rule with one log-likelihood row `log P(z_t | c_n)` [P000 Eqs. 3-4],
    /// e.g. `HistogramModel.log_likelihood(tap)`. Returns the log marginal likelihood
    /// `log P(z_t | z_1:t-1)`. On error the belief is unchanged.
    fn update_log(&mut self, row: &Bound<'_, PyAny>) -> PyResult<f64> {
        let view = contiguous::<f64>(row, "row", "float64")?;
        let row = values(&view, "row")?;
        Ok(self.inner.update_log(row).map_err(PyAbpError::from)?)
    }

    /// Shifts the belief after the sensor executed `move` (per-axis class deltas,
    /// [P000 Eq. 10]); classes shifted in from outside the grid get the uniform value.
    #[pyo3(name = "shift")]
    fn shift_by(&mut self, r#move: Vec<i64>) -> PyResult<()> {
        let mv = ClassMove::new(&r#move).map_err(|e| PyAbpError::arg("move", e.to_string()))?;
        self.inner.shift(&mv).map_err(PyAbpError::from)?;
        Ok(())
    }

    /// Back to the uniform prior.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The joint probabilities, float64 `[n_classes]` (a copy).
    #[getter]
    fn probs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.probs().to_vec().into_pyarray(py)
    }

    /// `P(w_i | z_1:t)`, float64 `[n_id]` [P000 Eq. 6].
    fn identity_marginal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.identity_marginal().into_pyarray(py)
    }

    /// `P(x_l | z_1:t)`, float64 `[n_loc]` [P000 Eq. 5].
    fn location_marginal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.location_marginal().into_pyarray(py)
    }

    /// The stop decision [P000 Eq. 7]: the MAP identity if its marginal is strictly
    /// above `theta_id`, else `None`. Meaningful after at least one update.
    fn stop(&self, theta_id: f64) -> PyResult<Option<usize>> {
        if !theta_id.is_finite() {
            return Err(
                PyAbpError::arg("theta_id", format!("must be finite, got {theta_id}")).into(),
            );
        }
        Ok(stop_decision(&self.inner.identity_marginal(), theta_id))
    }

    /// MAP identity index.
    fn map_identity(&self) -> usize {
        self.inner.map_identity()
    }

    /// MAP flat location index.
    fn map_location(&self) -> usize {
        self.inner.map_location()
    }

    /// Number of joint classes.
    #[getter]
    fn n_classes(&self) -> usize {
        self.inner.len()
    }

    /// Number of location classes.
    #[getter]
    fn n_loc(&self) -> usize {
        self.inner.n_loc()
    }

    /// Number of identity classes.
    #[getter]
    fn n_id(&self) -> usize {
        self.inner.n_id()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Belief({} joint classes, MAP identity {}, MAP location {})",
            self.inner.len(),
            self.inner.map_identity(),
            self.inner.map_location()
        )
    }
}

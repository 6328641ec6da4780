//! `abp.Session`: the online session of `abp-loop` (location-steered or action-chosen).

use std::sync::{Arc, Mutex, MutexGuard};

use abp_bridge::{AnySession, AnyStep, BridgeError, PolicyKind, Served, SessionSpec};
use abp_core::ContactRef;
use abp_loop::{ActionModel, ActionModelKind, ThresholdDecision};
use abp_model::{DEFAULT_BINS, DEFAULT_EPSILON, HistogramModel, HistogramParams};
use numpy::{IntoPyArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{check_rank, contiguous, values};
use crate::dataset::PyDataset;
use crate::error::PyAbpError;
use crate::model::{PyModel, bin_range};

impl From<BridgeError> for PyAbpError {
    fn from(e: BridgeError) -> Self {
        match e.field_name() {
            Some(field) => PyAbpError::arg(field.to_string(), strip_field(&e.to_string())),
            None => PyAbpError::arg("session", e.to_string()),
        }
    }
}

/// `field `x`: reason` without its prefix (the Python error adds its own).
fn strip_field(text: &str) -> String {
    match text
        .strip_prefix("field `")
        .and_then(|t| t.split_once("`: "))
    {
        Some((_, reason)) => reason.to_string(),
        None => text.to_string(),
    }
}

/// The location model, the action model and the training split a session is built over.
type Models = (
    Option<Arc<HistogramModel>>,
    Option<Arc<ActionModel>>,
    Option<Arc<abp_core::ContactSet>>,
);

/// An online perception session.
///
/// Location-steered (policies `passive`, `fixation`, `fixation_noise`; paper 000): each
/// `observe(tap)` returns the marginals, the decisions and `next_move`; execute the move
/// and report what was executed with `moved(move)` (or `observe(tap, moved=...)`) before
/// the next contact. Action-chosen (policies `random`, `intrinsic`, `info_gain_actions`;
/// paper 002; needs a `Dataset` with one location axis, the action): take each contact at
/// `next_action`. The information-gain policies (`info_gain`, `info_gain_actions`)
/// predict contacts from held-out rows of the training split (of the `Dataset` given, or
/// of `train` with a `HistogramModel`).
#[pyclass(name = "Session", module = "abp", frozen)]
pub struct PySession {
    inner: Mutex<AnySession>,
}

impl PySession {
    fn lock(&self) -> Result<MutexGuard<'_, AnySession>, PyAbpError> {
        self.inner
            .lock()
            .map_err(|_| PyAbpError::arg("session", "a previous call panicked; make a new session"))
    }
}

fn decision_dict<'py>(py: Python<'py>, d: &ThresholdDecision) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("threshold", d.threshold)?;
    out.set_item("contacts", d.contacts)?;
    out.set_item("identity", d.identity)?;
    out.set_item("location", d.location)?;
    out.set_item("capped", d.capped)?;
    Ok(out)
}

fn step_dict(py: Python<'_>, step: AnyStep) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    let decisions = match &step {
        AnyStep::Tapper(s) => &s.decisions,
        AnyStep::Action(s) => &s.decisions,
    };
    let list = PyList::empty(py);
    for d in decisions {
        list.append(decision_dict(py, d)?)?;
    }
    out.set_item(
        "decision",
        match decisions.last() {
            Some(d) => decision_dict(py, d)?.into_any(),
            None => py.None().into_bound(py),
        },
    )?;
    out.set_item("decisions", list)?;
    match step {
        AnyStep::Tapper(s) => {
            out.set_item("contacts", s.contacts)?;
            out.set_item("identity_marginal", s.identity_marginal.into_pyarray(py))?;
            out.set_item("location_marginal", s.location_marginal.into_pyarray(py))?;
            out.set_item("map_identity", s.map_identity)?;
            out.set_item("map_location", s.map_location)?;
            out.set_item("max_identity", s.max_identity)?;
            out.set_item("done", s.done)?;
            out.set_item("next_move", s.next_move.map(|m| m.deltas().to_vec()))?;
        }
        AnyStep::Action(s) => {
            out.set_item("contacts", s.contacts)?;
            out.set_item("action", s.action)?;
            out.set_item("identity_marginal", s.identity_marginal.into_pyarray(py))?;
            out.set_item("map_identity", s.map_identity)?;
            out.set_item("max_identity", s.max_identity)?;
            out.set_item("done", s.done)?;
            out.set_item("next_action", s.next_action)?;
        }
    }
    Ok(out)
}

fn thresholds(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(vec![v]);
    }
    obj.extract::<Vec<f64>>()
        .map_err(|_| PyAbpError::arg("theta_id", "must be a number or a list of numbers").into())
}

#[pymethods]
impl PySession {
    /// A session over `model` (a `HistogramModel`, or a `Dataset` to train on) with the
    /// `policy` and options of `abp_bridge::SessionSpec` (the same as the bridge's
    /// `configure`): `theta_id` one threshold or an ascending list in (0, 1); `theta_loc`
    /// in [0, 1]; `fixation` physical units per axis (default the grid centre); `sigma`
    /// class units (`fixation_noise`); `initial` the first actions (action policies);
    /// `bins`/`epsilon`/`range`/`model_kind` train a `Dataset` (`model_kind`:
    /// `"per-orientation"` or `"per-object"`, action sessions); `stride`, `max_hypotheses`,
    /// `mass_fraction` tune information gain; `train` is the `Dataset` a `HistogramModel`
    /// was fitted on (its training split feeds the `info_gain` predictor).
    #[new]
    #[pyo3(signature = (model, policy = "fixation", theta_id = None, *, theta_loc = 0.0,
        fixation = None, sigma = None, initial = None, max_contacts = 100, min_contacts = 1,
        seed = 0, bins = DEFAULT_BINS, epsilon = DEFAULT_EPSILON, range = "per-channel",
        model_kind = "per-orientation", stride = None, max_hypotheses = None,
        mass_fraction = None, train = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        model: &Bound<'_, PyAny>,
        policy: &str,
        theta_id: Option<&Bound<'_, PyAny>>,
        theta_loc: f64,
        fixation: Option<Vec<f64>>,
        sigma: Option<&Bound<'_, PyAny>>,
        initial: Option<Vec<usize>>,
        max_contacts: u32,
        min_contacts: u32,
        seed: u64,
        bins: usize,
        epsilon: f64,
        range: &str,
        model_kind: &str,
        stride: Option<&Bound<'_, PyAny>>,
        max_hypotheses: Option<usize>,
        mass_fraction: Option<f64>,
        train: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let kind = PolicyKind::parse(policy).map_err(PyAbpError::from)?;
        let theta_id = match theta_id {
            Some(t) => thresholds(t)?,
            None => {
                return Err(
                    PyAbpError::arg("theta_id", "missing: give one threshold or a list").into(),
                );
            }
        };
        let mut spec = SessionSpec::new(kind, theta_id);
        spec.theta_loc = theta_loc;
        spec.fixation = fixation;
        spec.sigma =
            match sigma {
                None => None,
                Some(s) => Some(thresholds(s).map_err(|_| {
                    PyAbpError::arg("sigma", "must be a number or a list of numbers")
                })?),
            };
        spec.initial = initial.unwrap_or_default();
        spec.max_contacts = max_contacts;
        spec.min_contacts = min_contacts;
        spec.seed = seed;
        spec.stride = match stride {
            None => None,
            Some(s) => Some(if let Ok(v) = s.extract::<usize>() {
                vec![v]
            } else {
                s.extract::<Vec<usize>>().map_err(|_| {
                    PyAbpError::arg("stride", "must be a class count or a list of them (>= 1)")
                })?
            }),
        };
        if let Some(v) = max_hypotheses {
            spec.info.max_hypotheses = v;
        }
        if let Some(v) = mass_fraction {
            spec.info.mass_fraction = v;
        }
        let params = HistogramParams {
            bins,
            epsilon,
            range: bin_range(range)?,
        };
        let train_split = match train {
            None => None,
            Some(t) => Some(Arc::new(
                t.cast::<PyDataset>()
                    .map_err(|_| PyAbpError::arg("train", "must be an abp.Dataset"))?
                    .get()
                    .inner
                    .train
                    .clone(),
            )),
        };
        let (tapper, action, train_split): Models = if let Ok(m) = model.cast::<PyModel>() {
            (Some(Arc::clone(&m.get().inner)), None, train_split)
        } else if let Ok(d) = model.cast::<PyDataset>() {
            if train_split.is_some() {
                return Err(PyAbpError::arg(
                    "train",
                    "only with a HistogramModel: a Dataset's own training split is used",
                )
                .into());
            }
            let data = Arc::clone(&d.get().inner);
            let kind_model = match model_kind {
                "per-orientation" | "per_orientation" => ActionModelKind::PerOrientation,
                "per-object" | "per_object" => ActionModelKind::PerObject,
                other => {
                    return Err(PyAbpError::arg(
                        "model_kind",
                        format!("must be \"per-orientation\" or \"per-object\", got {other:?}"),
                    )
                    .into());
                }
            };
            py.detach(|| -> Result<_, PyAbpError> {
                if kind.is_action() {
                    let m = ActionModel::train(&data.space, &data.train, &params, kind_model)
                        .map_err(|e| PyAbpError::arg("model", e.to_string()))?;
                    Ok((None, Some(Arc::new(m)), Some(Arc::new(data.train.clone()))))
                } else {
                    let valid = params.check()?;
                    let m = HistogramModel::train(&data.space, &data.train, &valid)?;
                    Ok((Some(Arc::new(m)), None, Some(Arc::new(data.train.clone()))))
                }
            })?
        } else {
            return Err(PyAbpError::arg(
                "model",
                "must be an abp.HistogramModel or an abp.Dataset",
            )
            .into());
        };
        let served = Served::new(tapper, action, train_split, "python");
        let session = py
            .detach(|| AnySession::new(&spec, &served))
            .map_err(PyAbpError::from)?;
        Ok(Self {
            inner: Mutex::new(session),
        })
    }

    /// Takes one contact `tap` (`[samples, channels]`), after reporting the executed
    /// `moved` (per-axis class deltas) when the previous step asked for a move.
    /// Returns a dict: `contacts`, `identity_marginal`, (`location_marginal`,
    /// `map_location`, `next_move` | `action`, `next_action`), `map_identity`,
    /// `max_identity`, `decisions` (thresholds decided at this contact), `decision` (the
    /// last of them, or None) and `done`.
    #[pyo3(signature = (tap, moved = None))]
    fn observe<'py>(
        &self,
        py: Python<'py>,
        tap: &Bound<'py, PyAny>,
        moved: Option<Vec<i64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let view = contiguous::<f64>(tap, "tap", "float64")?;
        let shape = view.shape();
        check_rank(shape, 2, "tap", "[samples, channels]")?;
        let mut session = self.lock()?;
        let (samples, channels) = session.contact_shape();
        if (shape[0], shape[1]) != (samples, channels) {
            return Err(PyAbpError::arg(
                "tap",
                format!(
                    "has {} samples x {} channels; the model expects {samples} x {channels}",
                    shape[0], shape[1]
                ),
            )
            .into());
        }
        let contact = ContactRef::new(samples, channels, values(&view, "tap")?)
            .map_err(|e| PyAbpError::arg("tap", e.to_string()))?;
        if let Some(m) = moved {
            session.moved(&m).map_err(PyAbpError::from)?;
        }
        let step = session.observe(contact).map_err(PyAbpError::from)?;
        drop(session);
        step_dict(py, step)
    }

    /// Takes one contact the caller scored: `row` is `log P(z | class)` (joint classes for
    /// a location-steered session, objects for an action-chosen one).
    #[pyo3(signature = (row, moved = None))]
    fn observe_log_likelihood<'py>(
        &self,
        py: Python<'py>,
        row: &Bound<'py, PyAny>,
        moved: Option<Vec<i64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let view = contiguous::<f64>(row, "row", "float64")?;
        let mut session = self.lock()?;
        if let Some(m) = moved {
            session.moved(&m).map_err(PyAbpError::from)?;
        }
        let step = session
            .observe_log_likelihood(values(&view, "row")?)
            .map_err(|e| match e {
                BridgeError::Loop(abp_loop::LoopError::Filter(f)) => {
                    PyAbpError::arg("row", f.to_string())
                }
                BridgeError::Loop(abp_loop::LoopError::LengthMismatch {
                    expected, found, ..
                }) => PyAbpError::arg("row", format!("has {found} entries, expected {expected}")),
                other => other.into(),
            })?;
        drop(session);
        step_dict(py, step)
    }

    /// Reports the move the robot executed (per-axis class deltas) after a step that
    /// asked for one; the belief is shifted by it [P000 Eq. 10].
    fn moved(&self, r#move: Vec<i64>) -> PyResult<()> {
        self.lock()?.moved(&r#move).map_err(PyAbpError::from)?;
        Ok(())
    }

    /// Starts a new trial: uniform belief, policy reset, random stream restarted.
    fn reset(&self) -> PyResult<()> {
        self.lock()?.reset().map_err(PyAbpError::from)?;
        Ok(())
    }

    /// `"tapper"` (location-steered) or `"action"` (action-chosen).
    #[getter]
    fn kind(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.kind())
    }

    /// Contacts of the current trial.
    #[getter]
    fn contacts(&self) -> PyResult<u32> {
        Ok(self.lock()?.contacts())
    }

    /// The action of the next contact (action sessions; None when done).
    #[getter]
    fn next_action(&self) -> PyResult<Option<usize>> {
        Ok(self.lock()?.next_action())
    }

    /// The move asked for and not yet reported (location-steered sessions).
    #[getter]
    fn pending_move(&self) -> PyResult<Option<Vec<i64>>> {
        Ok(self.lock()?.pending_move().map(|m| m.deltas().to_vec()))
    }

    /// `(samples, channels)` of a contact.
    #[getter]
    fn contact_shape(&self) -> PyResult<(usize, usize)> {
        Ok(self.lock()?.contact_shape())
    }
}

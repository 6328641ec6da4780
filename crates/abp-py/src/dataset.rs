//! `abp.Dataset` and `abp.read_dataset`: the on-disk dataset format as numpy arrays.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_data::{Dataset, Manifest, Split, TapDtype};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::arrays::{check_rank, contiguous, values};
use crate::error::{PyAbpError, Result};

/// A checked dataset: manifest, class space, train and test contacts.
///
/// The arrays are those on disk: `train_taps`/`test_taps` are float64
/// `[taps, samples, channels]`, `train_labels`/`test_labels` int64 `[taps, n_axes + 1]`
/// (per-axis location class, then identity). Each is built once on first access and
/// returned read-only.
#[pyclass(name = "Dataset", module = "abp", frozen)]
pub struct PyDataset {
    pub(crate) inner: Arc<Dataset>,
    /// train taps, train labels, test taps, test labels.
    cache: [OnceLock<Py<PyAny>>; 4],
}

impl PyDataset {
    pub(crate) fn new(inner: Dataset) -> Self {
        Self {
            inner: Arc::new(inner),
            cache: Default::default(),
        }
    }

    fn taps(&self, py: Python<'_>, split: Split) -> PyResult<Py<PyAny>> {
        let slot = &self.cache[if split == Split::Train { 0 } else { 2 }];
        cached(py, slot, || {
            let set = self.inner.split(split);
            let array = PyArray1::from_slice(py, set.values()).reshape([
                set.len(),
                set.samples(),
                set.channels(),
            ])?;
            Ok(array.into_any())
        })
    }

    fn labels(&self, py: Python<'_>, split: Split) -> PyResult<Py<PyAny>> {
        let slot = &self.cache[if split == Split::Train { 1 } else { 3 }];
        cached(py, slot, || {
            let set = self.inner.split(split);
            let labels = encode_labels(&self.inner.space, set.classes());
            let width = self.inner.space.location().n_axes() + 1;
            let array = PyArray1::from_vec(py, labels).reshape([set.len(), width])?;
            Ok(array.into_any())
        })
    }
}

/// The array in `slot`, made by `make` (and set read-only) on first use.
fn cached<'py>(
    py: Python<'py>,
    slot: &OnceLock<Py<PyAny>>,
    make: impl FnOnce() -> PyResult<Bound<'py, PyAny>>,
) -> PyResult<Py<PyAny>> {
    if let Some(v) = slot.get() {
        return Ok(v.clone_ref(py));
    }
    let array = make()?;
    array.call_method("setflags", (), Some(&[("write", false)].into_py_dict(py)?))?;
    Ok(slot.get_or_init(|| array.unbind()).clone_ref(py))
}

use pyo3::types::IntoPyDict;

/// Dataset label rows (per-axis location classes, then identity), as in `labels.npy`.
pub(crate) fn encode_labels(space: &ClassSpace, classes: &[JointClass]) -> Vec<i64> {
    let grid = space.location();
    let n_axes = grid.n_axes();
    let mut out = Vec::with_capacity(classes.len() * (n_axes + 1));
    for &n in classes {
        let l = space.loc_of(n);
        for a in 0..n_axes {
            out.push(grid.coord(l, a) as i64);
        }
        out.push(space.id_of(n) as i64);
    }
    out
}

/// Joint classes of label rows `[n, n_axes + 1]`; errors name `argument` and the row.
fn decode_labels(space: &ClassSpace, labels: &[i64], argument: &str) -> Result<Vec<JointClass>> {
    let width = space.location().n_axes() + 1;
    let mut coords = vec![0usize; width - 1];
    let mut out = Vec::with_capacity(labels.len() / width);
    for (row, label) in labels.chunks_exact(width).enumerate() {
        let negative = |col: usize| {
            PyAbpError::arg(
                argument,
                format!("row {row}, column {col}: {} is negative", label[col]),
            )
        };
        for (a, c) in coords.iter_mut().enumerate() {
            *c = usize::try_from(label[a]).map_err(|_| negative(a))?;
        }
        let id = usize::try_from(label[width - 1]).map_err(|_| negative(width - 1))?;
        let n = space
            .joint_from_label(&coords, id)
            .map_err(|e| PyAbpError::arg(argument, format!("row {row}: {e}")))?;
        out.push(n);
    }
    Ok(out)
}

/// A contact set from a taps array `[n, samples, channels]` and a labels array `[n, n_axes + 1]`.
fn contact_set(
    space: &ClassSpace,
    taps: &Bound<'_, PyAny>,
    labels: &Bound<'_, PyAny>,
    split: &str,
) -> PyResult<ContactSet> {
    let taps_arg = format!("{split}_taps");
    let labels_arg = format!("{split}_labels");
    let taps = contiguous::<f64>(taps, &taps_arg, "float64")?;
    check_rank(taps.shape(), 3, &taps_arg, "[taps, samples, channels]")?;
    let labels = contiguous::<i64>(labels, &labels_arg, "int64")?;
    let width = space.location().n_axes() + 1;
    let lshape = labels.shape();
    if lshape.len() != 2 || lshape[1] != width {
        return Err(PyAbpError::arg(
            &labels_arg,
            format!(
                "must be an int64 array [taps, {width}] (one column per location axis, then identity), got shape {lshape:?}"
            ),
        )
        .into());
    }
    let (n, samples, channels) = (taps.shape()[0], taps.shape()[1], taps.shape()[2]);
    if lshape[0] != n {
        return Err(PyAbpError::arg(
            &labels_arg,
            format!("has {} rows but `{taps_arg}` has {n} taps", lshape[0]),
        )
        .into());
    }
    let classes = decode_labels(space, values(&labels, &labels_arg)?, &labels_arg)?;
    let set = ContactSet::new(
        samples,
        channels,
        values(&taps, &taps_arg)?.to_vec(),
        classes,
    )
    .map_err(|e| PyAbpError::arg(&taps_arg, e.to_string()))?;
    Ok(set)
}

/// One location axis from a `(name, unit, origin, step, classes)` tuple.
fn location_axis(item: &Bound<'_, PyAny>, index: usize) -> PyResult<LocationAxis> {
    let arg = format!("location[{index}]");
    let (name, unit, origin, step, classes): (String, String, f64, f64, usize) =
        item.extract().map_err(|_| {
            PyAbpError::arg(
                &arg,
                "must be a tuple (name: str, unit: str, origin: float, step: float, classes: int)",
            )
        })?;
    Ok(LocationAxis::new(name, unit, origin, step, classes)
        .map_err(|e| PyAbpError::arg(&arg, e.to_string()))?)
}

#[pymethods]
impl PyDataset {
    /// Builds and checks a dataset from numpy arrays.
    ///
    /// `train_taps`/`test_taps`: float `[taps, samples, channels]`; `train_labels`/`test_labels`:
    /// int `[taps, len(location) + 1]` (per-axis location class, then identity index).
    /// `location`: list of `(name, unit, origin, step, classes)` axes, first slowest (may be
    /// empty); `identity`: the identity labels. Every joint class needs a training tap.
    #[staticmethod]
    #[pyo3(signature = (train_taps, train_labels, test_taps, test_labels, *, location, identity,
        name = "dataset".to_string(), identity_name = "identity".to_string(), identity_unit = None,
        identity_values = None, sample_rate_hz = 1.0))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        train_taps: &Bound<'_, PyAny>,
        train_labels: &Bound<'_, PyAny>,
        test_taps: &Bound<'_, PyAny>,
        test_labels: &Bound<'_, PyAny>,
        location: Vec<Bound<'_, PyAny>>,
        identity: Vec<String>,
        name: String,
        identity_name: String,
        identity_unit: Option<String>,
        identity_values: Option<Vec<f64>>,
        sample_rate_hz: f64,
    ) -> PyResult<Self> {
        let axes = location
            .iter()
            .enumerate()
            .map(|(i, a)| location_axis(a, i))
            .collect::<PyResult<Vec<_>>>()?;
        let identity = Identity::new(identity_name, identity_unit, identity, identity_values)
            .map_err(|e| PyAbpError::arg("identity", e.to_string()))?;
        let space = ClassSpace::new(axes.clone(), identity.clone())
            .map_err(|e| PyAbpError::arg("location", e.to_string()))?;
        let train = contact_set(&space, train_taps, train_labels, "train")?;
        let test = contact_set(&space, test_taps, test_labels, "test")?;
        if (test.samples(), test.channels()) != (train.samples(), train.channels()) {
            return Err(PyAbpError::arg(
                "test_taps",
                format!(
                    "has {} samples x {} channels per tap but `train_taps` has {} x {}",
                    test.samples(),
                    test.channels(),
                    train.samples(),
                    train.channels()
                ),
            )
            .into());
        }
        let manifest = Manifest {
            name,
            channels: train.channels(),
            samples: train.samples(),
            sample_rate_hz,
            location: axes,
            identity,
            description: None,
            sensor: None,
            provenance: Some("abp.Dataset.from_arrays".into()),
        };
        Ok(Self::new(
            Dataset::new(manifest, train, test).map_err(PyAbpError::from)?,
        ))
    }

    /// Writes the dataset to folder `path` (atomically; an existing dataset there is replaced).
    /// `dtype` of `taps.npy`: `"float64"` (bit-exact) or `"float32"`.
    #[pyo3(signature = (path, dtype = "float64"))]
    fn write(&self, py: Python<'_>, path: PathBuf, dtype: &str) -> PyResult<()> {
        let dtype = match dtype {
            "float64" | "f8" | "<f8" => TapDtype::F64,
            "float32" | "f4" | "<f4" => TapDtype::F32,
            other => {
                return Err(PyAbpError::arg(
                    "dtype",
                    format!("must be \"float64\" or \"float32\", got {other:?}"),
                )
                .into());
            }
        };
        let inner = Arc::clone(&self.inner);
        py.detach(move || inner.write(&path, dtype))
            .map_err(PyAbpError::from)?;
        Ok(())
    }

    /// Training taps, float64 `[taps, samples, channels]` (read-only).
    #[getter]
    fn train_taps(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.taps(py, Split::Train)
    }

    /// Training labels, int64 `[taps, n_axes + 1]` (read-only).
    #[getter]
    fn train_labels(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.labels(py, Split::Train)
    }

    /// Test taps, float64 `[taps, samples, channels]` (read-only).
    #[getter]
    fn test_taps(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.taps(py, Split::Test)
    }

    /// Test labels, int64 `[taps, n_axes + 1]` (read-only).
    #[getter]
    fn test_labels(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.labels(py, Split::Test)
    }

    /// Joint test-split class of each test tap (`n = l * n_id + i`), int64 `[taps]`.
    #[getter]
    fn test_classes(&self) -> Vec<usize> {
        self.inner.test.classes().iter().map(|c| c.0).collect()
    }

    /// Joint class of each training tap (`n = l * n_id + i`).
    #[getter]
    fn train_classes(&self) -> Vec<usize> {
        self.inner.train.classes().iter().map(|c| c.0).collect()
    }

    /// Dataset name.
    #[getter]
    fn name(&self) -> String {
        self.inner.manifest.name.clone()
    }

    /// Number of joint classes `N = N_loc * N_id`.
    #[getter]
    fn n_classes(&self) -> usize {
        self.inner.space.len()
    }

    /// Number of location classes `N_loc`.
    #[getter]
    fn n_loc(&self) -> usize {
        self.inner.space.n_loc()
    }

    /// Number of identity classes `N_id`.
    #[getter]
    fn n_id(&self) -> usize {
        self.inner.space.n_id()
    }

    /// Time samples per tap.
    #[getter]
    fn samples(&self) -> usize {
        self.inner.manifest.samples
    }

    /// Sensor channels per sample.
    #[getter]
    fn channels(&self) -> usize {
        self.inner.manifest.channels
    }

    /// Sampling rate of the taps, Hz.
    #[getter]
    fn sample_rate_hz(&self) -> f64 {
        self.inner.manifest.sample_rate_hz
    }

    /// Location axes, first slowest: a list of `(name, unit, origin, step, classes)`.
    #[getter]
    fn location_axes(&self) -> Vec<(String, String, f64, f64, usize)> {
        axes_tuples(&self.inner.space)
    }

    /// Identity labels, in identity-index order.
    #[getter]
    fn identity_labels(&self) -> Vec<String> {
        self.inner.space.identity().labels.clone()
    }

    /// What the identity is (e.g. `"diameter"`).
    #[getter]
    fn identity_name(&self) -> String {
        self.inner.space.identity().name.clone()
    }

    /// A readable name of joint class `n`.
    fn describe_class(&self, n: usize) -> PyResult<String> {
        if n >= self.inner.space.len() {
            return Err(PyAbpError::arg(
                "n",
                format!(
                    "{n} is out of range for {} joint classes",
                    self.inner.space.len()
                ),
            )
            .into());
        }
        Ok(self.inner.describe_class(JointClass(n)))
    }

    fn __repr__(&self) -> String {
        let m = &self.inner.manifest;
        format!(
            "Dataset({:?}: {} train / {} test taps of {} x {}, {} joint classes)",
            m.name,
            self.inner.train.len(),
            self.inner.test.len(),
            m.samples,
            m.channels,
            self.inner.space.len()
        )
    }
}

/// `(name, unit, origin, step, classes)` of each location axis.
pub(crate) fn axes_tuples(space: &ClassSpace) -> Vec<(String, String, f64, f64, usize)> {
    space
        .location()
        .axes()
        .iter()
        .map(|a| (a.name.clone(), a.unit.clone(), a.origin, a.step, a.classes))
        .collect()
}

/// Reads and checks the dataset in folder `path` (the layout of `docs/dataset-format.md`).
#[pyfunction]
pub(crate) fn read_dataset(py: Python<'_>, path: PathBuf) -> PyResult<PyDataset> {
    let dataset = py
        .detach(|| Dataset::read(&path))
        .map_err(PyAbpError::from)?;
    Ok(PyDataset::new(dataset))
}

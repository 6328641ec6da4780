"""abp.Dataset and abp.read_dataset: arrays as on disk, round trips, every error an AbpError."""

import numpy as np
import pytest

import abp
from conftest import CHANNELS, IDS, LOCATION, N_X, SAMPLES, make_arrays


def test_abp_error_is_a_value_error():
    assert issubclass(abp.AbpError, ValueError)


def test_from_arrays_exposes_the_arrays_and_the_class_space(dataset):
    tr, trl, te, tel = make_arrays()
    np.testing.assert_array_equal(dataset.train_taps, tr)
    np.testing.assert_array_equal(dataset.train_labels, trl)
    np.testing.assert_array_equal(dataset.test_taps, te)
    np.testing.assert_array_equal(dataset.test_labels, tel)
    assert dataset.train_taps.dtype == np.float64
    assert dataset.train_labels.dtype == np.int64
    assert dataset.n_classes == N_X * len(IDS)
    assert dataset.location_axes == LOCATION
    assert dataset.identity_labels == IDS
    assert (dataset.samples, dataset.channels) == (SAMPLES, CHANNELS)
    # joint class n = l * n_id + i (location-major)
    assert dataset.test_classes == [int(x * len(IDS) + i) for x, i in tel]


def test_arrays_are_cached_and_read_only(dataset):
    a = dataset.test_taps
    assert a is dataset.test_taps
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1.0


def test_write_then_read_round_trips_bit_exactly(dataset, dataset_dir):
    back = abp.read_dataset(dataset_dir)
    for name in ["train_taps", "train_labels", "test_taps", "test_labels"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(dataset, name))
    assert back.location_axes == dataset.location_axes
    assert back.identity_labels == dataset.identity_labels
    assert back.name == "synthetic"
    assert (dataset_dir / "manifest.ron").is_file()
    assert (dataset_dir / "train" / "taps.npy").is_file()
    # numpy reads what abp wrote
    np.testing.assert_array_equal(np.load(dataset_dir / "test" / "taps.npy"), dataset.test_taps)


def test_float32_write(tmp_path, dataset):
    dataset.write(tmp_path / "f32", dtype="float32")
    back = abp.read_dataset(tmp_path / "f32")
    np.testing.assert_array_equal(back.test_taps, dataset.test_taps.astype(np.float32))
    with pytest.raises(abp.AbpError, match="dtype"):
        dataset.write(tmp_path / "bad", dtype="int8")


def test_inputs_of_other_dtypes_and_layouts_are_converted():
    tr, trl, te, tel = make_arrays()
    ds = abp.Dataset.from_arrays(
        np.asfortranarray(tr).astype(np.float32),
        trl.astype(np.int32),
        te.tolist(),
        tel,
        location=LOCATION,
        identity=IDS,
    )
    np.testing.assert_array_equal(ds.train_taps, tr.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(ds.test_taps, te)


def test_identity_only_dataset():
    rng = np.random.default_rng(3)
    taps = rng.standard_normal((4, 2, 1))
    labels = np.array([[0], [1], [0], [1]])
    ds = abp.Dataset.from_arrays(taps, labels, taps, labels, location=[], identity=["a", "b"])
    assert ds.n_classes == 2 and ds.location_axes == []


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda a: a.__setitem__(0, a[0][:, :, :2]), "train_taps"),
        (lambda a: a.__setitem__(0, a[0][0]), "train_taps"),
        (lambda a: a.__setitem__(1, a[1][:, :1]), "train_labels"),
        (lambda a: a.__setitem__(1, a[1][:-1]), "train_labels"),
        (lambda a: a[3].__setitem__((2, 0), N_X), "test_labels"),
        (lambda a: a[3].__setitem__((1, 1), -1), "test_labels"),
        (lambda a: a[3].__setitem__((1, 1), len(IDS)), "test_labels"),
        (lambda a: a[2].__setitem__((0, 1, 2), np.nan), "test_taps"),
        (lambda a: a.__setitem__(2, "not an array"), "test_taps"),
        (lambda a: a.__setitem__(2, a[2][:, :3]), "test_taps"),
    ],
)
def test_bad_arrays_raise_abp_error_naming_the_argument(change, field):
    arrays = list(make_arrays())
    change(arrays)
    with pytest.raises(abp.AbpError, match=field):
        abp.Dataset.from_arrays(*arrays, location=LOCATION, identity=IDS)


def test_bad_class_space_and_empty_training_class():
    tr, trl, te, tel = make_arrays()
    with pytest.raises(abp.AbpError, match=r"location\[0\]"):
        abp.Dataset.from_arrays(tr, trl, te, tel, location=[("x", "mm", 0.0, -1.0, N_X)], identity=IDS)
    with pytest.raises(abp.AbpError, match=r"location\[0\]"):
        abp.Dataset.from_arrays(tr, trl, te, tel, location=["x"], identity=IDS)
    with pytest.raises(abp.AbpError, match="identity"):
        abp.Dataset.from_arrays(tr, trl, te, tel, location=LOCATION, identity=["a", "a"])
    keep = ~((trl[:, 0] == 0) & (trl[:, 1] == 1))
    with pytest.raises(abp.AbpError, match="train"):
        abp.Dataset.from_arrays(tr[keep], trl[keep], te, tel, location=LOCATION, identity=IDS)


def test_read_errors_name_the_file(tmp_path, dataset_dir):
    with pytest.raises(abp.AbpError, match="manifest.ron"):
        abp.read_dataset(tmp_path / "missing")
    (dataset_dir / "test" / "taps.npy").write_bytes(b"\x93NUMPY garbage")
    with pytest.raises(abp.AbpError, match="taps.npy"):
        abp.read_dataset(dataset_dir)


def test_describe_class(dataset):
    assert "large" in dataset.describe_class(1)
    with pytest.raises(abp.AbpError):
        dataset.describe_class(dataset.n_classes)

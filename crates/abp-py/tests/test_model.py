"""abp.HistogramModel: the numbers of the Rust side, save/load, errors."""

import numpy as np
import pytest

import abp
from conftest import cargo_xtask


def test_matrix_equals_cargo_xtask_likelihood(tmp_path, dataset_dir):
    """The same numbers as `cargo xtask likelihood` (within 1e-12), default and custom options."""
    ds = abp.read_dataset(dataset_dir)
    for options, kwargs in [
        ([], {}),
        (["--bins", "7", "--epsilon", "1e-3", "--range", "global"],
         {"bins": 7, "epsilon": 1e-3, "range": "global"}),
    ]:
        out = tmp_path / "lik.npy"
        cargo_xtask("likelihood", "--dataset", dataset_dir, "--out", out, *options)
        rust = np.load(out)
        model = abp.HistogramModel.fit(ds, **kwargs)
        from_dataset = model.log_likelihood_matrix(ds)
        from_array = model.log_likelihood_matrix(ds.test_taps)
        assert from_dataset.dtype == np.float64
        assert from_dataset.shape == rust.shape == (len(ds.test_taps), ds.n_classes)
        np.testing.assert_allclose(from_dataset, rust, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(from_array, from_dataset)


def test_single_contact_rows_match_the_matrix(dataset, model):
    matrix = model.log_likelihood_matrix(dataset.test_taps)
    for t in range(0, len(dataset.test_taps), 7):
        row = model.log_likelihood(dataset.test_taps[t])
        assert row.shape == (dataset.n_classes,)
        np.testing.assert_allclose(row, matrix[t], rtol=0, atol=1e-12)
    # list and strided inputs give the same row
    tap = dataset.test_taps[0]
    np.testing.assert_array_equal(model.log_likelihood(tap.tolist()), model.log_likelihood(tap))
    strided = np.ascontiguousarray(np.repeat(tap, 2, axis=0))[::2]
    np.testing.assert_array_equal(model.log_likelihood(strided), model.log_likelihood(tap))


def test_matrix_reads_float32_strided_and_list_taps(dataset, model):
    """float32 arrays are read in place (widened exactly); other layouts are converted."""
    taps = dataset.test_taps[:40]
    narrow = taps.astype(np.float32)
    np.testing.assert_array_equal(
        model.log_likelihood_matrix(narrow), model.log_likelihood_matrix(narrow.astype(np.float64)))
    strided = np.repeat(taps, 2, axis=0)[::2]
    assert not strided.flags.c_contiguous
    np.testing.assert_array_equal(model.log_likelihood_matrix(strided), model.log_likelihood_matrix(taps))
    np.testing.assert_array_equal(model.log_likelihood_matrix(taps[:3].tolist()), model.log_likelihood_matrix(taps[:3]))
    bad = narrow.copy()
    bad[5, 2, 1] = np.nan
    with pytest.raises(abp.AbpError, match="taps"):
        model.log_likelihood_matrix(bad)
    with pytest.raises(abp.AbpError, match="taps"):
        model.log_likelihood_matrix(narrow[:, :, :-1].copy())


def test_the_model_decides_the_synthetic_classes(dataset, model):
    """Separable classes: most test taps' MAP joint class is their own."""
    matrix = model.log_likelihood_matrix(dataset.test_taps)
    hits = np.mean(np.argmax(matrix, axis=1) == np.asarray(dataset.test_classes))
    assert hits > 0.8


def test_save_load_round_trip(tmp_path, dataset, model):
    path = tmp_path / "model.bin"
    model.save(path)
    back = abp.HistogramModel.load(path)
    assert (back.n_classes, back.bins, back.epsilon, back.range) == (
        model.n_classes, model.bins, model.epsilon, model.range)
    np.testing.assert_array_equal(
        back.log_likelihood_matrix(dataset.test_taps), model.log_likelihood_matrix(dataset.test_taps))
    assert back.location_axes == dataset.location_axes
    assert back.identity_labels == dataset.identity_labels


def test_errors_are_abp_errors(tmp_path, dataset, model):
    with pytest.raises(abp.AbpError, match="bins"):
        abp.HistogramModel.fit(dataset, bins=1)
    with pytest.raises(abp.AbpError, match="epsilon"):
        abp.HistogramModel.fit(dataset, epsilon=0.0)
    with pytest.raises(abp.AbpError, match="range"):
        abp.HistogramModel.fit(dataset, range="sideways")
    with pytest.raises(abp.AbpError, match="tap"):
        model.log_likelihood(np.zeros((model.samples, model.channels + 1)))
    with pytest.raises(abp.AbpError, match="tap"):
        model.log_likelihood(np.zeros(model.samples))
    with pytest.raises(abp.AbpError, match="tap"):
        model.log_likelihood(np.full((model.samples, model.channels), np.inf))
    with pytest.raises(abp.AbpError, match="tap"):
        model.log_likelihood("abc")
    with pytest.raises(abp.AbpError, match="taps"):
        model.log_likelihood_matrix(np.zeros((2, model.samples, model.channels + 1)))
    with pytest.raises(abp.AbpError, match="taps"):
        model.log_likelihood_matrix(np.zeros((model.samples, model.channels)))
    with pytest.raises(abp.AbpError):
        abp.HistogramModel.load(tmp_path / "missing.bin")
    (tmp_path / "junk.bin").write_bytes(b"not a model at all")
    with pytest.raises(abp.AbpError, match="junk.bin"):
        abp.HistogramModel.load(tmp_path / "junk.bin")

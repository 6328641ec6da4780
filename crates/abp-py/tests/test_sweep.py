"""abp.run_sweep: a RON sweep from a string or a file, on a dataset written by the test."""

import pytest

import abp


def small_solid(dataset_dir):
    return (
        f'Solid(dataset: Dir("{dataset_dir}"), theta_id: [0.5, 0.9], theta_loc: [0.0, 1.0], '
        f"sigma: [1.0], trials: 20, trajectories: 5, max_contacts: 20)"
    )


def test_run_sweep_from_text_and_from_file(tmp_path, dataset_dir):
    out = abp.run_sweep(small_solid(dataset_dir), out=tmp_path / "run1", threads=1)
    assert out == tmp_path / "run1"
    assert (out / "results.csv").is_file()
    config = tmp_path / "small.ron"
    config.write_text(small_solid(dataset_dir))
    out2 = abp.run_sweep(str(config), out=tmp_path / "run2", threads=1)
    assert (out2 / "results.csv").read_bytes() == (out / "results.csv").read_bytes()


def test_bad_configs_raise_abp_error(tmp_path, dataset_dir):
    with pytest.raises(abp.AbpError, match="config string"):
        abp.run_sweep("Solid(trails: 3)", out=tmp_path / "x")
    with pytest.raises(abp.AbpError, match="nope.ron"):
        abp.run_sweep(str(tmp_path / "nope.ron"), out=tmp_path / "x")
    with pytest.raises(abp.AbpError, match="threads"):
        abp.run_sweep(small_solid(dataset_dir), out=tmp_path / "x", threads=0)
    with pytest.raises(abp.AbpError):
        abp.run_sweep(f'Solid(dataset: Dir("{tmp_path / "no-data"}"), trials: 2)', out=tmp_path / "y")

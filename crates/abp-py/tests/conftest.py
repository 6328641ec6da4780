"""Shared fixtures: small synthetic datasets written by the tests themselves."""

import functools
import os
import pathlib
import subprocess

import numpy as np
import pytest

import abp

WORKSPACE = pathlib.Path(__file__).resolve().parents[3]

N_X = 5  # location classes on the one axis
IDS = ["small", "large"]
SAMPLES = 8
CHANNELS = 3


def make_arrays(seed=0, per_class_train=6, per_class_test=3, noise=0.6):
    """Taps whose channel means depend on location and identity, so classes are separable."""
    rng = np.random.default_rng(seed)

    def split(per_class):
        taps, labels = [], []
        for x in range(N_X):
            for i in range(len(IDS)):
                for _ in range(per_class):
                    mean = np.array([x * 1.0, i * 2.0, x + i], dtype=float)
                    taps.append(mean + noise * rng.standard_normal((SAMPLES, CHANNELS)))
                    labels.append([x, i])
        return np.asarray(taps, dtype=np.float64), np.asarray(labels, dtype=np.int64)

    train_taps, train_labels = split(per_class_train)
    test_taps, test_labels = split(per_class_test)
    return train_taps, train_labels, test_taps, test_labels


LOCATION = [("x", "mm", 0.0, 1.0, N_X)]


def make_dataset(seed=0, noise=0.6):
    tr, trl, te, tel = make_arrays(seed, noise=noise)
    return abp.Dataset.from_arrays(
        tr, trl, te, tel, location=LOCATION, identity=IDS, name="synthetic"
    )


@pytest.fixture
def dataset():
    return make_dataset()


@pytest.fixture
def dataset_dir(tmp_path, dataset):
    path = tmp_path / "synthetic"
    dataset.write(path)
    return path


@pytest.fixture
def noisy():
    """A dataset whose classes overlap, so sessions take several contacts."""
    return make_dataset(seed=1, noise=3.0)


@pytest.fixture
def model(dataset):
    return abp.HistogramModel.fit(dataset, bins=10)


@functools.cache
def xtask_binary():
    """The `cargo xtask` binary: `$ABP_XTASK` when set (`.ci/run` points it at the one
    `cargo test --workspace` built; a `cargo build -p xtask` there would rebuild the whole
    graph with other features), else the dev build, built here if needed."""
    path = os.environ.get("ABP_XTASK")
    if path:
        assert os.access(path, os.X_OK), f"ABP_XTASK={path} is not an executable"
        return path
    subprocess.run(["cargo", "build", "-q", "-p", "xtask"], cwd=WORKSPACE, check=True)
    return str(WORKSPACE / "target" / "debug" / "xtask")


def cargo_xtask(*args):
    """Runs `cargo xtask ARGS` (the binary of `xtask_binary`) in the workspace."""
    out = subprocess.run(
        [xtask_binary(), *map(str, args)],
        cwd=WORKSPACE,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, f"cargo xtask {args} failed:\n{out.stderr[-4000:]}"
    return out.stdout

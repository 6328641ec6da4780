"""abp: active Bayesian perception for robot touch, from Python.

numpy bindings of the abp Rust workspace:

- :func:`read_dataset` / :class:`Dataset` — the on-disk dataset format as numpy arrays;
- :class:`HistogramModel` — the histogram measurement model [P000 Eqs. 1-2];
- :class:`Belief` — the joint where-what posterior [P000 Eqs. 3-10];
- :class:`Session` — the online perception session (location-steered or action-chosen);
- :func:`run_sweep` — any sweep ``cargo xtask sweep`` runs.

Every error is an :class:`AbpError` (a ``ValueError``) carrying the Rust error's message.
"""

from ._abp import (
    AbpError,
    Belief,
    Dataset,
    HistogramModel,
    Session,
    read_dataset,
    run_sweep,
)

__all__ = [
    "AbpError",
    "Belief",
    "Dataset",
    "HistogramModel",
    "Session",
    "read_dataset",
    "run_sweep",
]

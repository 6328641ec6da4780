"""Type stubs of the extension module ``abp._abp`` (re-exported by ``abp``)."""

from os import PathLike
from typing import Any, Literal, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

_Path = str | PathLike[str]
_Floats = npt.ArrayLike
_Axis = tuple[str, str, float, float, int]  # (name, unit, origin, step, classes)

class AbpError(ValueError):
    """Every error abp raises; the message is the Rust error's message."""

class Dataset:
    """A checked dataset: manifest, class space, train and test contacts.

    Arrays are those on disk, built once on first access and read-only.
    """

    @staticmethod
    def from_arrays(
        train_taps: _Floats,
        train_labels: npt.ArrayLike,
        test_taps: _Floats,
        test_labels: npt.ArrayLike,
        *,
        location: Sequence[_Axis],
        identity: Sequence[str],
        name: str = "dataset",
        identity_name: str = "identity",
        identity_unit: str | None = None,
        identity_values: Sequence[float] | None = None,
        sample_rate_hz: float = 1.0,
    ) -> Dataset:
        """Builds and checks a dataset.

        Taps are float ``[taps, samples, channels]``; labels int ``[taps, len(location) + 1]``
        (per-axis location class, then identity index). Every joint class needs a training tap.
        """
    def write(self, path: _Path, dtype: Literal["float64", "float32"] = "float64") -> None:
        """Writes the dataset folder atomically (an existing dataset there is replaced)."""
    @property
    def train_taps(self) -> npt.NDArray[np.float64]:
        """Training taps ``[taps, samples, channels]``."""
    @property
    def train_labels(self) -> npt.NDArray[np.int64]:
        """Training labels ``[taps, n_axes + 1]``."""
    @property
    def test_taps(self) -> npt.NDArray[np.float64]:
        """Test taps ``[taps, samples, channels]``."""
    @property
    def test_labels(self) -> npt.NDArray[np.int64]:
        """Test labels ``[taps, n_axes + 1]``."""
    @property
    def train_classes(self) -> list[int]:
        """Joint class ``n = l * n_id + i`` of each training tap."""
    @property
    def test_classes(self) -> list[int]:
        """Joint class ``n = l * n_id + i`` of each test tap."""
    @property
    def name(self) -> str: ...
    @property
    def n_classes(self) -> int:
        """Joint classes ``N = N_loc * N_id``."""
    @property
    def n_loc(self) -> int: ...
    @property
    def n_id(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def sample_rate_hz(self) -> float: ...
    @property
    def location_axes(self) -> list[_Axis]:
        """``(name, unit, origin, step, classes)`` per location axis, first slowest."""
    @property
    def identity_labels(self) -> list[str]: ...
    @property
    def identity_name(self) -> str: ...
    def describe_class(self, n: int) -> str:
        """A readable name of joint class ``n``."""

def read_dataset(path: _Path) -> Dataset:
    """Reads and checks the dataset folder ``path`` (``docs/dataset-format.md``)."""

class HistogramModel:
    """The histogram measurement model [P000 Eqs. 1-2] over a dataset's joint classes."""

    @staticmethod
    def fit(
        dataset: Dataset,
        bins: int = 100,
        epsilon: float = 1e-10,
        range: Literal["per-channel", "global"] = "per-channel",
    ) -> HistogramModel:
        """Trains on the training split; the defaults are ``cargo xtask likelihood``'s."""
    def log_likelihood(self, tap: _Floats) -> npt.NDArray[np.float64]:
        """``log P(z | c_n)`` of one contact ``[samples, channels]``, shape ``[n_classes]``."""
    def log_likelihood_matrix(self, taps: _Floats | Dataset) -> npt.NDArray[np.float64]:
        """``log P(z_t | c_n)`` of taps ``[n, samples, channels]`` (or a dataset's test split), ``[n, n_classes]``."""
    def save(self, path: _Path) -> None:
        """Saves the model (atomic write)."""
    @staticmethod
    def load(path: _Path) -> HistogramModel:
        """Loads and validates a saved model."""
    @property
    def n_classes(self) -> int: ...
    @property
    def n_loc(self) -> int: ...
    @property
    def n_id(self) -> int: ...
    @property
    def bins(self) -> int: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def range(self) -> Literal["per-channel", "global"]: ...
    @property
    def samples(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def location_axes(self) -> list[_Axis]: ...
    @property
    def identity_labels(self) -> list[str]: ...

class Belief:
    """The joint posterior ``P(x_l, w_i | z_1:t)``, location-major (``n = l * n_id + i``)."""

    @staticmethod
    def uniform(model: HistogramModel) -> Belief:
        """The uniform prior over ``model``'s joint classes."""
    def update_log(self, row: _Floats) -> float:
        """Bayes' rule with a log-likelihood row [P000 Eqs. 3-4]; returns ``log P(z_t | z_1:t-1)``."""
    def shift(self, move: Sequence[int]) -> None:
        """Shifts the belief by an executed move, per-axis class deltas [P000 Eq. 10]."""
    def reset(self) -> None:
        """Back to the uniform prior."""
    @property
    def probs(self) -> npt.NDArray[np.float64]:
        """The joint probabilities ``[n_classes]`` (a copy)."""
    def identity_marginal(self) -> npt.NDArray[np.float64]:
        """``P(w_i | z_1:t)``, ``[n_id]`` [P000 Eq. 6]."""
    def location_marginal(self) -> npt.NDArray[np.float64]:
        """``P(x_l | z_1:t)``, ``[n_loc]`` [P000 Eq. 5]."""
    def stop(self, theta_id: float) -> int | None:
        """The MAP identity if its marginal is strictly above ``theta_id`` [P000 Eq. 7], else ``None``."""
    def map_identity(self) -> int: ...
    def map_location(self) -> int: ...
    @property
    def n_classes(self) -> int: ...
    @property
    def n_loc(self) -> int: ...
    @property
    def n_id(self) -> int: ...
    def __len__(self) -> int: ...

class Decision(TypedDict):
    threshold: float
    contacts: int
    identity: int
    location: int | None
    capped: bool

class Session:
    """An online perception session (``abp-loop``), location-steered or action-chosen.

    Location-steered (``passive``, ``fixation``, ``fixation_noise``, ``info_gain``; paper 000):
    execute each step's ``next_move`` and report what was executed (``moved`` or
    ``observe(tap, moved=...)``) before the next contact. Action-chosen (``random``,
    ``intrinsic``, ``info_gain_actions``; paper 002; needs a ``Dataset`` with one location
    axis, the action): take each contact at ``next_action``.

    The information-gain policies predict the next contact from held-out rows of the
    training split (two-fold cross-validation, as the sweeps do): give a ``Dataset``, or a
    ``HistogramModel`` with ``train=`` the ``Dataset`` it was fitted on. ``stride`` (class
    steps between candidate targets per axis, default 2), ``max_hypotheses`` (default 16)
    and ``mass_fraction`` (default 0.99) tune them.
    """

    def __init__(
        self,
        model: HistogramModel | Dataset,
        policy: Literal[
            "passive", "fixation", "fixation_noise", "info_gain", "random", "intrinsic", "info_gain_actions"
        ] = "fixation",
        theta_id: float | Sequence[float] | None = None,
        *,
        theta_loc: float = 0.0,
        fixation: Sequence[float] | None = None,
        sigma: float | Sequence[float] | None = None,
        initial: Sequence[int] | None = None,
        max_contacts: int = 100,
        min_contacts: int = 1,
        seed: int = 0,
        bins: int = 100,
        epsilon: float = 1e-10,
        range: Literal["per-channel", "global"] = "per-channel",
        model_kind: Literal["per-orientation", "per-object"] = "per-orientation",
        stride: int | Sequence[int] | None = None,
        max_hypotheses: int | None = None,
        mass_fraction: float | None = None,
        train: Dataset | None = None,
    ) -> None: ...
    def observe(self, tap: _Floats, moved: Sequence[int] | None = None) -> dict[str, Any]:
        """Takes one contact ``[samples, channels]``.

        Returns ``contacts``, ``identity_marginal``, ``map_identity``, ``max_identity``,
        ``decisions`` (list of :class:`Decision` made at this contact), ``decision`` (the
        last of them or ``None``), ``done``, and ``location_marginal``, ``map_location``,
        ``next_move`` (location-steered) or ``action``, ``next_action`` (action-chosen).
        """
    def observe_log_likelihood(self, row: _Floats, moved: Sequence[int] | None = None) -> dict[str, Any]:
        """Takes a contact the caller scored (``log P(z | class)``)."""
    def moved(self, move: Sequence[int]) -> None:
        """Reports the executed move (class deltas per axis); the belief shifts by it."""
    def reset(self) -> None:
        """A new trial: uniform belief, policy and random stream restarted."""
    @property
    def kind(self) -> Literal["tapper", "action"]: ...
    @property
    def contacts(self) -> int: ...
    @property
    def next_action(self) -> int | None: ...
    @property
    def pending_move(self) -> list[int] | None: ...
    @property
    def contact_shape(self) -> tuple[int, int]: ...

def run_sweep(
    config: str = "solid",
    out: _Path | None = None,
    *,
    datasets_root: _Path | None = None,
    threads: int | None = None,
    resume: bool = False,
) -> Any:
    """Runs any sweep ``cargo xtask sweep`` runs and returns its output folder (a ``pathlib.Path``).

    ``config``: ``"solid"``, ``"rl"``, ``"hand"``, a RON file path or RON text.
    """

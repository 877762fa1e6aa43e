"""Type stubs of the Rust extension module (crates/softskin-py).

Array arguments accept anything ``numpy.asarray`` accepts with a real
dtype (copied: views and non-contiguous arrays are fine); arrays returned
are new float64 arrays (bool arrays where noted).

Sizes: a count given as an argument has a documented cap (``MAX_RIM_MARKERS``,
``MAX_CENTERLINE_POINTS``), over which the call raises ``ValueError`` naming
the argument, its value and the cap. Buffers sized by array arguments (their
copies, and one result row per input row) are allocated fallibly: when the
system will not give one (e.g. under ``ulimit -v``), the call raises
``MemoryError`` naming the argument and the bytes asked for; it never aborts.
"""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = [
    "Chain",
    "ChainController",
    "ChainEstimator",
    "Command",
    "Controller",
    "ConvergenceError",
    "Estimate",
    "Estimator",
    "MAX_CENTERLINE_POINTS",
    "MAX_RIM_MARKERS",
    "Material",
    "MechanicsResult",
    "Model",
    "__version__",
    "chain_presets",
    "closed_loop",
    "estimate_batch",
    "material_names",
    "material_preset",
    "paper_compare",
    "paper_files",
    "paper_judge",
    "paper_max_travel",
    "paper_parse",
    "paper_source",
    "paper_table",
    "paper_tolerances",
    "preset_source",
    "presets",
    "read_log",
    "replay",
    "tracking_error",
    "wren_accuracy",
    "wren_calibrate",
    "wren_design_search",
    "wren_fig3",
    "wren_identify",
    "wren_simulate",
]
__version__: str
MAX_RIM_MARKERS: int
"""Most markers ``Model.rim_markers(n)`` places: 2**20 (a 16 MiB result)."""
MAX_CENTERLINE_POINTS: int
"""Most points ``Model.centerline(state, n)`` computes: 2**20 (a 24 MiB result)."""

_Array = npt.NDArray[np.float64]
_Bools = npt.NDArray[np.bool_]
_Path = Union[str, "os.PathLike[str]"]

class ConvergenceError(RuntimeError):
    """A solve (mechanics, estimate, control) did not converge."""

@final
class MechanicsResult:
    """An equilibrium (or, with ``strict=False``, a failed solve's last iterate)."""

    @property
    def state(self) -> _Array: ...
    @property
    def pressures(self) -> _Array: ...
    @property
    def converged(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def sensor_lengths(self) -> _Array: ...
    @property
    def actuator_lengths(self) -> _Array: ...
    @property
    def path_lengths(self) -> _Array: ...
    @property
    def tensions(self) -> _Array: ...
    @property
    def actuator_tensions(self) -> _Array: ...
    @property
    def sensor_tensions(self) -> _Array: ...
    @property
    def warnings(self) -> List[str]: ...

@final
class Chain:
    """An arm of 1 to 4 segments stacked end to end (docs/chains.md)."""

    @staticmethod
    def load(name_or_path: _Path) -> "Chain":
        """A chain preset (``chain_presets()``), a chain file
        (``[[segments]]``), or a segment's preset or model file as a chain
        of one."""
    @staticmethod
    def from_toml(text: str) -> "Chain": ...
    @property
    def name(self) -> str: ...
    @property
    def n_segments(self) -> int: ...
    @property
    def segment_names(self) -> List[str]: ...
    @property
    def n_actuators(self) -> List[int]: ...
    @property
    def max_pressures(self) -> List[float]: ...
    def centerline(self, states: npt.ArrayLike, n: int = 21) -> npt.NDArray[np.float64]:
        """``n`` points of each segment's deformed centerline, base to top
        of its cylinder, at ``states`` ``(n_segments, 4)`` ->
        ``(n_segments, n, 3)`` (m, in the chain's base frame)."""
    def mechanics(
        self, pressures: Any, warm: Optional[npt.ArrayLike] = None
    ) -> Dict[str, Any]:
        """The equilibrium under ``pressures`` (Pa: one array per segment,
        or one flat array of every segment's actuators in order):
        ``states`` ``(n_segments, 4)``, ``sensor_lengths`` (one array per
        segment, m), ``tip_position`` (m),
        ``tip_orientation`` (x, y, z, w), ``converged``, ``status``,
        ``iterations``, ``evaluations``, ``residual``."""

@final
class ChainController:
    """The chain's feedforward controller (docs/chains.md); keeps its last
    command as the next call's start."""

    def __new__(cls, chain: Chain) -> Self: ...
    def solve(
        self,
        tip: Optional[npt.ArrayLike] = None,
        segment: Optional[int] = None,
        state: Optional[npt.ArrayLike] = None,
        weights: Optional[npt.ArrayLike] = None,
        axis: Optional[npt.ArrayLike] = None,
    ) -> Dict[str, Any]:
        """Pressures for ``tip`` (m; with ``axis``, the direction the tip
        points in, its pose) or ``segment`` with ``state``: a dict of
        ``pressures`` (one array per segment, Pa), ``states``,
        ``tip_position``, ``tip_axis``, ``error``, ``reachable``,
        ``status``, ``iterations``, ``evaluations``, ``starts``."""
    def reset(self) -> None: ...

@final
class ChainEstimator:
    """The chain's state estimator (docs/chains.md): every segment's state,
    and the pressures where not given, from every segment's sensors; each
    estimate is the next tick's prior."""

    def __new__(
        cls,
        chain: Chain,
        *,
        sensor_noise: Optional[float] = None,
        model_noise: Optional[Sequence[float]] = None,
        process_noise: Optional[Sequence[float]] = None,
        pressure_walk: Optional[float] = None,
        pressure_noise: Optional[float] = None,
        exact_model_switch: Optional[float] = None,
        fault_window: Optional[int] = None,
        fault_chi2: Optional[float] = None,
        readmit_chi2: Optional[float] = None,
    ) -> Self: ...
    @property
    def settings(self) -> Dict[str, Any]: ...
    def estimate(
        self,
        lengths: Any,
        pressures: Optional[Any] = None,
        valid: Optional[Any] = None,
    ) -> Dict[str, Any]:
        """One tick from the sensor ``lengths`` (m; per segment or flat):
        ``states``, ``std``, ``covariance``, ``pressures``,
        ``pressure_std``, ``residuals``, ``sensor_chi2``, ``sensor_rows``,
        ``model_error``, ``exact_model_probability``,
        ``exact_model_misfit``, ``sensor_status`` (per segment, per sensor:
        ``"used"``, ``"missing"``, ``"faulty"`` or ``"stuck"``), the
        solve's ``status``,
        ``iterations``, ``evaluations``, ``initial_cost``, ``final_cost``,
        ``cold``."""
    def reset(self) -> None: ...

@final
class Model:
    """A segment model: a validated model file and its core segment."""

    @staticmethod
    def load(name_or_path: _Path) -> "Model":
        """A preset by name, or a model file (TOML; JSON for ``.json``).
        Neither a preset nor an existing file: ``FileNotFoundError`` naming
        the argument and listing the presets."""
    @staticmethod
    def from_dict(d: Dict[str, object]) -> "Model": ...
    @staticmethod
    def from_toml(text: str) -> "Model": ...
    @staticmethod
    def from_json(text: str) -> "Model": ...
    def to_dict(self) -> Dict[str, object]: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    def with_features(self, **features: Union[bool, str]) -> "Model": ...
    def with_set(self, assignment: str) -> "Model": ...
    @property
    def features(self) -> Dict[str, Union[bool, str]]: ...
    @property
    def estimator(self) -> Optional[Dict[str, Any]]:
        """The model file's ``[estimator]`` section as a dict of the keys it
        sets (m, Pa, ticks; ``model_error`` a list of 4), or None. ``Estimator``
        and ``estimate_batch`` take their defaults from it."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def n_paths(self) -> int: ...
    @property
    def n_actuators(self) -> int: ...
    @property
    def n_sensors(self) -> int: ...
    @property
    def max_pressure(self) -> float: ...
    @property
    def length(self) -> float: ...
    @property
    def radius(self) -> float: ...
    @property
    def cap_length(self) -> float: ...
    @property
    def path_names(self) -> List[str]: ...
    def mechanics(
        self,
        pressures: npt.ArrayLike,
        warm: Optional[npt.ArrayLike] = None,
        strict: bool = True,
    ) -> MechanicsResult: ...
    def mechanics_batch(
        self, pressures: npt.ArrayLike, warm_start: bool = True, strict: bool = False
    ) -> _Array:
        """States ``(N, 4)`` for pressure rows ``(N, n_actuators)``; the copy
        of ``pressures`` and the result (32 B a row) are allocated
        fallibly (``MemoryError`` naming ``pressures``)."""
    def sensor_lengths(
        self, state: npt.ArrayLike, pressures: Optional[npt.ArrayLike] = None
    ) -> _Array: ...
    def top_points(
        self, state: npt.ArrayLike, points: Optional[npt.ArrayLike] = None
    ) -> _Array: ...
    def rim_markers(self, n: int = 8) -> _Array:
        """``(n, 2)`` rim marker references (m); ``n <= MAX_RIM_MARKERS``
        (else ``ValueError``)."""
    def centerline(self, state: npt.ArrayLike, n: int = 21) -> _Array:
        """``(n, 3)`` centerline points (m); ``n <= MAX_CENTERLINE_POINTS``
        (else ``ValueError``)."""
    def sensitivity(self, state: npt.ArrayLike, pressures: npt.ArrayLike) -> _Array: ...

@final
class Estimate:
    """One tick's estimate: the state, the actuators' pressures and the
    model's error, with the sensors' standing and the model's fit."""

    @property
    def state(self) -> _Array: ...
    @property
    def covariance(self) -> _Array: ...
    @property
    def pressures(self) -> _Array:
        """``(n_actuators,)`` estimated pressures (Pa): the given ones fused
        with the sensors, or, unknown, from the sensors (in ``[0, P_max]``)."""
    @property
    def pressure_std(self) -> _Array:
        """``(n_actuators,)`` posterior standard deviations of ``pressures`` (Pa)."""
    @property
    def model_error(self) -> _Array:
        """``(4,)`` the model's error ``e = q - g(q, p)`` at the estimate
        (1/m, 1/m, -, rad)."""
    @property
    def model_error_std(self) -> _Array:
        """``(4,)`` posterior standard deviations of ``model_error``."""
    @property
    def data_information(self) -> _Array: ...
    @property
    def data_rank(self) -> int: ...
    @property
    def data_eigenvalues(self) -> _Array: ...
    @property
    def unconstrained_directions(self) -> _Array: ...
    @property
    def residuals(self) -> _Array: ...
    @property
    def standardised(self) -> _Array:
        """``(n_sensors,)`` standardised residuals ``z`` of the innovation
        test (about N(0, 1) under the model); NaN where missing."""
    @property
    def weights(self) -> _Array: ...
    @property
    def modelled_lengths(self) -> _Array: ...
    @property
    def flagged(self) -> _Bools:
        """``(n_sensors,)`` flagged faulty by the innovation test and left out."""
    @property
    def sensor_status(self) -> List[str]:
        """Per sensor: ``"used"``, ``"missing"``, ``"faulty"`` or ``"stuck"``."""
    @property
    def consistency(self) -> Dict[str, Any]:
        """The model's fit: ``chi2`` (float), ``rows`` (int), ``window_mean``
        (float, about 1 under the model) and ``fits`` (bool)."""
    @property
    def predicted(self) -> Optional[_Array]:
        """The model's own equilibrium under the estimated pressures (one
        Newton step from the estimate), or None."""
    @property
    def exact_model_probability(self) -> float:
        """The probability (in [0, 1]) that the model is exact, from the
        estimator's test (``exact_model_switch``); the state is the mixture
        of ``predicted`` (this weight) and the filter's state. 0 where the
        test is off or the tick is not tested (a cold start, pressures
        unknown)."""
    @property
    def exact_model_misfit(self) -> float:
        """The readings' chi-square per sensor row against the exact model's
        prediction, in the sensors' nominal noise (about 1 where the model
        is exact; NaN where the tick is not tested)."""
    @property
    def converged(self) -> bool: ...
    @property
    def status(self) -> str:
        """How the solve ended (the solver's status, e.g. ``"Converged"``)."""
    @property
    def iterations(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def cost(self) -> float: ...

@final
class Estimator:
    """A state estimator: one ``estimate`` call per tick. Every keyword
    left None takes the model's value: its ``[estimator]`` section's
    (``Model.estimator``), else the Rust default (see ``settings``)."""

    def __new__(
        cls,
        model: Model,
        *,
        sensor_noise: Optional[float] = None,
        model_error: Optional[Sequence[float]] = None,
        model_error_ticks: Optional[float] = None,
        model_error_pressure: Optional[float] = None,
        pressure_noise: Optional[float] = None,
        pressure_walk: Optional[float] = None,
        tracking: Optional[bool] = None,
        fault_window: Optional[int] = None,
        fault_chi2: Optional[float] = None,
        drift_chi2: Optional[float] = None,
        readmit_chi2: Optional[float] = None,
        consistency_limit: Optional[float] = None,
        exact_model_switch: Optional[float] = None,
        loss: Optional[str] = None,
        loss_scale: Optional[float] = None,
    ) -> Self: ...
    def estimate(
        self,
        lengths: npt.ArrayLike,
        valid: Optional[npt.ArrayLike] = None,
        pressures: Optional[npt.ArrayLike] = None,
    ) -> Estimate: ...
    def reset(self) -> None: ...
    @property
    def last_state(self) -> Optional[_Array]: ...
    @property
    def settings(self) -> Dict[str, Any]:
        """The settings in use, keyed by the keyword arguments (the model's
        ``[estimator]`` section, else the Rust defaults, where none was given)."""

@overload
def estimate_batch(
    model: Model,
    lengths: npt.ArrayLike,
    pressures: Optional[npt.ArrayLike] = None,
    valid: Optional[npt.ArrayLike] = None,
    *,
    sensor_noise: Optional[float] = None,
    model_error: Optional[Sequence[float]] = None,
    model_error_ticks: Optional[float] = None,
    model_error_pressure: Optional[float] = None,
    pressure_noise: Optional[float] = None,
    pressure_walk: Optional[float] = None,
    tracking: Optional[bool] = None,
    fault_window: Optional[int] = None,
    fault_chi2: Optional[float] = None,
    drift_chi2: Optional[float] = None,
    readmit_chi2: Optional[float] = None,
    consistency_limit: Optional[float] = None,
    exact_model_switch: Optional[float] = None,
    loss: Optional[str] = None,
    loss_scale: Optional[float] = None,
    return_pressures: Literal[False] = False,
) -> Tuple[_Array, _Array]: ...
@overload
def estimate_batch(
    model: Model,
    lengths: npt.ArrayLike,
    pressures: Optional[npt.ArrayLike] = None,
    valid: Optional[npt.ArrayLike] = None,
    *,
    sensor_noise: Optional[float] = None,
    model_error: Optional[Sequence[float]] = None,
    model_error_ticks: Optional[float] = None,
    model_error_pressure: Optional[float] = None,
    pressure_noise: Optional[float] = None,
    pressure_walk: Optional[float] = None,
    tracking: Optional[bool] = None,
    fault_window: Optional[int] = None,
    fault_chi2: Optional[float] = None,
    drift_chi2: Optional[float] = None,
    readmit_chi2: Optional[float] = None,
    consistency_limit: Optional[float] = None,
    exact_model_switch: Optional[float] = None,
    loss: Optional[str] = None,
    loss_scale: Optional[float] = None,
    return_pressures: Literal[True],
) -> Tuple[_Array, _Array, _Array]: ...

@final
class Command:
    """The controller's answer."""

    @property
    def pressures(self) -> _Array: ...
    @property
    def state(self) -> _Array: ...
    @property
    def error(self) -> float: ...
    @property
    def reachable(self) -> bool: ...
    @property
    def at_bounds(self) -> _Bools: ...
    @property
    def status(self) -> str: ...
    @property
    def iterations(self) -> int: ...

@final
class Controller:
    """A feedforward controller: desired state -> pressures in [0, P_max]."""

    def __new__(
        cls, model: Model, *, regularization: float = 0.0, reach_tolerance: float = 1e-8
    ) -> Self: ...
    def solve(
        self, target: npt.ArrayLike, weights: Optional[npt.ArrayLike] = None
    ) -> Command: ...
    def solve_batch(
        self, targets: npt.ArrayLike, weights: Optional[npt.ArrayLike] = None
    ) -> Tuple[_Array, _Array, _Bools]: ...
    def reset(self) -> None: ...

def presets() -> List[str]: ...
def chain_presets() -> List[str]: ...
def preset_source(name: str) -> str: ...
def paper_files() -> List[Tuple[str, str]]: ...
def paper_parse(name: str, body: str) -> Dict[str, Any]: ...
def paper_tolerances() -> List[Tuple[str, float, str]]: ...
def paper_judge(
    quantity: str,
    case: str,
    paper: float,
    model: float,
    units: str,
    source: str,
    kind: str = "reported",
    tolerance: Optional[float] = None,
    relative: bool = False,
    at_least: bool = False,
    magnitude: bool = False,
    note: str = "",
) -> Dict[str, Any]: ...
def paper_compare(
    seeds: Optional[List[str]] = None,
    presets: Optional[List[str]] = None,
    steps: int = 10,
    reading: str = "printed",
) -> List[Dict[str, Any]]: ...
def paper_source(name: str, section: str) -> str: ...
def paper_table(rows: List[Dict[str, Any]]) -> str: ...
def paper_max_travel(model: Model, steps: int = 10) -> float: ...

def closed_loop(
    model: Union[Model, _Path],
    *,
    protocol: str = "spiral",
    truth_set: Optional[Sequence[str]] = None,
    sensor_noise: float = 1e-4,
    rate: float = 1000.0,
    duration: float = 10.0,
    seed: int = 1,
    time_constant: float = 0.05,
    max_rate: Optional[float] = None,
    output: Optional[_Path] = None,
    overwrite: bool = False,
) -> Dict[str, Any]:
    """``softskin loop`` (issue 16): the feedforward and the closed-loop
    runs of ``protocol`` (``"spiral"``, ``"square"``, ``"sweep"``) for
    ``duration`` s at ``rate`` Hz against a plant that is ``model`` with each
    ``key=value`` of ``truth_set`` applied (the effects the model lacks),
    its sensors read with ``sensor_noise`` (m). The estimator and the
    controller use ``model`` unchanged; the closed loop shifts the
    controller's target by the model offset the estimator sees, filtered
    with ``time_constant`` (s); ``max_rate`` limits each pressure's change
    (Pa/s).

    Returns a dict: ``protocol``, ``ticks``, ``rate`` (Hz), ``dt`` (s),
    ``l_max`` (m, the target's travel: eq. 20's normaliser), ``effects``,
    ``sensor_noise`` (m), ``time`` ``(N,)`` (s), ``target`` ``(N, 4)``,
    ``target_weights`` ``(4,)``, ``target_tip`` ``(N, 3)`` (m), ``ratio``
    (closed loop over feedforward eq. 20) and the blocks ``feedforward``
    and ``closed_loop``, each with ``tracking_error_percent`` (eq. 20 between
    the plant's and the target's top-cap centres, %), ``worst_error`` (m),
    ``tick_us`` (``median``, ``max``: estimate + control, us),
    ``command_variation`` (Pa, summed over actuators), ``unreachable``,
    ``estimator_failures``, ``control_failures``, ``plant`` and
    ``estimate`` ``(N, 4)``, ``tip`` ``(N, 3)`` (m), ``pressures``
    ``(N, n_actuators)`` (Pa). With ``output`` the closed-loop run is written
    as an MCAP log (the replay's input topics and ``/loop/target``);
    ``overwrite`` replaces an existing file (``FileExistsError`` otherwise).
    """
    ...

def tracking_error(
    model_points: npt.ArrayLike, tracked_points: npt.ArrayLike, l_max: float
) -> Tuple[float, _Array]:
    """Seed 000 eq. 20 over a run, the workspace's one rule (Rust, shared
    with replay and ``diagnose``): each sample's mean distance between
    ``model_points`` and ``tracked_points`` over its visible markers, over
    ``l_max``; the run's error is the mean over samples of those mean
    distances, over ``l_max`` (a sample with few visible markers weighs as
    much as one with all of them; pooling every marker pair would not).

    ``model_points``, ``tracked_points``: ``(N, k, 3)`` (m; N samples of k
    markers), equal shapes; a tracked marker not seen in a sample is NaN
    (any non-finite coordinate). ``l_max`` (m): finite and > 0. Returns
    ``(error, per_sample)``: a float and an ``(N,)`` array, dimensionless
    (times 100 for %). A sample with no visible marker, or a non-finite
    model point where a marker is visible, is NaN in ``per_sample`` and left
    out of ``error`` (NaN when no sample has a value). A bad shape or
    ``l_max`` raises ``ValueError`` naming the argument.
    """
    ...

def read_log(path: _Path) -> Dict[str, Any]:
    """An MCAP log read whole, as a dict.

    Per topic present (at least one message accepted), a dict of arrays with
    ``time`` (s, float64, ``(N,)``) and ``time_ns`` (int64, ``(N,)``):

    - ``"/skin/sensors"``: ``lengths`` ``(N, n_sensors)`` (NaN: no reading),
      ``valid`` (bool, same shape);
    - ``"/skin/pressures"``: ``pressures`` ``(N, n_actuators)`` (Pa);
    - ``"/mocap/markers"``: ``positions`` ``(N, k, 3)`` (NaN: not seen),
      ``reference`` ``(k, 2)``;
    - ``"/truth/state"``: ``state`` ``(N, 4)``;
    - ``"/softskin/state"`` (replay outputs): ``state`` ``(N, 4)``,
      ``covariance`` ``(N, 4, 4)``, ``data_rank``, ``weights``, ``flagged``,
      ``residuals``, ``modelled_lengths`` ``(N, n_sensors)``, ``converged``,
      ``iterations``, ``cost``, ``marker_error``, ``exact_model_probability``
      ``(N,)`` (in [0, 1]; 0 where not tested, and in outputs written before
      the estimator had the test);
    - ``"/softskin/predicted"``: ``state``, ``pressures``, ``marker_error``.

    A chain's log (docs/log-format.md, "Chains": the segments' sensors and
    pressures side by side, base first) has ``"/truth/states"``: ``states``
    ``(N, n_segments, 4)``; its replay's output has per segment ``i``
    ``"/softskin/segments/i/state"`` and ``"/softskin/segments/i/predicted"``,
    each as ``"/softskin/state"`` and ``"/softskin/predicted"`` for that
    segment's sensors and actuators.

    Also ``"model"`` (a :class:`Model` or None; None for a chain's log),
    ``"chain"`` (a :class:`Chain` for a chain's log, else None),
    ``"model_source"`` (str or None), ``"problems"`` (list of str: bad records, left out), ``"complete"``
    (False: the file could not be read to its end) and ``"metadata"``
    (name -> dict of str). OSError when the file cannot be read, ValueError
    when it is not MCAP.
    """

# a str is also a Sequence[str]: the first overload wins for it (typeshed's way)
@overload
def replay(  # type: ignore[overload-overlap]
    paths: _Path,
    output_dir: Optional[_Path] = None,
    outputs: Optional[_Path] = None,
    *,
    model: Optional[_Path] = None,
    force: bool = False,
    threads: int = 0,
    topics: Optional[Sequence[str]] = None,
    start: Optional[float] = None,
    end: Optional[float] = None,
    body_rate: float = 30.0,
    compression: str = "zstd",
    estimator: Optional[Dict[str, Any]] = None,
    tracking: bool = True,
) -> Dict[str, Any]:
    """Replays MCAP logs through the estimator, as ``softskin replay`` does.

    ``paths``: one log, or a list (or tuple) of logs replayed at once over
    ``threads`` threads in all (0: one per core; several files run at once,
    each file's pipeline gets the rest). The GIL is released for the whole
    replay, so Python threads, Ray or Dask tasks can run it side by side.
    Each output goes to ``outputs`` (one path, or a list with one per
    input), else into ``output_dir`` as ``NAME.replay.mcap`` (the folder is
    created when missing), else beside its input. Two inputs that would
    write the same output, or an output that is another input, raise
    ``ValueError`` before anything runs. ``model``: a preset name or model
    file that overrides each log's attachment; ``force`` replaces existing
    outputs (``FileExistsError`` otherwise); ``topics``: the input topics
    read (default all); ``start``/``end``: log times in s (inclusive);
    ``body_rate``: Hz of log time of the 3-D view (0: every sample);
    ``compression``: ``"zstd"``, ``"lz4"`` or ``"none"``; ``estimator``: a
    dict of ``[estimator]`` keys (the model file's names and SI units,
    e.g. ``{"sensor_noise": 3e-5, "model_error": [0.1, 0.1, 1e-3, 1e-2]}``)
    that win over each model's section, as the CLI's flags do (an unknown
    key or a bad value raises ``ValueError`` naming it); ``tracking=False``
    makes every sample a cold start. A chain's log (docs/log-format.md,
    "Chains") goes through the chain estimator: of ``estimator`` it takes
    ``sensor_noise``, ``pressure_noise``, ``pressure_walk``,
    ``exact_model_switch``, ``fault_window``, ``fault_chi2``,
    ``readmit_chi2`` and ``model_error`` (others raise).

    Returns, per file, the dict of ``softskin replay --json`` (without the
    input summary ``log``): ``input``, ``output``, ``model``,
    ``estimator``, ``chain`` (a chain's log only: ``segments``, the chain
    estimator's settings, per-segment RMS errors), ``complete`` (False: the input ended early; the output
    holds everything before, ``error`` says where), ``error``, ``samples``
    (``input == output + rejected``, ``rejected_by_reason``, ...),
    ``records``, ``solver``, ``markers`` (eq. 20, or None), ``truth``,
    ``diagnostics`` and ``wall_time`` (s). One path: its dict, and a file
    that cannot be replayed raises (``OSError`` and its subclasses for
    files, ``ValueError`` for one that is not MCAP or a bad model). A list:
    a list of dicts in its order, where a file that could not be replayed
    is ``{"input", "output", "complete": False, "error", "failed": True,
    "exception"}`` (the exception the call with it alone raises) and the
    others are replayed all the same. Bad arguments raise ``ValueError``
    naming them.
    """
    ...

@overload
def replay(
    paths: Sequence[_Path],
    output_dir: Optional[_Path] = None,
    outputs: Optional[Sequence[_Path]] = None,
    *,
    model: Optional[_Path] = None,
    force: bool = False,
    threads: int = 0,
    topics: Optional[Sequence[str]] = None,
    start: Optional[float] = None,
    end: Optional[float] = None,
    body_rate: float = 30.0,
    compression: str = "zstd",
    estimator: Optional[Dict[str, Any]] = None,
    tracking: bool = True,
) -> List[Dict[str, Any]]: ...

@final
class Material:
    """A preset host material: an incompressible hyperelastic law (Pa)."""

    @property
    def name(self) -> str: ...
    @property
    def law(self) -> str: ...
    @property
    def product(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def estimate(self) -> bool: ...
    @property
    def stretch_range(self) -> Tuple[float, float]: ...
    @property
    def mu0(self) -> float: ...
    @property
    def e0(self) -> float: ...
    @overload
    def uniaxial_stress(self, stretch: float) -> float: ...
    @overload
    def uniaxial_stress(self, stretch: npt.ArrayLike) -> Union[float, _Array]: ...
    @overload
    def biaxial_stress(self, stretch: float) -> float: ...
    @overload
    def biaxial_stress(self, stretch: npt.ArrayLike) -> Union[float, _Array]: ...
    @overload
    def planar_stress(self, stretch: float) -> float: ...
    @overload
    def planar_stress(self, stretch: npt.ArrayLike) -> Union[float, _Array]: ...
    @overload
    def stress(self, mode: str, stretch: float) -> float: ...
    @overload
    def stress(self, mode: str, stretch: npt.ArrayLike) -> Union[float, _Array]: ...
    @overload
    def tangent(self, mode: str, stretch: float) -> float: ...
    @overload
    def tangent(self, mode: str, stretch: npt.ArrayLike) -> Union[float, _Array]: ...
    def energy(self, stretches: npt.ArrayLike) -> Union[float, _Array]: ...
    @staticmethod
    def fit(
        law: str,
        curves: Sequence[Any],
        terms: int = 1,
        convention: str = "classic",
        max_iters: int = 200,
        ogden_starts: int = 4,
    ) -> Dict[str, Any]:
        """Fits ``law`` to ``curves`` ``[(mode, stretch, stress[, sigma])]``.

        A dict with ``material`` (a :class:`Material` named ``"fit"``),
        ``law``, ``convention`` (Ogden: ``"classic"``/``"abaqus"``, else None),
        ``names``, ``units``, ``values``, ``std`` (arrays), ``covariance``
        ``(p, p)``, ``points``, ``sigma_given``, ``residual_variance``, ``rms``
        (Pa), ``r2``, ``solver`` (``method``, ``status``, ``converged``,
        ``iterations``, ``cost``, ``final_step``, ``starts``), ``stable``,
        ``drucker`` (``range``, ``points_per_mode``, ``unstable``: list of
        ``(mode, stretch, tangent)``), ``ranges`` (mode -> ``(min, max)``),
        ``inadmissible`` (str or None) and ``warnings`` (list of str). Use
        ``softskin.materials.fit``.
        """

def material_preset(name: str) -> Material: ...
def material_names() -> List[str]: ...
def wren_simulate(
    theta0_deg: float = 55.0,
    pressure: float = 1e5,
    load_steps: int = 200,
    nodes: int = 21,
    design: Optional[Dict[str, Any]] = None,
    materials: Optional[Dict[str, Any]] = None,
    reading: str = "printed",
) -> Dict[str, Any]: ...
def wren_identify(
    scaling: str = "paper",
    threshold: float = 1.0,
    de: float = 75e6,
    dnu: float = 0.1,
    reading: str = "printed",
) -> Dict[str, Any]: ...
def wren_accuracy(
    theta0_levels: int = 10,
    levels: int = 2,
    pressures: Optional[List[float]] = None,
    dnu: Optional[List[float]] = None,
    reference_dnu: float = 0.1,
    theta0_min_deg: float = 40.0,
    theta0_max_deg: float = 85.0,
    reading: str = "printed",
) -> Dict[str, Any]: ...
def wren_calibrate(
    measurements: Optional[List[Dict[str, Any]]] = None,
    truth: Optional[Dict[str, Any]] = None,
    noise: bool = True,
    seed: int = 1,
    reading: str = "printed",
) -> Dict[str, Any]: ...
def wren_design_search(
    levels: Tuple[int, int, int, int, int] = (3, 10, 3, 3, 8),
    refine: int = 5,
    keep: int = 10,
    materials: Optional[Dict[str, Any]] = None,
    min_rotation_deg: float = 15.0,
    max_translation: float = 1e-4,
    pressure: float = 1e5,
    reading: str = "printed",
) -> Dict[str, Any]: ...
def wren_fig3(
    theta0_deg: Optional[Sequence[float]] = None,
    length: float = 0.040,
    radius: float = 0.012,
    phi_end_deg: float = -40.0,
    points: int = 41,
) -> Dict[str, _Array]: ...

# --- softskin.spa: seed 001's PneuNet reduced-order bending model (softskin-spa)

__all__ += ["spa_bend", "spa_calibration"]


def spa_calibration() -> Dict[str, float]: ...
def spa_bend(
    pressures: npt.ArrayLike,
    material: str = "dragonskin10",
    yeoh: Optional[Tuple[float, float, float]] = None,
    geometry: Optional[Dict[str, Any]] = None,
    pressure_factor: Optional[float] = None,
    strain_factor: Optional[float] = None,
) -> Dict[str, _Array]: ...

# --- softskin.diagnose / softskin.factorial: the missing effect named (softskin-fit, issue 6)

__all__ += ["diagnose", "factorial"]


def diagnose(
    log: Optional[_Path] = None,
    *,
    model: Union[Model, Chain, _Path, None] = None,
    pressures: Optional[npt.ArrayLike] = None,
    sensors: Optional[npt.ArrayLike] = None,
    markers: Optional[npt.ArrayLike] = None,
    marker_refs: Optional[npt.ArrayLike] = None,
    times: Optional[npt.ArrayLike] = None,
    marker_noise: Optional[float] = None,
    sensor_noise: Optional[float] = None,
    effects: Union[str, Sequence[str], None] = None,
    folds: int = 3,
    threshold: float = 25.0,
    sensor_faults: bool = True,
) -> Dict[str, Any]:
    """Where ``model`` and the data disagree, the catalog effect it lacks
    (``C``, ``G``, ``F``, ``I``, ``plasticity``, ``torsion``,
    ``stiffening``, ``distributed``) or the sensor fault that explains it (``sensor_faults``:
    ``sensor 2 offset``, ``sensor 2 gain``, ``sensor 2 stuck``, sensors
    numbered from 1), added with fitted values and scored on held-out
    samples (issues 6, 15). ``threshold`` is in units of the current
    model's held-out misfit (chi2 per row) where that exceeds 1.

    The data: a log path, or arrays ``pressures`` ``(N, n_actuators)`` (Pa),
    ``sensors`` ``(N, n_sensors)`` (m, NaN missing), ``markers``
    ``(N, k, 3)`` (m, NaN not seen), ``marker_refs`` ``(k, 2)`` (m) and
    optional ``times`` ``(N,)`` (s, non-decreasing; default the row
    order). ``model``: a :class:`Model`, preset name or model file path
    (default: the log's attached model; required with arrays). Noise (m):
    the arguments, else the log's recorded noise, else 0.2 mm markers and
    0.1 mm sensors. Returns the report as a dict: ``steps`` (``effect``:
    catalog name, None for the start; ``fitted``; ``training_error``,
    ``held_out_error`` in %; ``location``; ``candidates``), ``named``,
    ``model`` (the final model file as a dict), ``faults`` (the sensor
    faults named, fitted: ``fault``, ``value`` in m or -, ``std``,
    ``from_sample``), ``dead_sensors`` (0-based, no reading), ``misfit``
    (the final held-out chi2 per row), ``conclusion``, ``input``.

    An arm's log (issue 21; ``model`` a :class:`Chain`, a chain preset
    name or a chain file path; default the log's chain): every segment's
    effects are candidates, named ``segments[1]: G`` (0-based segments,
    base first), and ``payload`` (a tip mass, for a chain without one,
    when ``effects`` is not given), the parameters ``segments[1].model.body.youngs_modulus``
    (and ``payload.mass`` where the chain has a payload), the sensors
    numbered across the segments, base first; ``model`` is the final
    chain file as a dict (every segment inline). ``factorial`` takes a
    segment's log only.
    """

def factorial(
    log: Optional[_Path] = None,
    *,
    model: Union[Model, _Path, None] = None,
    pressures: Optional[npt.ArrayLike] = None,
    sensors: Optional[npt.ArrayLike] = None,
    markers: Optional[npt.ArrayLike] = None,
    marker_refs: Optional[npt.ArrayLike] = None,
    times: Optional[npt.ArrayLike] = None,
    marker_noise: Optional[float] = None,
    sensor_noise: Optional[float] = None,
    folds: int = 3,
) -> Dict[str, Any]:
    """Seed 000's factorial study: every C/G/F/I combination of ``model`` on
    the data (as :func:`diagnose`), the interface stiffnesses calibrated per
    combination; returns ``{"combinations": [...16, best held-out error
    first], "input": ...}``, each with ``name``, ``features``,
    ``training_error``, ``held_out_error`` (%), ``fitted``, ``failure``.
    """

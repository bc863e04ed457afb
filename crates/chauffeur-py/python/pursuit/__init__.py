"""chauffeur from Python: pursuit-evasion with wheeled robots whose wheels slip.

The package is a thin layer over the Rust library ``chauffeur``; every number comes from it, so a
run here gives the program's (``chauffeur run``) capture time to the last digit.

Conventions (the library's): SI units (m, s, rad, N, N·m); the world frame with headings
counter-clockwise from +x; the pursuer's right wheel is wheel 1, its left wheel 2. The classical
game's plane is the pursuer's frame (Isaacs' reduction): the pursuer at the origin, ``x`` along
its heading and ``y`` to its left.

Quick start::

    import pursuit
    s = pursuit.Scenario.preset("near-optimal")
    r = pursuit.run(s)                       # solves the classical game, then runs Stage 3
    r.capture_time                           # 7.582... s
    r.trajectory["F3"]                       # numpy array, one value per 1 ms control sample

See ``pursuit.envs`` for the Gymnasium and PettingZoo environments and ``pursuit.baselines``
for the paper's pursuers and the optimal evader as policies.
"""

from __future__ import annotations

import enum
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from .errors import ScenarioError

__all__ = [
    "MEASUREMENT_FIELDS",
    "Game",
    "Outcome",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "__version__",
    "challenge",
    "reproduce",
    "run",
    "run_study",
]

__version__: str = _native.version()


class Outcome(str, enum.Enum):
    """How a run ended: the library's ``Ending``, as summary.json's ``"outcome"`` writes it.

    A ``str`` enum, so ``Outcome.TIME_LIMIT == "time_limit"`` holds and JSON and pandas read it
    as text.
    """

    #: The evader came within the capture radius before the time limit.
    CAPTURED = "captured"
    #: The time limit came first.
    TIME_LIMIT = "time_limit"
    #: The state became non-finite (never expected; reported rather than hidden).
    DIVERGED = "diverged"

    @property
    def failure(self) -> Optional[str]:
        """Why the run did not capture, as a study's ``failure`` column writes it."""
        return {Outcome.CAPTURED: None, Outcome.TIME_LIMIT: "time limit", Outcome.DIVERGED: "non-finite state"}[self]

#: The entries of a measurement (``Simulation.measurement()``), in order, with their units:
#: time (s), the pursuer's reference point (m) and heading (rad), its forward and lateral speed
#: (m/s), yaw rate (rad/s) and wheel spin rates (rad/s; zero for the kinematic body).
MEASUREMENT_FIELDS: Tuple[str, ...] = (
    "t",
    "x",
    "y",
    "phi",
    "forward_speed",
    "lateral_speed",
    "yaw_rate",
    "omega1",
    "omega2",
)

ScenarioLike = Union["Scenario", str, Mapping[str, Any], os.PathLike]


def _toml_loads(text: str) -> Dict[str, Any]:
    try:
        import tomllib  # Python 3.11+
    except ImportError:  # pragma: no cover - older interpreters
        import tomli as tomllib  # type: ignore[no-redef]
    return tomllib.loads(text)


def _set_dotted(tree: Dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    cur = tree
    for p in parts[:-1]:
        nxt = cur.get(p)
        if not isinstance(nxt, dict):
            nxt = {}
            cur[p] = nxt
        cur = nxt
    cur[parts[-1]] = value


def _check_finite(values: np.ndarray, key: str) -> None:
    """Refuses the first non-finite number of an array by its dotted key and index."""
    bad = np.flatnonzero(~np.isfinite(values.ravel()))
    if bad.size:
        index = np.unravel_index(int(bad[0]), values.shape)
        where = key + "".join(f"[{int(i)}]" for i in index)
        x = float(values.ravel()[bad[0]])
        raise ScenarioError(f"invalid value for `{where}`: {x} (allowed: a finite number)", where, str(x), "a finite number")


def _plain(value: Any, key: str = "") -> Any:
    """numpy scalars and arrays as plain Python values (for JSON). JSON has no NaN or infinity,
    so a non-finite number is refused here, by its dotted key, as the library refuses it."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fiu":
            # Numbers: checked and converted in numpy, not element by element in Python (a
            # 10⁶-knot torque schedule takes milliseconds).
            _check_finite(value, key)
            return value.tolist()
        return _plain(value.tolist(), key)
    if isinstance(value, np.generic):
        return _plain(value.item(), key)
    if isinstance(value, Mapping):
        return {k: _plain(v, f"{key}.{k}" if key else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if value and all(type(v) is float or type(v) is int for v in value):
            _check_finite(np.asarray(value, dtype=np.float64), key)
            return list(value)
        return [_plain(v, f"{key}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(
            f"invalid value for `{key}`: {value} (allowed: a finite number)", key or None, str(value), "a finite number"
        )
    return value


class Scenario:
    """Every parameter of a run: the TOML scenario file's structure, validated.

    Make one from a preset (:meth:`preset`), TOML text (:meth:`from_toml`), a file
    (:meth:`from_file`) or a nested dict (:meth:`from_dict`); :meth:`load` takes any of them.
    Bad input raises :class:`ScenarioError` naming the dotted key, the value and what is allowed.
    Scenarios are immutable: :meth:`replace` returns a changed copy.
    """

    __slots__ = ("_native",)

    def __init__(self, native: "_native.Scenario") -> None:
        self._native = native

    @staticmethod
    def presets() -> Dict[str, str]:
        """The preset names and their descriptions."""
        return dict(_native.Scenario.presets())

    @classmethod
    def preset(cls, name: str) -> "Scenario":
        """A named preset (``classical``, ``feedback``, ``near-optimal``, …)."""
        return cls(_native.Scenario.preset(name))

    @classmethod
    def from_toml(cls, text: str, base_dir: Optional[Union[str, os.PathLike]] = None) -> "Scenario":
        """From TOML text; ``pursuer.schedule_file`` is read relative to ``base_dir``."""
        return cls(_native.Scenario.from_toml(text, _schedule_text(text, base_dir, toml=True)))

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike]) -> "Scenario":
        """From a scenario file (TOML)."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise ScenarioError(f"cannot read {p}: {e}") from None
        try:
            return cls.from_toml(text, p.parent)
        except ScenarioError as e:
            raise ScenarioError(f"{p}: {e}", e.key, e.value, e.allowed) from None

    @classmethod
    def from_dict(cls, tree: Mapping[str, Any], base_dir: Optional[Union[str, os.PathLike]] = None) -> "Scenario":
        """From a nested dict of the scenario file's structure (omitted keys take their defaults)."""
        if not isinstance(tree, Mapping):
            raise ScenarioError(f"a scenario is a dict of sections, not {type(tree).__name__}")
        text = json.dumps(_plain(tree), allow_nan=True)
        return cls(_native.Scenario.from_json(text, _schedule_text(tree, base_dir, toml=False)))

    @classmethod
    def load(cls, spec: ScenarioLike) -> "Scenario":
        """A scenario from a :class:`Scenario`, a preset name, a file path, TOML text or a dict."""
        if isinstance(spec, Scenario):
            return spec
        if isinstance(spec, Mapping):
            return cls.from_dict(spec)
        if isinstance(spec, os.PathLike):
            return cls.from_file(spec)
        if isinstance(spec, str):
            if spec in cls.presets():
                return cls.preset(spec)
            if "\n" not in spec and Path(spec).is_file():
                return cls.from_file(spec)
            if "=" in spec or "[" in spec:
                return cls.from_toml(spec)
            return cls.preset(spec)  # raises, listing the presets
        raise ScenarioError(f"cannot make a scenario from {type(spec).__name__}")

    def to_dict(self) -> Dict[str, Any]:
        """The complete nested structure (every key, defaults included)."""
        return json.loads(self._native.to_json())

    def to_toml(self) -> str:
        """The scenario file's text (``from_toml`` reads it back equal)."""
        return self._native.to_toml()

    def replace(self, changes: Optional[Mapping[str, Any]] = None, **kw: Any) -> "Scenario":
        """A copy with dotted keys set, validated: ``s.replace({"surface.mu": 0.5})`` or, for keys
        without dots, ``s.replace(name="wet")``."""
        tree = self.to_dict()
        for k, v in {**(changes or {}), **kw}.items():
            _set_dotted(tree, k, _plain(v, k))
        # A schedule read from a file is inline in the copy; the file is not read again.
        return Scenario.from_dict(tree)

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self._native.name

    @property
    def pursuer_kind(self) -> str:
        """The pursuer kind (``near-optimal``, …)."""
        return self._native.pursuer_kind

    @property
    def control_period(self) -> float:
        """The control period, s."""
        return self._native.control_period

    @property
    def time_limit(self) -> float:
        """The time limit of a run, s."""
        return self._native.time_limit

    @property
    def torque_limit(self) -> float:
        """The bound on each wheel torque, N·m."""
        return self._native.torque_limit

    @property
    def capture_radius(self) -> float:
        """The capture radius, m."""
        return self._native.capture_radius

    @property
    def evader_speed(self) -> float:
        """The evader's speed, m/s."""
        return self._native.evader_speed

    def needs_game(self) -> bool:
        """Whether its run needs the classical game solved."""
        return self._native.needs_game()

    def value_at_start(self, game: "Game") -> Optional[float]:
        """The classical game's value ``T`` at this scenario's start, s (``game`` must be its
        game); ``None`` where the start lies outside the game's grid."""
        return self._native.value_at_start(game._native)

    def __reduce__(self):
        return (Scenario._from_json_text, (self._native.to_json(),))

    @classmethod
    def _from_json_text(cls, text: str) -> "Scenario":
        return cls(_native.Scenario.from_json(text, None))

    def __copy__(self) -> "Scenario":
        return self  # immutable

    def __deepcopy__(self, memo: Dict[int, Any]) -> "Scenario":
        return self

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self._native == other._native

    def __repr__(self) -> str:
        return repr(self._native)


def _schedule_text(source: Any, base_dir: Optional[Union[str, os.PathLike]], toml: bool) -> Optional[str]:
    """The text of ``pursuer.schedule_file``, if the scenario names one (read relative to
    ``base_dir``, default the working folder)."""
    if toml:
        try:
            tree = _toml_loads(source)
        except Exception:
            return None  # the library reports the syntax error with its key
    else:
        tree = source
    pursuer = tree.get("pursuer") if isinstance(tree, Mapping) else None
    file = pursuer.get("schedule_file") if isinstance(pursuer, Mapping) else None
    if not isinstance(file, str) or pursuer.get("schedule") is not None:
        return None  # no file, or its table is already inline (a copy made by replace())
    path = Path(base_dir or ".") / file
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(
            f'pursuer.schedule_file = "{file}": cannot read {path}: {e}',
            "pursuer.schedule_file",
            file,
            "a readable CSV file with the columns t,tau1,tau2",
        ) from None


_SEGMENTS = np.array(_native.SEGMENT_NAMES, dtype=object)


def _columns(names: List[str], arrays: List[np.ndarray], segments: np.ndarray) -> Dict[str, np.ndarray]:
    out: Dict[str, np.ndarray] = dict(zip(names, arrays))
    out["segment"] = _SEGMENTS[segments]  # the codes as the CSV's names ("" where none)
    return out


class RunResult:
    """A finished run: the summary as attributes and the trajectory as numpy arrays.

    ``trajectory`` maps the columns of the program's ``trajectory.csv`` (``t``, ``px``, ``py``,
    ``phi``, …, ``F3``, ``F3_hat``, …, ``ex``, ``ey``, ``segment``) to arrays, one entry per
    control sample; a quantity a pursuer does not have is ``nan`` (the CSV's empty field).
    """

    def __init__(self, summary: Dict[str, Any], trajectory: Dict[str, np.ndarray]) -> None:
        s = summary["summary"]
        #: How the run ended.
        self.outcome: Outcome = Outcome(s["outcome"])
        #: Whether the evader came within the capture radius before the time limit.
        self.captured: bool = s["captured"]
        #: Capture time, s (``None`` if not captured).
        self.capture_time: Optional[float] = s["capture_time"]
        #: Distance at the end, m.
        self.final_distance: float = s["final_distance"]
        #: Smallest distance, m.
        self.min_distance: float = s["min_distance"]
        #: Time the run stopped, s.
        self.end_time: float = s["end_time"]
        #: Why it did not capture (``"time limit"``, ``"non-finite state"``) or ``None``.
        self.failure: Optional[str] = self.outcome.failure
        #: The run's details (phases, the game's value at the start, …), as in summary.json.
        self.details: Dict[str, Any] = summary["details"]
        #: The classical game's value at the start, s, when the run used the game.
        self.game_value_at_start: Optional[float] = self.details.get("game_value_at_start")
        #: The trajectory's columns.
        self.trajectory: Dict[str, np.ndarray] = trajectory

    def to_pandas(self) -> "Any":
        """The trajectory as a pandas DataFrame (pandas is needed only for this)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self.trajectory)

    def __repr__(self) -> str:
        if self.captured:
            return f"RunResult(captured at {self.capture_time:.4f} s)"
        return f"RunResult(not captured: {self.failure}, final distance {self.final_distance:.3f} m)"


def run(scenario: ScenarioLike, game: Optional["Game"] = None) -> RunResult:
    """Runs a scenario to its end (``chauffeur run`` without the files). The classical game is
    solved unless ``game`` gives it (it must be the scenario's: same ``game`` and ``solver``
    keys). The interpreter lock is released while it runs."""
    s = Scenario.load(scenario)
    text, cols = _native.run(s._native, game._native if game is not None else None)
    return RunResult(json.loads(text), _columns(*cols))


class Simulation:
    """A run stepped one control period at a time, for a program that decides some of the
    inputs itself (a learning agent, a scripted evader).

    Each :meth:`step` is one control period (``scenario.control_period``, 1 ms by default). A
    step given ``torques`` (τ1 right, τ2 left, N·m; the plant clips them to the bound) replaces
    the scenario's pursuer for that period; ``evader_heading`` (rad, world frame) replaces its
    evader; for the classical game's kinematic pursuer, ``turn`` (curvature, 1/m) replaces the
    pursuer. What is not given is decided by the scenario's own players, so
    ``while not sim.step(): pass`` is the program's run.
    """

    def __init__(self, scenario: ScenarioLike, game: Optional["Game"] = None, record: bool = False) -> None:
        self.scenario = Scenario.load(scenario)
        self._sim = _native.Simulation(self.scenario._native, game._native if game is not None else None, record)
        self._done = False

    def reset(self) -> None:
        """Back to the scenario's start."""
        self._sim.reset()
        self._done = False

    def step(
        self,
        torques: Optional[Iterable[float]] = None,
        evader_heading: Optional[float] = None,
        turn: Optional[float] = None,
    ) -> bool:
        """One control period; returns whether the run has ended (after the end, a step does
        nothing). A NaN or infinite torque, heading or turn raises ``ValueError`` naming it (it
        would otherwise act as a value nobody chose)."""
        tq = None if torques is None else tuple(float(x) for x in torques)
        if tq is not None and len(tq) != 2:
            raise ValueError(f"torques are two numbers (τ1, τ2), not {len(tq)}")
        eh = None if evader_heading is None else float(evader_heading)
        tn = None if turn is None else float(turn)
        self._done = self._sim.step(tq, eh, tn)
        return self._done

    def env_step(
        self,
        action: Optional[Iterable[float]],
        evader_heading: Optional[float] = None,
        capture_bonus: float = 10.0,
        action_repeat: int = 1,
    ) -> Tuple[np.ndarray, float, bool, bool, float, Optional[Dict[str, Any]]]:
        """One step of the environments (the library's ``env::step``, the one definition that
        ``SlipPursuit-v0`` and ``SlipPursuitVector`` share): ``action`` the two torques over their
        bound (clipped to [-1, 1]) or ``None`` for the scenario's pursuer, ``evader_heading`` the
        evader's (rad) or ``None``, ``action_repeat`` control periods. Returns the observation,
        the reward, terminated, truncated, the distance and the summary once ended."""
        a = None if action is None else tuple(float(x) for x in action)
        if a is not None and len(a) != 2:
            raise ValueError(f"an action is two numbers, not {len(a)}")
        eh = None if evader_heading is None else float(evader_heading)
        obs, reward, terminated, truncated, distance, summary = self._sim.env_step(
            a, eh, float(capture_bonus), int(action_repeat)
        )
        self._done = summary is not None
        return obs, reward, terminated, truncated, distance, None if summary is None else json.loads(summary)

    def observe(self) -> np.ndarray:
        """The environments' observation now (the library's ``env::observe``): the measurement
        and the evader in the pursuer's body frame (ahead, to the left), 11 numbers."""
        return self._sim.observe()

    def run(self) -> Dict[str, Any]:
        """Steps to the end with the scenario's own players; returns the summary."""
        out = json.loads(self._sim.run_to_end())
        self._done = True
        return out

    @property
    def done(self) -> bool:
        """Whether the run has ended."""
        return self._done

    @property
    def kinematic(self) -> bool:
        """Whether the pursuer is the kinematic body (``turn``) rather than the slip model."""
        return self._sim.kinematic

    @property
    def time(self) -> float:
        """Time, s."""
        return self._sim.time

    def measurement(self) -> np.ndarray:
        """The pursuer's sensors, :data:`MEASUREMENT_FIELDS` in order."""
        return self._sim.measurement()

    def evader(self) -> np.ndarray:
        """The evader's position ``[x, y]``, m."""
        return self._sim.evader()

    def distance(self) -> float:
        """The pursuer–evader distance, m."""
        return self._sim.distance()

    def summary(self) -> Optional[Dict[str, Any]]:
        """The summary once the run has ended, else ``None``."""
        text = self._sim.summary()
        return None if text is None else json.loads(text)

    def trajectory(self) -> Dict[str, np.ndarray]:
        """The rows so far as columns (needs ``record=True``)."""
        cols = self._sim.trajectory()
        if cols is None:
            raise ValueError("this simulation does not record: make it with record=True")
        return _columns(*cols)


class Game:
    """The classical Homicidal Chauffeur game, solved on a grid of the pursuer's frame.

    :meth:`value` gives the capture time ``T(x, y)`` (s) of the evader at ``(x, y)`` (m) when
    both play optimally, vectorised over numpy arrays; :meth:`play` the optimal controls;
    :meth:`plane` the grid and field for a heat map; :meth:`save` and :meth:`load` a ``.npz``
    file that ``np.load`` reads and ``chauffeur --game`` accepts.
    """

    def __init__(self, native: "_native.Game") -> None:
        self._native = native

    @classmethod
    def solve(
        cls,
        scenario: ScenarioLike = "classical",
        progress: Optional[Callable[[int, int, float, int, int], Any]] = None,
        **changes: Any,
    ) -> "Game":
        """Solves the game of a scenario's ``game`` and ``solver`` keys; keyword arguments set
        keys of those two sections by their names, e.g. ``Game.solve(turn_radius=1.36,
        nodes=201)`` (``nodes``, ``extent``, ``t_max``, ``snapshot_interval``, ``sl_courant``
        are the solver's). The lock is released while it solves. ``progress``, if given, is
        called about ten times a second, and once at the end, with ``(steps, max_steps,
        front_time_s, unreached_nodes, nodes)``: the tube's steps so far against its budget,
        the front's time and the nodes it has not reached."""
        s = Scenario.load(scenario)
        if changes:
            solver_keys = {"nodes", "extent", "t_max", "snapshot_interval", "sl_courant"}
            s = s.replace({(f"solver.{k}" if k in solver_keys else f"game.{k}"): v for k, v in changes.items()})
        return cls(_native.Game.solve(s._native, progress))

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Game":
        """A game saved by :meth:`save` or by ``chauffeur value`` (``game.npz``)."""
        try:
            data = Path(path).read_bytes()
        except OSError as e:
            raise ScenarioError(f"cannot read {path}: {e}") from None
        return cls(_native.Game.from_npz(data))

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the game as ``.npz``, atomically (a temporary file beside it, then renamed)."""
        data = self._native.to_npz()
        target = Path(path)
        fd, tmp = tempfile.mkstemp(prefix=".pursuit-", suffix=".npz", dir=target.parent or ".")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def _from_npz_bytes(cls, data: bytes) -> "Game":
        return cls(_native.Game.from_npz(data))

    def __reduce__(self):
        # Pickled as its .npz bytes (for vector environments in subprocesses).
        return (Game._from_npz_bytes, (bytes(self._native.to_npz()),))

    def __copy__(self) -> "Game":
        return self  # immutable: copies share the solution

    def __deepcopy__(self, memo: Dict[int, Any]) -> "Game":
        return self

    @property
    def params(self) -> Dict[str, Any]:
        """The game's parameters (``game``) and solver settings (``solver``)."""
        return json.loads(self._native.params_json())

    def value(self, x: Any, y: Any) -> np.ndarray:
        """``T(x, y)``, s, broadcast over ``x`` and ``y`` (m, the pursuer's frame); ``inf``
        where the evader escapes within the solved horizon."""
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        out = self._native.value(np.ascontiguousarray(xb.ravel()), np.ascontiguousarray(yb.ravel()))
        return out.reshape(xb.shape)

    __call__ = value

    def contains(self, x: Any, y: Any) -> np.ndarray:
        """Whether each point lies on the solved grid (outside it, values are the edge's)."""
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        out = self._native.contains(np.ascontiguousarray(xb.ravel()), np.ascontiguousarray(yb.ravel()))
        return np.array(out, dtype=bool).reshape(xb.shape)

    def play(self, x: Any, y: Any) -> Dict[str, np.ndarray]:
        """The optimal play at points of the pursuer's frame: ``turn`` (the pursuer's turn rate
        over its maximum, −1 right … 1 left), ``evader_heading`` (rad, in that frame) and
        ``segment`` (``straight`` or ``curve``)."""
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        turn, heading, seg = self._native.play(np.ascontiguousarray(xb.ravel()), np.ascontiguousarray(yb.ravel()))
        return {
            "turn": turn.reshape(xb.shape),
            "evader_heading": heading.reshape(xb.shape),
            "segment": np.array(seg, dtype=object).reshape(xb.shape),
        }

    def plane(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The solved plane: node abscissae ``x`` (m), ordinates ``y`` (m) and ``T`` as a
        ``(len(y), len(x))`` array (s), ready for ``plt.pcolormesh(x, y, T)``."""
        xs, ys, t = self._native.plane()
        return xs, ys, t.reshape(len(ys), len(xs))


def _parse_column(name: str, texts: List[str]) -> np.ndarray:
    if name == "captured":
        return np.array([t == "true" for t in texts], dtype=bool)
    if name == "index":
        return np.array([int(t) for t in texts], dtype=np.int64)
    try:
        return np.array([float(t) if t != "" else np.nan for t in texts], dtype=float)
    except ValueError:
        return np.array(texts, dtype=object)


def run_study(
    study: Union[Mapping[str, Any], str, os.PathLike],
    base: Optional[ScenarioLike] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
    as_frame: bool = False,
    executor: Optional[Any] = None,
    shards: Optional[int] = None,
    checkpoint: Optional[Union[str, os.PathLike]] = None,
    results_csv: Optional[Union[str, os.PathLike]] = None,
) -> Any:
    """Runs a study: a dict of the study file's structure (``{"base": "near-optimal", "vary":
    [{"key": "surface.mu", "values": [0.3, 0.7]}]}``), its TOML text or a study file.

    Returns the rows of ``chauffeur sweep``'s ``results.csv`` (the same text, parsed) as a dict
    of arrays, column by column (a pandas DataFrame with ``as_frame=True``). ``base``: the base
    scenario, else the study's ``base`` (a preset name, or a scenario file beside a study file).
    ``progress(done, total)`` is called about ten times a second with the runs done (with an
    executor, as each shard ends, with the shards done). Ctrl-C stops the runs not yet started
    and raises ``KeyboardInterrupt``. The runs go on ``threads`` threads (all cores by default)
    with the interpreter lock released.

    ``executor``: any :class:`concurrent.futures.Executor` (a Dask ``Client.get_executor()``, a
    Ray-backed executor, a local ``ProcessPoolExecutor``): the study is cut into ``shards`` parts
    (16 by default; part ``k`` of ``n`` is ``chauffeur sweep --shard k/n``'s, the runs whose index
    is ``k - 1`` modulo ``n``), each a task that runs on ``threads`` threads of its worker (1 by
    default there). ``checkpoint``: a folder where each finished shard is kept, so that a study
    interrupted and started again runs only the shards not done. ``results_csv``: a path to write
    the rows to exactly as ``chauffeur sweep`` writes ``results.csv`` (sorted by run, written
    whole), the same bytes whichever way it was run.
    """
    tree, native_base = _study_input(study, base)
    if executor is None and (shards is not None or checkpoint is not None):
        what = "shards" if shards is not None else "checkpoint"
        raise ScenarioError(
            f"{what} cuts a study into tasks for an executor: give executor= too",
            key=what,
            value=str(shards if shards is not None else checkpoint),
            allowed="with an executor",
        )
    if executor is None:
        header, rows = _native.run_study(json.dumps(tree), native_base, threads, progress)
    else:
        header, rows = _run_sharded(tree, native_base, executor, shards, threads, progress, checkpoint)
    if results_csv is not None:
        text = _native.results_csv(header, rows)
        out = Path(results_csv)
        tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8", newline="")
        os.replace(tmp, out)
    columns = {name: _parse_column(name, [r[i] for r in rows]) for i, name in enumerate(header)}
    if as_frame:
        import pandas as pd

        return pd.DataFrame(columns)
    return columns


def _study_input(study: Union[Mapping[str, Any], str, os.PathLike], base: Optional[ScenarioLike]) -> Tuple[Dict[str, Any], Any]:
    """A study's tree and its base scenario (native), from any of run_study's forms."""
    base_dir: Optional[Path] = None
    if isinstance(study, os.PathLike) or (isinstance(study, str) and "\n" not in study and Path(study).is_file()):
        p = Path(study)
        base_dir = p.parent
        try:
            study = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise ScenarioError(f"cannot read {p}: {e}") from None
    if isinstance(study, str):
        try:
            tree = _toml_loads(study)
        except Exception as e:
            raise ScenarioError(f"study: {e}") from None
    elif isinstance(study, Mapping):
        tree = _plain(study)
    else:
        raise ScenarioError(f"a study is a dict, TOML text or a file, not {type(study).__name__}")
    if base is None and base_dir is not None and isinstance(tree.get("base"), str):
        candidate = base_dir / tree["base"]
        if candidate.is_file():
            base = candidate
    return tree, (Scenario.load(base)._native if base is not None else None)


def _study_shard(study_json: str, base_toml: Optional[str], k: int, n: int, threads: Optional[int]):
    """One shard of a study, as an executor's task runs it (module level, so that any executor
    can pickle it): ``(header, rows)`` of the runs whose index is ``k - 1`` modulo ``n``."""
    base = None if base_toml is None else Scenario.from_toml(base_toml)._native
    return _native.run_study(study_json, base, threads, None, (k, n))


def _run_sharded(tree, native_base, executor, shards, threads, progress, checkpoint):
    """run_study's executor path: the shards as tasks, the finished ones kept in ``checkpoint``."""
    import concurrent.futures as cf
    import hashlib

    n = 16 if shards is None else int(shards)
    if n < 1:
        raise ScenarioError(f"shards must be at least 1, not {shards}", key="shards", value=str(shards), allowed="an integer ≥ 1")
    study_json = json.dumps(tree, sort_keys=True)
    base_toml = None if native_base is None else Scenario(native_base).to_toml()
    # A shard kept in the checkpoint is reused only for the same study, base and cut.
    fingerprint = hashlib.sha256(f"{study_json}\n{base_toml}\n{n}".encode()).hexdigest()[:16]
    folder = None if checkpoint is None else Path(checkpoint)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
    parts: Dict[int, Tuple[List[str], List[List[str]]]] = {}

    def kept(k: int) -> Path:
        return folder / f"shard-{fingerprint}-{k}-of-{n}.json"  # type: ignore[operator]

    for k in range(1, n + 1):
        if folder is not None and kept(k).is_file():
            d = json.loads(kept(k).read_text(encoding="utf-8"))
            parts[k] = (d["header"], d["rows"])
    futures = {
        executor.submit(_study_shard, study_json, base_toml, k, n, 1 if threads is None else threads): k
        for k in range(1, n + 1)
        if k not in parts
    }
    try:
        for f in cf.as_completed(futures):
            k = futures[f]
            header, rows = f.result()
            parts[k] = (list(header), [list(r) for r in rows])
            if folder is not None:
                tmp = kept(k).with_suffix(".tmp")
                tmp.write_text(json.dumps({"header": parts[k][0], "rows": parts[k][1]}), encoding="utf-8")
                os.replace(tmp, kept(k))
            if progress is not None:
                progress(len(parts), n)
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    # The shards' rows in run order, under the header of a shard that has runs (an empty shard's
    # has no varied columns).
    header = max((p[0] for p in parts.values()), key=len)
    rows = sorted((r for p in parts.values() for r in p[1]), key=lambda r: int(r[0]))
    return header, rows


def challenge(
    scenario: ScenarioLike,
    budget: int = 2000,
    seed: int = 0,
    knots: int = 24,
    without: Sequence[str] = (),
    progress: Optional[Callable[[int, float], Any]] = None,
) -> Dict[str, Any]:
    """The evader's best response to a scenario's pursuer (``chauffeur challenge`` without the
    files): every feedback evader the library has (the pursuer's own game's, flight, the classical
    game's at the paper's and the matched radius, the traction game's variants A and B), then a
    CMA-ES search over heading schedules relative to the line of sight, each a closed-loop run on
    the plant (``budget`` runs in all), the finalists re-played with the scenario's numerics.

    Returns a dict: ``worst_capture_time`` (s; ``None`` for an escape), ``worst_evader``,
    ``own_capture_time``, ``tried`` (each evader's ``search_time`` and re-played
    ``capture_time``), ``progress`` (``evaluations`` and the ``best`` so far), ``evaluations``,
    ``settings`` and ``worst``: a :class:`Scenario` whose evader (``evader.policy = "schedule"``)
    re-plays the worst case (``pursuit.run(result["worst"])``). ``without`` leaves out candidate
    games: ``"classical"``, ``"variant-a"``, ``"variant-b"`` (about 15 s of solving on 2 cores).
    ``progress(evaluations, latest_capture_s)`` is called about ten times a second. The same
    ``seed`` gives the same search."""
    s = Scenario.load(scenario)
    out = json.loads(_native.challenge(s._native, budget, seed, knots, list(without), progress))
    result: Dict[str, Any] = dict(out["challenge"])
    for k in ("worst_capture_time", "worst_evader", "own_capture_time"):
        result[k] = out[k]
    result["worst"] = Scenario.from_dict(out["worst"])
    return result


def reproduce(game: Optional[Game] = None) -> Dict[str, Any]:
    """The paper's reproduction as data (``chauffeur reproduce`` without the files): ``table``
    (Table I: problem, preset, the paper's and our capture times, s), ``game_value`` (T at the
    paper's start on three grids, extrapolated), ``sensitivity`` (each stage over μ and with the
    controller's model μ ±20 %), ``base_mu``, ``optimum`` (the game under the traction limit on
    each surface) and ``beyond`` (the traction-aware pursuer per surface and belief: its matched
    game's value, its capture, its least speed and, per surface, ``top_speed``: variants A and B of
    the game under the traction limit on its speed band), ``worst_case`` (each pursuer against its
    own evader, flight and the adversary) and ``robustness`` (each slip pursuer's ``capture`` under
    each disturbance and ``worst_with_all``, the adversary's with every disturbance on). The same
    record ``chauffeur reproduce`` writes as ``reproduction.json``. Solves the presets' 401² game
    unless ``game`` gives it; a few minutes on 2 cores."""
    return json.loads(_native.reproduce(game._native if game is not None else None))

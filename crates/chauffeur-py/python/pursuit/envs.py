"""Gymnasium and PettingZoo environments of the slipping pursuer (needs ``gymnasium``, and
``pettingzoo`` for :class:`PursuitEvasionEnv`: ``pip install chauffeur-pursuit[envs]``).

``SlipPursuit-v0`` (:class:`SlipPursuitEnv`), one agent, the pursuer:

* **action** -- the two wheel torques over their bound, ``[τ1/τmax, τ2/τmax]`` in ``[-1, 1]²``
  (τ1 right, τ2 left; float64 so that a baseline's torques reach the plant unrounded);
* **observation** -- float64, :data:`OBSERVATION_FIELDS`: the pursuer's measurement
  (:data:`pursuit.MEASUREMENT_FIELDS`: time, pose, speeds, yaw rate, wheel spins) and the
  evader's position in the pursuer's body frame (``ex_body`` forward, ``ey_body`` to the left);
* **reward** -- ``-Δt`` per step (the simulated time the step took, s) and ``capture_bonus``
  (default 10) at capture, so the return is ``capture_bonus - T`` for a capture at ``T``;
* **terminated** at capture (or when the state stops being finite, ``info["outcome"]`` is ``Outcome.DIVERGED``);
  **truncated** at the scenario's time limit;
* the **evader** is the scenario's (by default the optimal evader of the classical game);
* ``render_mode="rgb_array"`` draws both paths so far, the capture circle and the markers.

One step is ``action_repeat`` control periods (default 1: one 1 ms period, as the paper's
controllers act). ``reset(options={"evader": (x, y)})`` starts the evader there;
``random_start=True`` draws it uniformly in the ring ``start_ring`` (m) around the pursuer with
the environment's seeded generator.

:class:`PursuitEvasionEnv` is the two-player game as a PettingZoo ``ParallelEnv``: agents
``"pursuer"`` (the same action and observation) and ``"evader"`` (action: its heading, rad,
world frame, in ``[-π, π]``; observation :data:`EVADER_OBSERVATION_FIELDS`, world frame).
Rewards are zero-sum: the pursuer's as above, the evader's its negative. Both agents terminate
at capture and are truncated at the time limit, then leave ``agents``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import MEASUREMENT_FIELDS, Game, Outcome, Scenario, ScenarioLike, Simulation

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("pursuit.envs needs gymnasium: pip install 'chauffeur-pursuit[envs]'") from e

__all__ = [
    "EVADER_OBSERVATION_FIELDS",
    "OBSERVATION_FIELDS",
    "PursuitEvasionEnv",
    "SlipPursuitEnv",
    "SlipPursuitVector",
    "evader_in_body_frame",
]

#: The pursuer's observation, in order: the measurement (:data:`pursuit.MEASUREMENT_FIELDS`:
#: s, m, m, rad, m/s, m/s, rad/s, rad/s, rad/s) and the evader in the body frame (m, m).
OBSERVATION_FIELDS = MEASUREMENT_FIELDS + ("ex_body", "ey_body")

#: The evader's observation in the two-player game, world frame (s, m, m, m, m, rad, m/s, m/s, rad/s).
EVADER_OBSERVATION_FIELDS = ("t", "ex", "ey", "px", "py", "phi", "forward_speed", "lateral_speed", "yaw_rate")



def _finite(name: str, a: np.ndarray) -> np.ndarray:
    """An action must be finite: NaN or infinity raises ``ValueError`` naming it (it would
    otherwise act as some torque or heading the agent never chose)."""
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a

def evader_in_body_frame(measurement: np.ndarray, evader: np.ndarray) -> np.ndarray:
    """The evader's position in the pursuer's body frame (forward, left), m."""
    dx, dy = evader[0] - measurement[1], evader[1] - measurement[2]
    c, s = math.cos(measurement[3]), math.sin(measurement[3])
    return np.array([c * dx + s * dy, -s * dx + c * dy])


def _with_integrator(scenario: Scenario, study_integrator: bool) -> Scenario:
    """The scenario, or with ``study_integrator`` the same on the study integrator: ETDRK4 with
    one plant step per control period (7× cheaper than the presets' RK4 at 0.1 ms, capture times
    within about a millisecond on μ = 0.3; the guide's "Studies" chapter)."""
    if not study_integrator:
        return scenario
    return scenario.replace({"numerics.integrator": "etdrk4", "numerics.plant_step": scenario.control_period})


def _evader_start(
    scenario: Scenario,
    rng: np.random.Generator,
    options: Optional[Dict[str, Any]],
    random_start: bool,
    ring: Tuple[float, float],
) -> Optional[Tuple[float, float]]:
    """An episode's evader start: ``options["evader"]``, else with ``random_start`` a point drawn
    uniformly in the ring around the pursuer by ``rng``, else ``None`` (the scenario's)."""
    evader = (options or {}).get("evader")
    if evader is None and random_start:
        lo, hi = ring
        r = math.sqrt(rng.uniform(lo * lo, hi * hi))
        a = rng.uniform(-math.pi, math.pi)
        p = scenario.to_dict()["start"]["pursuer"]
        evader = (p[0] + r * math.cos(a), p[1] + r * math.sin(a))
    return None if evader is None else (float(evader[0]), float(evader[1]))


class _Chase:
    """The run shared by both environments: a simulation, its start and the drawn paths."""

    def __init__(
        self,
        scenario: ScenarioLike,
        game: Optional[Game],
        action_repeat: int,
        random_start: bool,
        start_ring: Tuple[float, float],
        study_integrator: bool = False,
    ) -> None:
        self.scenario = _with_integrator(Scenario.load(scenario), study_integrator)
        if action_repeat < 1:
            raise ValueError(f"action_repeat must be at least 1, not {action_repeat}")
        lo, hi = start_ring
        if not (0 < lo <= hi and math.isfinite(hi)):
            raise ValueError(f"start_ring must be 0 < inner <= outer (m), not {start_ring}")
        if self.scenario.needs_game() and game is None:
            game = Game.solve(self.scenario)
        self.game = game
        self.action_repeat = action_repeat
        self.random_start = random_start
        self.start_ring = (float(lo), float(hi))
        self.sim: Optional[Simulation] = None
        self.paths: list = []

    def start(self, rng: np.random.Generator, options: Optional[Dict[str, Any]]) -> None:
        s = self.scenario
        evader = _evader_start(s, rng, options, self.random_start, self.start_ring)
        if evader is not None:
            s = s.replace({"start.evader": [float(evader[0]), float(evader[1])]})
        self.sim = Simulation(s, self.game)
        self.observation: Optional[np.ndarray] = None
        if self.sim.kinematic:
            raise ValueError("the environments drive the slip-model pursuer: use a scenario with a slip pursuer")
        self.paths = [self._positions()]

    def _positions(self) -> np.ndarray:
        m, e = self.sim.measurement(), self.sim.evader()
        return np.array([m[1], m[2], e[0], e[1], m[3]])

    def advance(self, action: Optional[np.ndarray], heading: Optional[float], capture_bonus: float) -> Tuple[float, bool, bool, Dict]:
        """One environment step (the library's ``env::step``: ``action_repeat`` periods, the
        normalised torques ``action``, the evader's ``heading``); returns (reward, terminated,
        truncated, info)."""
        a = None if action is None else (float(action[0]), float(action[1]))
        obs, reward, terminated, truncated, distance, summary = self.sim.env_step(
            a, heading, capture_bonus, self.action_repeat
        )
        self.observation = obs
        self.paths.append(self._positions())
        info: Dict[str, Any] = {"distance": distance}
        if summary is not None:
            info.update(summary)
            info["outcome"] = Outcome(summary["outcome"])
        return reward, terminated, truncated, info

    def pursuer_observation(self) -> np.ndarray:
        """The observation after the last step (the library's ``env::observe``), or at the start."""
        if self.observation is None:
            self.observation = self.sim.observe()
        return self.observation

    def evader_observation(self) -> np.ndarray:
        m, e = self.sim.measurement(), self.sim.evader()
        return np.array([m[0], e[0], e[1], m[1], m[2], m[3], m[4], m[5], m[6]])

    def render(self, size: int = 400) -> np.ndarray:
        """Both paths so far on a white square: pursuer blue, evader red, the capture circle
        around the pursuer, the markers at the current positions."""
        img = np.full((size, size, 3), 255, dtype=np.uint8)
        pts = np.array(self.paths)
        xs = np.concatenate([pts[:, 0], pts[:, 2]])
        ys = np.concatenate([pts[:, 1], pts[:, 3]])
        l = self.scenario.capture_radius
        x0, x1 = xs.min() - 1.0 - l, xs.max() + 1.0 + l
        y0, y1 = ys.min() - 1.0 - l, ys.max() + 1.0 + l
        span = max(x1 - x0, y1 - y0)
        scale = (size - 1) / span

        def pix(x: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
            col = np.clip(((x - x0) * scale).astype(int), 0, size - 1)
            row = np.clip(((y1 - y) * scale).astype(int), 0, size - 1)  # y up
            return row, col

        def polyline(x: np.ndarray, y: np.ndarray, color: Tuple[int, int, int]) -> None:
            if len(x) == 1:
                x, y = np.repeat(x, 2), np.repeat(y, 2)
            n = max(2, int(np.hypot(np.diff(x), np.diff(y)).sum() * scale * 2) + 2)
            s = np.linspace(0.0, len(x) - 1.0, n)
            xi, yi = np.interp(s, np.arange(len(x)), x), np.interp(s, np.arange(len(y)), y)
            r, c = pix(xi, yi)
            img[r, c] = color

        def disc(x: float, y: float, radius_px: int, color: Tuple[int, int, int]) -> None:
            r0, c0 = pix(np.array([x]), np.array([y]))
            rr, cc = np.ogrid[:size, :size]
            img[(rr - r0[0]) ** 2 + (cc - c0[0]) ** 2 <= radius_px**2] = color

        blue, red, grey = (31, 119, 180), (214, 39, 40), (150, 150, 150)
        px, py, ex, ey, phi = pts[-1]
        a = np.linspace(0, 2 * math.pi, 200)
        polyline(px + l * np.cos(a), py + l * np.sin(a), grey)
        polyline(pts[:, 0], pts[:, 1], blue)
        polyline(pts[:, 2], pts[:, 3], red)
        disc(px, py, 4, blue)
        polyline(np.array([px, px + 0.6 * math.cos(phi)]), np.array([py, py + 0.6 * math.sin(phi)]), blue)
        disc(ex, ey, 4, red)
        return img


class SlipPursuitEnv(gym.Env):
    """``SlipPursuit-v0``: the slipping two-wheeled pursuer against the scenario's evader (the
    module's docstring gives the spaces, rewards and ends)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        scenario: ScenarioLike = "near-optimal",
        game: Optional[Game] = None,
        render_mode: Optional[str] = None,
        capture_bonus: float = 10.0,
        action_repeat: int = 1,
        random_start: bool = False,
        start_ring: Tuple[float, float] = (3.0, 6.0),
        study_integrator: bool = False,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, not {render_mode!r}")
        self.render_mode = render_mode
        self.capture_bonus = float(capture_bonus)
        self._chase = _Chase(scenario, game, action_repeat, random_start, start_ring, study_integrator)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_FIELDS),), dtype=np.float64)

    @property
    def scenario(self) -> Scenario:
        """The scenario (its evader start is the default one)."""
        return self._chase.scenario

    @property
    def game(self) -> Optional[Game]:
        """The classical game the evader plays (solved once, shared by every episode)."""
        return self._chase.game

    @property
    def simulation(self) -> Simulation:
        """The current episode's run."""
        return self._chase.sim

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        self._chase.start(self.np_random, options)
        return self._chase.pursuer_observation(), {"distance": self._chase.sim.distance()}

    def step(self, action):
        a = np.clip(_finite("action", np.asarray(action, dtype=np.float64).reshape(2)), -1.0, 1.0)
        reward, terminated, truncated, info = self._chase.advance(a, None, self.capture_bonus)
        return self._chase.pursuer_observation(), float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array":
            return self._chase.render()
        return None


try:
    from pettingzoo import ParallelEnv
except ImportError:  # pragma: no cover - pettingzoo is optional
    ParallelEnv = None  # type: ignore[assignment,misc]


if ParallelEnv is not None:

    class PursuitEvasionEnv(ParallelEnv):
        """The two-player game on the slip model (the module's docstring gives the spaces,
        rewards and ends)."""

        metadata = {"name": "pursuit_evasion_v0", "render_modes": ["rgb_array"], "is_parallelizable": True}

        def __init__(
            self,
            scenario: ScenarioLike = "near-optimal",
            game: Optional[Game] = None,
            render_mode: Optional[str] = None,
            capture_bonus: float = 10.0,
            action_repeat: int = 1,
            random_start: bool = False,
            start_ring: Tuple[float, float] = (3.0, 6.0),
        ) -> None:
            if render_mode is not None and render_mode not in self.metadata["render_modes"]:
                raise ValueError(f"render_mode must be 'rgb_array' or None, not {render_mode!r}")
            self.render_mode = render_mode
            self.capture_bonus = float(capture_bonus)
            self.possible_agents = ["pursuer", "evader"]
            self.agents = []
            self._chase = _Chase(scenario, game, action_repeat, random_start, start_ring)
            self._rng = np.random.default_rng()
            self._spaces = {
                "pursuer": (
                    spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_FIELDS),), dtype=np.float64),
                    spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64),
                ),
                "evader": (
                    spaces.Box(-np.inf, np.inf, shape=(len(EVADER_OBSERVATION_FIELDS),), dtype=np.float64),
                    spaces.Box(-math.pi, math.pi, shape=(1,), dtype=np.float64),
                ),
            }

        @property
        def scenario(self) -> Scenario:
            """The scenario."""
            return self._chase.scenario

        @property
        def game(self) -> Optional[Game]:
            """The classical game (for the baseline evader)."""
            return self._chase.game

        def observation_space(self, agent):
            return self._spaces[agent][0]

        def action_space(self, agent):
            return self._spaces[agent][1]

        def _observations(self):
            return {"pursuer": self._chase.pursuer_observation(), "evader": self._chase.evader_observation()}

        def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
            if seed is not None:
                self._rng = np.random.default_rng(seed)
                for i, a in enumerate(self.possible_agents):
                    self._spaces[a][1].seed(seed + i)
            self._chase.start(self._rng, options)
            self.agents = list(self.possible_agents)
            info = {"distance": self._chase.sim.distance()}
            return self._observations(), {a: dict(info) for a in self.agents}

        def step(self, actions):
            if not self.agents:
                raise RuntimeError("the episode has ended: call reset()")
            a = None
            if "pursuer" in actions:
                a = np.clip(_finite('actions["pursuer"]', np.asarray(actions["pursuer"], dtype=np.float64).reshape(2)), -1.0, 1.0)
            heading = None
            if "evader" in actions:
                heading = float(_finite('actions["evader"]', np.asarray(actions["evader"], dtype=np.float64).reshape(1))[0])
            r, terminated, truncated, info = self._chase.advance(a, heading, self.capture_bonus)
            agents = self.agents
            obs = self._observations()
            rewards = {"pursuer": float(r), "evader": float(-r)}
            terms = {a: terminated for a in agents}
            truncs = {a: truncated for a in agents}
            infos = {a: dict(info) for a in agents}
            if terminated or truncated:
                self.agents = []
            return (
                {a: obs[a] for a in agents},
                {a: rewards[a] for a in agents},
                terms,
                truncs,
                infos,
            )

        def render(self):
            if self.render_mode == "rgb_array":
                return self._chase.render()
            return None

        def close(self):
            pass


class SlipPursuitVector(gym.vector.VectorEnv):
    """``num_envs`` copies of ``SlipPursuit-v0`` stepped by one call in Rust, across threads with
    the interpreter lock released, into preallocated arrays: the same observation, action,
    reward and ends as :class:`SlipPursuitEnv` (the library's ``env::step`` for both, so an
    environment of the batch gives the single environment's numbers to the bit).

    ``gymnasium.make_vec("SlipPursuit-v0", num_envs=N)`` makes one (the id's vector entry point;
    ``vectorization_mode="sync"`` or ``"async"`` still gives Gymnasium's own wrappers of the
    single environment).

    * **Autoreset**: Gymnasium's ``NEXT_STEP`` mode (``metadata["autoreset_mode"]``): after an
      environment ends, the next ``step`` resets it, ignores its action and returns its first
      observation with reward 0 and neither end flag.
    * **Seeds**: ``reset(seed=s)`` seeds environment ``i`` with ``s + i`` (or ``seed`` is a list
      of one seed each), as Gymnasium's vector environments do; the random starts of later
      episodes come from the same generators.
    * **infos**: ``distance`` (m) every step; where an environment ended, ``outcome``
      (``int8``: 0 captured, 1 time limit, 2 diverged, -1 running) and ``capture_time`` (s,
      NaN if not captured), each with its ``_``-prefixed mask.
    * ``study_integrator=True`` runs the plant on the study integrator (ETDRK4 at the control
      period) instead of the scenario's.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        scenario: ScenarioLike = "near-optimal",
        game: Optional[Game] = None,
        capture_bonus: float = 10.0,
        action_repeat: int = 1,
        random_start: bool = False,
        start_ring: Tuple[float, float] = (3.0, 6.0),
        study_integrator: bool = False,
    ) -> None:
        from . import _native

        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be at least 1, not {num_envs}")
        # The checks and the shared game of the single environment.
        chase = _Chase(scenario, game, action_repeat, random_start, start_ring, study_integrator)
        self.scenario = chase.scenario
        self.game = chase.game
        self.num_envs = n = int(num_envs)
        self.capture_bonus = float(capture_bonus)
        self.random_start = random_start
        self.start_ring = chase.start_ring
        self._native = _native.Envs(
            self.scenario._native,
            None if self.game is None else self.game._native,
            n,
            self.capture_bonus,
            int(action_repeat),
        )
        self.single_observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_FIELDS),), dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, n)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, n)
        k = len(OBSERVATION_FIELDS)
        # What a native step writes: the observations, the reward, the distance and the capture
        # time in one float array, the end flags and the outcome in one int8 array (views name
        # their columns).
        self._values = np.zeros((n, k + 3))
        self._values[:, k + 2] = np.nan
        self._flags = np.zeros((n, 3), dtype=np.int8)
        self._flags[:, 2] = -1
        self._obs = self._values[:, :k]
        self._rewards = self._values[:, k]
        self._distance = self._values[:, k + 1]
        self._capture_time = self._values[:, k + 2]
        self._ended = np.zeros(n, dtype=bool)
        self._all = np.ones(n, dtype=bool)
        self._rngs = [np.random.default_rng() for _ in range(n)]

    def _start(self, i: int, options: Optional[Dict[str, Any]]) -> None:
        evader = _evader_start(self.scenario, self._rngs[i], options, self.random_start, self.start_ring)
        self._distance[i] = self._native.reset(i, evader, self._values)

    def reset(self, *, seed: Optional[Any] = None, options: Optional[Dict[str, Any]] = None):
        from gymnasium.utils import seeding

        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple)) else [int(seed) + i for i in range(self.num_envs)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be one int or {self.num_envs} of them, not {len(seeds)}")
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        for i in range(self.num_envs):
            self._start(i, options)
        self._ended[:] = False
        self._flags[:] = (0, 0, -1)
        self._capture_time[:] = np.nan
        return self._obs.copy(), {"distance": self._distance.copy(), "_distance": self._all.copy()}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, 2)
        ended = self._ended
        restarted = np.flatnonzero(ended)
        if restarted.size:
            if not np.isfinite(a[~ended]).all():
                raise ValueError(f"actions must be finite, got {a.tolist()}")
            for i in restarted:
                self._start(int(i), None)
            self._rewards[restarted] = 0.0
            self._capture_time[restarted] = np.nan
            self._flags[restarted] = (0, 0, -1)
            active = ~ended
        else:
            if not np.isfinite(a).all():
                raise ValueError(f"actions must be finite, got {a.tolist()}")
            active = self._all
        self._native.step(a, active, self._values, self._flags)
        terminated = self._flags[:, 0].astype(bool)
        truncated = self._flags[:, 1].astype(bool)
        self._ended = terminated | truncated
        infos: Dict[str, Any] = {"distance": self._distance.copy(), "_distance": self._all.copy()}
        if self._ended.any():
            infos["outcome"] = self._flags[:, 2].copy()
            infos["_outcome"] = self._ended.copy()
            infos["capture_time"] = self._capture_time.copy()
            infos["_capture_time"] = self._ended.copy()
        return self._obs.copy(), self._rewards.copy(), terminated, truncated, infos


if "SlipPursuit-v0" not in gym.registry:
    gym.register(
        id="SlipPursuit-v0",
        entry_point="pursuit.envs:SlipPursuitEnv",
        vector_entry_point="pursuit.envs:SlipPursuitVector",
    )

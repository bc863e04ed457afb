"""The paper's pursuers and the optimal evader as policies on the environments' observations.

Each policy is the library's own controller (no Python re-implementation), so a baseline inside
:class:`pursuit.envs.SlipPursuitEnv` plays the run that ``chauffeur run`` plays:

* :class:`Stage2Pursuer` -- input–output linearization tracking the classical game's play
  (preset ``feedback``);
* :class:`Stage3Pursuer` -- the near-optimal pursuer: sliding-mode extremum seeking of the
  lateral traction, speed sliding mode, traction observer (preset ``near-optimal``);
* :class:`OptimalEvader` -- the classical game's optimal evader, on the evader's observation of
  :class:`pursuit.envs.PursuitEvasionEnv`.

The pursuers keep state (the observer, integrals): call ``reset()`` at each new episode.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from . import Game, Scenario, ScenarioLike, _native

__all__ = ["OptimalEvader", "PursuerBaseline", "Stage2Pursuer", "Stage3Pursuer"]


class PursuerBaseline:
    """A scenario's slip-model pursuer as a policy: ``policy(observation) -> action`` with the
    observation and the normalised action of ``SlipPursuit-v0``."""

    def __init__(self, scenario: ScenarioLike, game: Optional[Game] = None) -> None:
        self.scenario = Scenario.load(scenario)
        if self.scenario.needs_game() and game is None:
            game = Game.solve(self.scenario)
        self._controller = _native.Controller(self.scenario._native, game._native if game is not None else None)
        self._torque_limit = self.scenario.torque_limit

    def torques(self, observation: np.ndarray) -> np.ndarray:
        """The torques ``[τ1, τ2]``, N·m, for an observation."""
        obs = np.asarray(observation, dtype=np.float64)
        m = np.ascontiguousarray(obs[:9])
        bx, by = obs[9], obs[10]
        c, s = math.cos(m[3]), math.sin(m[3])
        evader = (m[1] + c * bx - s * by, m[2] + s * bx + c * by)
        return np.array(self._controller.act(m, evader))

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        return self.torques(observation) / self._torque_limit

    def reset(self) -> None:
        """Forgets the episode."""
        self._controller.reset()


class Stage2Pursuer(PursuerBaseline):
    """The paper's Stage 2 pursuer (preset ``feedback`` unless another scenario is given)."""

    def __init__(self, scenario: ScenarioLike = "feedback", game: Optional[Game] = None) -> None:
        super().__init__(scenario, game)
        if self.scenario.pursuer_kind != "feedback":
            raise ValueError(f"Stage 2 is the `feedback` pursuer, not `{self.scenario.pursuer_kind}`")


class Stage3Pursuer(PursuerBaseline):
    """The paper's Stage 3 pursuer (preset ``near-optimal`` unless another scenario is given)."""

    def __init__(self, scenario: ScenarioLike = "near-optimal", game: Optional[Game] = None) -> None:
        super().__init__(scenario, game)
        if self.scenario.pursuer_kind != "near-optimal":
            raise ValueError(f"Stage 3 is the `near-optimal` pursuer, not `{self.scenario.pursuer_kind}`")


class OptimalEvader:
    """The classical game's optimal evader: ``policy(evader_observation) -> [heading]`` (rad,
    world frame), on the evader's observation of ``PursuitEvasionEnv``."""

    def __init__(self, scenario: ScenarioLike = "near-optimal", game: Optional[Game] = None) -> None:
        self.scenario = Scenario.load(scenario)
        self._evader = _native.Evader(self.scenario._native, game._native if game is not None else None)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        o = np.asarray(observation, dtype=np.float64)
        h = self._evader.heading(float(o[0]), (float(o[1]), float(o[2])), (float(o[3]), float(o[4]), float(o[5])))
        # The action space is [-π, π]; the heading is the same direction wrapped there.
        return np.array([math.atan2(math.sin(h), math.cos(h))])

    def reset(self) -> None:
        """Forgets the episode."""
        self._evader.reset()

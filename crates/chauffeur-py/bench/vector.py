"""Throughput of the batched environment (BENCHMARKS.md): env-steps per second of
``SlipPursuitVector`` against Gymnasium's ``SyncVectorEnv`` and ``AsyncVectorEnv`` of the single
``SlipPursuit-v0``, all with the same numerics, and where a batched step's time goes.

    python crates/chauffeur-py/bench/vector.py        # after scripts/test or maturin develop

N = 64 environments (``NUM_ENVS``), random actions (seeded), ``action_repeat`` 1 (one 1-ms
control period a step), random starts in the default ring, evaders playing the classical game's
optimal evasion. ``STEPS`` vector steps after 20 of warm-up; each figure is the best of
``ROUNDS`` rounds. The study integrator (ETDRK4 at 1 ms) first, then the presets' RK4 at 0.1 ms.
"""

from __future__ import annotations

import os
import time

import gymnasium as gym
import numpy as np

import pursuit
from pursuit.envs import SlipPursuitVector

N = int(os.environ.get("NUM_ENVS", "64"))
STEPS = int(os.environ.get("STEPS", "300"))
ROUNDS = int(os.environ.get("ROUNDS", "3"))


def rate(env, steps: int) -> float:
    """Env-steps per second over `steps` vector steps (best of ROUNDS)."""
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(20):
        env.step(rng.uniform(-1, 1, size=(N, 2)))
    best = 0.0
    for _ in range(ROUNDS):
        actions = rng.uniform(-1, 1, size=(steps, N, 2))
        t0 = time.perf_counter()
        for a in actions:
            env.step(a)
        best = max(best, steps * N / (time.perf_counter() - t0))
    return best


def native_rate(vec: SlipPursuitVector, steps: int) -> float:
    """The same, calling the native step alone (no autoreset, no copies, no infos)."""
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    active = np.ones(N, dtype=bool)
    best = 0.0
    for _ in range(ROUNDS):
        actions = rng.uniform(-1, 1, size=(steps, N, 2))
        t0 = time.perf_counter()
        for a in actions:
            vec._native.step(a, active, vec._values, vec._flags)
        best = max(best, steps * N / (time.perf_counter() - t0))
    return best


def main() -> None:
    game = pursuit.Game.solve("near-optimal")
    common = dict(game=game, random_start=True)
    for label, study in (("study integrator (ETDRK4, 1 ms)", True), ("the presets' RK4 at 0.1 ms", False)):
        steps = STEPS if study else max(STEPS // 4, 20)
        vec = SlipPursuitVector(N, "near-optimal", study_integrator=study, **common)
        v = rate(vec, steps)
        native = native_rate(vec, steps)
        flee = SlipPursuitVector(N, pursuit.Scenario.preset("near-optimal").replace({"evader.policy": "flee"}), study_integrator=study, **common)
        physics = native_rate(flee, steps)
        sync = gym.make_vec("SlipPursuit-v0", num_envs=N, vectorization_mode="sync", study_integrator=study, **common)
        s = rate(sync, max(steps // 10, 5))
        sync.close()
        a = gym.make_vec(
            "SlipPursuit-v0", num_envs=N, vectorization_mode="async", study_integrator=study, **common
        )
        asy = rate(a, max(steps // 10, 5))
        a.close()
        us = lambda r: 1e6 / r  # noqa: E731 - µs per env-step
        print(f"== {label}, N = {N}")
        print(f"SlipPursuitVector      {v:12.0f} env-steps/s  ({us(v):6.2f} µs per env-step)")
        print(f"SyncVectorEnv          {s:12.0f} env-steps/s  ({us(s):6.2f} µs)")
        print(f"AsyncVectorEnv         {asy:12.0f} env-steps/s  ({us(asy):6.2f} µs)")
        print(f"speed-up over the faster of the two: {v / max(s, asy):.1f}x")
        print("per env-step, on 2 threads:")
        print(f"  the plant, the pursuer's step, observation and reward (flee evader): {us(physics):6.2f} µs")
        print(f"  the optimal evader's play:                                          {us(native) - us(physics):6.2f} µs")
        print(f"  the Python boundary (autoreset, copies, infos):                     {us(v) - us(native):6.2f} µs")


if __name__ == "__main__":
    main()

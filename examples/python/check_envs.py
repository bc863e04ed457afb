"""Checks the environments and rolls out the baselines (trains nothing).

    pip install './crates/chauffeur-py[envs]'
    python examples/python/check_envs.py

Runs Gymnasium's check_env on SlipPursuit-v0 and PettingZoo's parallel_api_test on the
two-player game, then the Stage 2 and Stage 3 baselines from the paper's start and a random
policy, and prints each return and capture time.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import pursuit
from pursuit.baselines import OptimalEvader, Stage2Pursuer, Stage3Pursuer
from pursuit.envs import PursuitEvasionEnv

warnings.filterwarnings("ignore", message=".*Box observation space .* infinity")
game = pursuit.Game.solve("near-optimal")

env = gym.make("SlipPursuit-v0", game=game)
check_env(env.unwrapped)
parallel_api_test(PursuitEvasionEnv(game=game, action_repeat=20), num_cycles=200)


def rollout(env, policy):
    obs, _ = env.reset(seed=0)
    if hasattr(policy, "reset"):
        policy.reset()
    ret = 0.0
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        ret += r
        if term or trunc:
            return ret, info.get("capture_time")


for name, scenario, policy in [
    ("Stage 2", "feedback", Stage2Pursuer(game=game)),
    ("Stage 3", "near-optimal", Stage3Pursuer(game=game)),
]:
    e = gym.make("SlipPursuit-v0", scenario=scenario, game=game)
    ret, t = rollout(e, policy)
    print(f"{name}: return {ret:.3f}, capture at {t} s")

rng = np.random.default_rng(0)
e = gym.make("SlipPursuit-v0", game=game, action_repeat=10)
ret, t = rollout(e, lambda obs: rng.uniform(-1, 1, 2))
print(f"random torques (10 ms holds): return {ret:.3f}, capture at {t}")

two = PursuitEvasionEnv(game=game)
p, ev = Stage3Pursuer(game=game), OptimalEvader(game=game)
obs, _ = two.reset(seed=0)
while two.agents:
    obs, rewards, terms, truncs, infos = two.step({"pursuer": p(obs["pursuer"]), "evader": ev(obs["evader"])})
print(f"two-player, Stage 3 vs the optimal evader: capture at {infos['pursuer'].get('capture_time')} s")

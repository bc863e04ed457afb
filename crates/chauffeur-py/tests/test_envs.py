"""The Gymnasium and PettingZoo environments and the baselines."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import pursuit  # noqa: E402
from pursuit.baselines import OptimalEvader, Stage2Pursuer, Stage3Pursuer  # noqa: E402
from pursuit.envs import OBSERVATION_FIELDS, PursuitEvasionEnv, SlipPursuitEnv  # noqa: E402


def test_check_env_passes(game):
    from gymnasium.utils.env_checker import check_env

    env = gym.make("SlipPursuit-v0", game=game, render_mode="rgb_array", random_start=True).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        # The observation is unbounded on purpose (positions and the accumulated heading).
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value is.*infinity")
        check_env(env, skip_render_check=False)


def test_registered_and_made_by_id(game):
    env = gym.make("SlipPursuit-v0", game=game)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (len(OBSERVATION_FIELDS),)
    env.close()


def rollout(env, policy):
    obs, _ = env.reset()
    policy.reset()
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        total += r
        steps += 1
        if term or trunc:
            return total, steps, term, info


def test_stage3_baseline_in_the_env_captures_when_the_program_does(game):
    env = SlipPursuitEnv("near-optimal", game=game)
    total, steps, term, info = rollout(env, Stage3Pursuer(game=game))
    t = pursuit.run("near-optimal", game).capture_time
    assert term and info["captured"]
    # The baseline is the library's controller; its torques pass through the normalised action
    # (τ/τmax·τmax) and the evader through the body frame and back: round-off of 1e-16 relative,
    # which moves the capture time by far less than a nanosecond.
    assert abs(info["capture_time"] - t) < 1e-9
    # Reward: −Δt per step and the bonus at capture.
    assert total == pytest.approx(env.capture_bonus - info["capture_time"], abs=1e-9)
    assert steps == math.ceil(t / env.scenario.control_period)


def test_stage2_baseline_captures(game):
    env = SlipPursuitEnv("feedback", game=game)
    _, _, term, info = rollout(env, Stage2Pursuer(game=game))
    assert term and info["capture_time"] == pytest.approx(pursuit.run("feedback", game).capture_time, abs=1e-9)


def test_random_starts_are_seeded_and_in_the_ring(game):
    env = SlipPursuitEnv(game=game, random_start=True, start_ring=(3.0, 5.0))
    a, _ = env.reset(seed=42)
    b, _ = env.reset(seed=42)
    np.testing.assert_array_equal(a, b)
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        assert 3.0 - 1e-9 <= math.hypot(obs[9], obs[10]) <= 5.0 + 1e-9
    obs, _ = env.reset(options={"evader": (0.0, -6.0)})
    assert math.hypot(obs[9], obs[10]) == pytest.approx(math.hypot(0.0 - obs[1], -6.0 - obs[2]))


def test_truncated_at_the_time_limit(game):
    s = pursuit.Scenario.preset("near-optimal").replace({"game.time_limit": 0.05})
    env = SlipPursuitEnv(s, game=game)
    env.reset()
    steps = 0
    while True:
        _, _, term, trunc, info = env.step(np.zeros(2))
        steps += 1
        if term or trunc:
            break
    assert trunc and not term and info["outcome"] is pursuit.Outcome.TIME_LIMIT
    assert steps == 50


def test_render_draws_both_paths(game):
    env = SlipPursuitEnv(game=game, render_mode="rgb_array", action_repeat=20)
    env.reset()
    for _ in range(50):
        env.step(np.array([1.0, 0.5]))
    img = env.render()
    assert img.shape == (400, 400, 3) and img.dtype == np.uint8
    blue = np.all(img == (31, 119, 180), axis=-1).sum()
    red = np.all(img == (214, 39, 40), axis=-1).sum()
    assert blue > 50 and red > 50


def test_parallel_api_test_passes(game):
    from pettingzoo.test import parallel_api_test

    pytest.importorskip("pettingzoo")
    parallel_api_test(PursuitEvasionEnv(game=game, action_repeat=20), num_cycles=1000)


def test_two_player_game_with_both_baselines_is_the_program_s_run(game):
    env = PursuitEvasionEnv("near-optimal", game=game)
    pursuer, evader = Stage3Pursuer(game=game), OptimalEvader(game=game)
    obs, _ = env.reset(seed=0)
    total = {"pursuer": 0.0, "evader": 0.0}
    while env.agents:
        actions = {"pursuer": pursuer(obs["pursuer"]), "evader": evader(obs["evader"])}
        obs, rewards, terms, truncs, infos = env.step(actions)
        for a, r in rewards.items():
            total[a] += r
    assert terms["pursuer"] and terms["evader"]
    t = pursuit.run("near-optimal", game).capture_time
    assert abs(infos["pursuer"]["capture_time"] - t) < 1e-9
    assert total["pursuer"] == pytest.approx(-total["evader"], abs=1e-12)  # zero-sum


def test_bad_arguments_raise(game):
    with pytest.raises(ValueError):
        SlipPursuitEnv(game=game, action_repeat=0)
    with pytest.raises(ValueError):
        SlipPursuitEnv(game=game, render_mode="human")
    with pytest.raises(pursuit.ScenarioError):
        SlipPursuitEnv({"surface": {"mu": -1}})


def test_non_finite_actions_raise_naming_the_action(game):
    env = SlipPursuitEnv(game=game)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0]))
    two = PursuitEvasionEnv(game=game)
    two.reset(seed=1)
    with pytest.raises(ValueError, match="pursuer"):
        two.step({"pursuer": np.array([0.0, np.inf]), "evader": np.array([0.0])})
    with pytest.raises(ValueError, match="evader"):
        two.step({"pursuer": np.array([0.0, 0.0]), "evader": np.array([np.nan])})

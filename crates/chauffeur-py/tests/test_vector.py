"""The batched environment: one call in Rust steps N copies of ``SlipPursuit-v0``, each the
single environment's numbers to the bit."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import pursuit  # noqa: E402
from pursuit.envs import OBSERVATION_FIELDS, SlipPursuitEnv, SlipPursuitVector  # noqa: E402


def short(time_limit: float = 0.3) -> pursuit.Scenario:
    """The Stage 3 preset on the study integrator with a short time limit, so that episodes end
    (by capture from a near start, by the limit from a far one) within a test's steps."""
    return pursuit.Scenario.preset("near-optimal").replace(
        {"game.time_limit": time_limit, "numerics.integrator": "etdrk4", "numerics.plant_step": 0.001}
    )


def test_eight_environments_are_eight_single_environments_to_the_bit(game):
    n, seed = 8, 123
    kwargs = dict(game=game, random_start=True, start_ring=(0.6, 1.4), action_repeat=3)
    vec = SlipPursuitVector(n, short(), **kwargs)
    singles = [SlipPursuitEnv(short(), **kwargs) for _ in range(n)]
    obs, info = vec.reset(seed=seed)
    assert obs.shape == (n, len(OBSERVATION_FIELDS))
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=seed + i)
        np.testing.assert_array_equal(obs[i], o)
        assert info["distance"][i] == inf["distance"]
    rng = np.random.default_rng(7)
    ended = np.zeros(n, dtype=bool)
    episodes_ended = 0
    for _ in range(200):
        actions = rng.uniform(-1.0, 1.0, size=(n, 2))
        obs, rewards, term, trunc, infos = vec.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:
                # NEXT_STEP autoreset: this step resets the environment and ignores its action.
                o, _ = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, inf = env.step(actions[i])
                if te or tr:
                    episodes_ended += 1
                    assert infos["_outcome"][i]
                    assert pursuit.Outcome(["captured", "time_limit", "diverged"][infos["outcome"][i]]) is inf["outcome"]
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and term[i] == te and trunc[i] == tr, i
        ended = term | trunc
    # Every environment ended at least once on average, each end followed by an autoreset.
    assert episodes_ended >= n


def test_make_vec_picks_the_batched_environment_and_passes_gymnasium_s_spaces(game):
    env = gym.make_vec("SlipPursuit-v0", num_envs=4, game=game)
    assert isinstance(env.unwrapped, SlipPursuitVector)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs) and obs.dtype == np.float64
    actions = env.action_space.sample()
    obs, rewards, term, trunc, infos = env.step(actions)
    assert obs.shape == (4, 11) and rewards.shape == (4,) and term.dtype == bool and trunc.dtype == bool
    assert np.all(rewards < 0) and np.all(infos["distance"] > 0)
    assert env.metadata["autoreset_mode"] is gym.vector.AutoresetMode.NEXT_STEP
    # Gymnasium's own wrappers of the single environment stay available.
    sync = gym.make_vec("SlipPursuit-v0", num_envs=2, vectorization_mode="sync", game=game)
    assert isinstance(sync, gym.vector.SyncVectorEnv)
    env.close()
    sync.close()


def test_a_non_finite_action_raises_before_any_environment_moves(game):
    vec = SlipPursuitVector(2, short(), game=game)
    obs, _ = vec.reset(seed=1)
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.array([[0.0, 0.0], [np.nan, 0.0]]))
    again, *_ = vec.step(np.zeros((2, 2)))
    # Nothing moved at the refused call: the first step starts from the reset's time 0.
    assert np.all(again[:, 0] == pytest.approx(0.001))
    np.testing.assert_array_equal(obs[:, 0], [0.0, 0.0])


def test_bad_arguments_raise(game):
    with pytest.raises(ValueError):
        SlipPursuitVector(0, game=game)
    with pytest.raises(pursuit.ScenarioError):
        SlipPursuitVector(2, "classical")
    vec = SlipPursuitVector(2, game=game)
    with pytest.raises(ValueError):
        vec.reset(seed=[1, 2, 3])

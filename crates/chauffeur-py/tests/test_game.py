"""The classical game from Python: values vectorised, its plane, the optimal play, save/load."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pursuit


def test_value_broadcasts_and_equals_pointwise_calls(coarse_game):
    x = np.linspace(-3.0, 3.0, 7)
    y = np.linspace(-4.0, 4.0, 5)[:, None]
    t = coarse_game.value(x, y)
    assert t.shape == (5, 7)
    for j in range(5):
        for i in range(7):
            assert t[j, i] == coarse_game.value(x[i], y[j, 0])


def test_value_is_zero_inside_the_capture_circle_and_grows_with_distance(coarse_game):
    l = coarse_game.params["game"]["capture_radius"]
    assert coarse_game.value(0.5 * l, 0.0) == 0.0
    # Straight ahead (x along the pursuer's heading), the evader flees along the same line:
    # T = (d − l)/(w1 − w2). First-order scheme: within two grid spacings' worth of travel.
    g = coarse_game.params["game"]
    d = 4.0
    exact = (d - l) / (g["pursuer_speed"] - g["evader_speed"])
    dx = 2 * coarse_game.params["solver"]["extent"] / (coarse_game.params["solver"]["nodes"] - 1)
    assert coarse_game.value(d, 0.0) == pytest.approx(exact, abs=2 * dx / (g["pursuer_speed"] - g["evader_speed"]))
    assert coarse_game.value(5.0, 0.0) > coarse_game.value(3.0, 0.0)


def test_plane_is_the_grid_and_field(coarse_game):
    x, y, t = coarse_game.plane()
    assert t.shape == (len(y), len(x))
    assert np.all(np.diff(x) > 0) and np.all(np.diff(y) > 0)
    j, i = len(y) // 3, len(x) // 4
    assert t[j, i] == pytest.approx(coarse_game.value(x[i], y[j]), abs=1e-9)
    assert coarse_game.contains(x[i], y[j]) and not coarse_game.contains(1e3, 0.0)


def test_optimal_play_at_states(coarse_game):
    p = coarse_game.play([4.0, -1.0, -1.0], [0.0, 2.0, -2.0])
    assert p["turn"].shape == (3,)
    assert np.all(np.abs(p["turn"]) <= 1.0)
    # Straight ahead: no turn. Behind-left and behind-right: opposite turns (the game is mirror
    # symmetric in y).
    assert p["turn"][0] == pytest.approx(0.0, abs=1e-9)
    assert p["turn"][1] == pytest.approx(-p["turn"][2], abs=1e-6) and p["turn"][1] != 0.0
    assert set(p["segment"]) <= {"straight", "curve"}


def test_save_and_load_round_trip_and_numpy_reads_the_file(coarse_game, tmp_path):
    path = tmp_path / "game.npz"
    coarse_game.save(path)
    again = pursuit.Game.load(path)
    x = np.linspace(-5, 5, 11)
    np.testing.assert_array_equal(again.value(x, x), coarse_game.value(x, x))
    assert again.params == coarse_game.params
    with np.load(path) as f:
        assert len(f.files) > 0
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".pursuit-")], "no temporary file is left"


def test_a_bad_saved_game_raises(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    with pytest.raises(pursuit.ScenarioError):
        pursuit.Game.load(bad)
    with pytest.raises(pursuit.ScenarioError):
        pursuit.Game.load(tmp_path / "missing.npz")


def test_solve_refuses_bad_settings_by_key():
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.Game.solve("classical", nodes=2)
    assert e.value.key == "solver.nodes"
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.Game.solve("classical", turn_radius=math.inf)
    assert e.value.key == "game.turn_radius"


def test_a_solve_reports_its_progress_and_ends_with_every_reachable_node_reached(coarse_game):
    calls = []
    g = pursuit.Game.solve("classical", nodes=101, progress=lambda *p: calls.append(p))
    assert calls, "the final report at least"
    steps, max_steps, front, unreached, nodes = calls[-1]
    # The same game as without the callback, and a consistent final report: the front's time
    # is the steps taken times the step, within the budget.
    np.testing.assert_array_equal(g.value([1.0, -2.0], [3.0, 0.5]), coarse_game.value([1.0, -2.0], [3.0, 0.5]))
    assert 0 < steps <= max_steps and front > 0 and 0 <= unreached < nodes
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


def test_games_and_scenarios_pickle(coarse_game, tmp_path):
    import pickle

    g = pickle.loads(pickle.dumps(coarse_game))
    np.testing.assert_array_equal(g.value([1.0, -2.0], [3.0, 0.5]), coarse_game.value([1.0, -2.0], [3.0, 0.5]))
    (tmp_path / "torques.csv").write_text("t,tau1,tau2\n0,0.1,0.1\n1,0.2,0.1\n")
    (tmp_path / "s.toml").write_text('[pursuer]\nkind = "open-loop"\nschedule_file = "torques.csv"\n')
    for s in (pursuit.Scenario.preset("near-optimal"), pursuit.Scenario.from_file(tmp_path / "s.toml")):
        assert pickle.loads(pickle.dumps(s)) == s
        assert s.replace(name="x").name == "x"


def test_value_at_start_is_the_run_s_and_none_off_the_grid(game):
    s = pursuit.Scenario.preset("near-optimal")
    assert s.value_at_start(game) == pursuit.run(s, game).game_value_at_start
    assert s.replace({"start.evader": [0.0, -10.0]}).value_at_start(game) is None

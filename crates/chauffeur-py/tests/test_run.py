"""A run from Python is the program's run: same capture time to the last digit, same columns,
same numbers."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import pursuit
from conftest import run_cli


@pytest.fixture(scope="module")
def program_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    run_cli(cli, "run", "near-optimal", "--out", str(out / "r"), cwd=out)
    summary = json.loads((out / "r" / "summary.json").read_text())
    with open(out / "r" / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    return summary, rows


def test_near_optimal_capture_time_is_the_program_s_to_the_last_digit(program_run, game):
    summary, _ = program_run
    r = pursuit.run("near-optimal", game)
    assert r.captured and r.outcome is pursuit.Outcome.CAPTURED and r.failure is None
    assert summary["outcome"] == r.outcome == "captured"
    # Both are the library's f64 printed at full precision: equal, not close.
    assert r.capture_time == summary["capture_time"]
    assert r.final_distance == summary["final_distance"]
    assert r.game_value_at_start == summary["details"]["game_value_at_start"]


def test_trajectory_has_the_csv_columns_and_values(program_run, game):
    _, rows = program_run
    header, body = rows[0], rows[1:]
    r = pursuit.run("near-optimal", game)
    assert list(r.trajectory) == header
    assert len(r.trajectory["t"]) == len(body)
    for j, name in enumerate(header[:-1]):
        csv_col = np.array([float(row[j]) if row[j] != "" else np.nan for row in body])
        np.testing.assert_array_equal(r.trajectory[name], csv_col, err_msg=name)
    assert list(r.trajectory["segment"]) == [row[-1] for row in body]


def test_to_pandas_gives_the_same_columns(game):
    pd = pytest.importorskip("pandas")
    r = pursuit.run("near-optimal", game)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(r.trajectory)
    assert len(df) == len(r.trajectory["t"])


def test_the_game_is_solved_when_not_given_and_a_wrong_game_is_refused(coarse_game):
    # A run of a scenario with another solver grid than the game's is refused, not run wrongly.
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.run("near-optimal", coarse_game)
    assert e.value.key is not None
    # The kinematic Stage 1 run needs no slip columns: they are NaN (the CSV's empty fields).
    r = pursuit.run(pursuit.Scenario.preset("classical").replace({"solver.nodes": 101}), coarse_game)
    assert r.captured
    assert np.isnan(r.trajectory["F3"]).all()

"""Studies from Python give the rows of `chauffeur sweep`; progress and interruption."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import pursuit
from pursuit import _native
from conftest import run_cli

STUDY = """\
base = "near-optimal"
combine = "product"
[[vary]]
key = "solver.nodes"
values = [101]
[[vary]]
key = "numerics.integrator"
values = ["etdrk4"]
[[vary]]
key = "numerics.plant_step"
values = [0.001]
[[vary]]
key = "surface.mu"
values = [0.3, 0.7]
[[vary]]
key = "start.evader"
random = { count = 3, seed = 7, low = [-4.0, -4.0], high = [4.0, 4.0] }
"""


def test_study_rows_are_the_program_s(cli, tmp_path):
    (tmp_path / "study.toml").write_text(STUDY)
    run_cli(cli, "sweep", "study.toml", "--out", "out", "--threads", "2", cwd=tmp_path)
    with open(tmp_path / "out" / "results.csv", newline="") as f:
        program = list(csv.reader(f))
    import json

    header, rows = _native.run_study(json.dumps(pursuit._toml_loads(STUDY)), None, 2, None)
    assert [header, *rows] == program
    cols = pursuit.run_study(tmp_path / "study.toml", threads=1)
    assert list(cols) == program[0]
    assert cols["index"].tolist() == list(range(6))
    assert cols["captured"].dtype == bool
    np.testing.assert_array_equal(cols["surface.mu"], [0.3, 0.3, 0.3, 0.7, 0.7, 0.7])
    times = [float(r[program[0].index("capture_time")]) if r[program[0].index("capture_time")] else np.nan for r in program[1:]]
    np.testing.assert_array_equal(cols["capture_time"], times)


def test_dict_study_progress_and_frame():
    study = {"base": "near-optimal", "vary": [{"key": "solver.nodes", "values": [101]}, {"key": "surface.mu", "values": [0.3, 0.5]}]}
    seen = []
    df = pursuit.run_study(study, progress=lambda done, total: seen.append((done, total)), as_frame=True)
    assert len(df) == 2 and df["captured"].all()
    assert seen and seen[-1] == (2, 2)
    assert all(0 <= d <= t == 2 for d, t in seen)


def test_an_exception_in_progress_stops_the_study_and_is_raised():
    study = {"base": "near-optimal", "vary": [{"key": "solver.nodes", "values": [101]}, {"key": "surface.mu", "range": {"start": 0.2, "stop": 1.0, "count": 40}}]}

    def interrupt(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        pursuit.run_study(study, threads=1, progress=interrupt)


def test_a_bad_study_raises_before_any_run():
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.run_study({"base": "near-optimal", "vary": [{"key": "surface.muu", "values": [0.3]}]})
    assert "surface.muu" in str(e.value)
    with pytest.raises(pursuit.ScenarioError):
        pursuit.run_study({"base": "near-optimal", "vary": [{"key": "surface.mu", "values": [-1.0]}]})


def test_ctrl_c_stops_a_long_study():
    import os
    import signal
    import threading

    # 400 runs (about 20 s on one thread, each until its capture); SIGINT after half a second.
    study = {
        "base": "near-optimal",
        "vary": [
            {"key": "solver.nodes", "values": [101]},
            {"key": "start.evader", "random": {"count": 400, "seed": 3, "low": [-4.0, -4.0], "high": [4.0, 4.0]}},
        ],
    }
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    seen = []
    # Python keeps SIGINT ignored when it starts with it ignored (a shell's background job without
    # job control): install the handler an interactive session has, so that the signal is the
    # Ctrl-C this test stands for.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer.start()
    try:
        # Without the interrupt the study would finish and return: raising is the check.
        with pytest.raises(KeyboardInterrupt):
            pursuit.run_study(study, threads=1, progress=lambda done, total: seen.append(done))
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # It stopped at the runs in flight: the last progress report is short of the 400.
    assert not seen or seen[-1] < 400

"""The stepped run: its own players give the run bit for bit; inputs from outside take over."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pursuit


def test_stepping_without_inputs_is_the_run(game):
    sim = pursuit.Simulation("near-optimal", game, record=True)
    n = 0
    while not sim.step():
        n += 1
    r = pursuit.run("near-optimal", game)
    assert sim.summary()["capture_time"] == r.capture_time
    for name, col in sim.trajectory().items():
        if name != "segment":
            np.testing.assert_array_equal(col, r.trajectory[name], err_msg=name)
    # After the end a step does nothing.
    assert sim.step() and sim.summary()["capture_time"] == r.capture_time


def test_outside_evader_heading_moves_the_evader_at_its_speed(game):
    s = pursuit.Scenario.preset("near-optimal")
    sim = pursuit.Simulation(s, game)
    e0 = sim.evader()
    steps = 500
    for _ in range(steps):
        sim.step(evader_heading=-math.pi / 2)
    travelled = s.evader_speed * steps * s.control_period
    # Simple motion integrated exactly: straight along −y at the evader's speed.
    np.testing.assert_allclose(sim.evader(), e0 + [0.0, -travelled], rtol=0, atol=1e-12)
    assert sim.time == pytest.approx(steps * s.control_period, abs=1e-12)


def test_outside_torques_drive_the_slip_pursuer(game):
    s = pursuit.Scenario.preset("near-optimal")
    sim = pursuit.Simulation(s, game)
    m0 = sim.measurement()
    assert m0.shape == (len(pursuit.MEASUREMENT_FIELDS),)
    # Equal positive torques on both wheels accelerate it straight ahead (no yaw moment).
    for _ in range(200):
        sim.step(torques=(s.torque_limit, s.torque_limit), evader_heading=0.0)
    m = sim.measurement()
    assert m[4] > m0[4]
    assert abs(m[6]) < 1e-9 and abs(m[3] - m0[3]) < 1e-9


def test_wrong_input_kind_raises_and_the_interpreter_survives(game, coarse_game):
    sim = pursuit.Simulation("near-optimal", game)
    with pytest.raises(ValueError):
        sim.step(turn=0.1)
    with pytest.raises(ValueError):
        sim.step(torques=(1.0, 2.0, 3.0))
    k = pursuit.Simulation(pursuit.Scenario.preset("classical").replace({"solver.nodes": 101}), coarse_game)
    assert k.kinematic
    with pytest.raises(ValueError):
        k.step(torques=(0.0, 0.0))
    # The kinematic body turning at its minimum radius R = 2 m: after a quarter circle
    # (π R / 2 / w1 seconds) it heads 90° left of where it started.
    d = k.scenario.to_dict()
    R, w1 = d["game"]["turn_radius"], d["game"]["pursuer_speed"]
    periods = round(math.pi * R / 2 / w1 / k.scenario.control_period)
    phi0 = k.measurement()[3]
    for _ in range(periods):
        k.step(turn=1.0 / R, evader_heading=0.0)
    assert k.measurement()[3] - phi0 == pytest.approx(math.pi / 2, abs=2 * w1 / R * k.scenario.control_period)


def test_reset_starts_over(game):
    sim = pursuit.Simulation("near-optimal", game)
    first = sim.measurement()
    for _ in range(100):
        sim.step()
    sim.reset()
    np.testing.assert_array_equal(sim.measurement(), first)
    assert sim.time == 0.0


def test_non_finite_torques_headings_and_turns_are_refused_by_name(coarse_game):
    import math

    sim = pursuit.Simulation(pursuit.Scenario.preset("near-optimal").replace({"solver.nodes": 101}), coarse_game)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match="tau1"):
            sim.step(torques=(bad, 0.0))
        with pytest.raises(ValueError, match="tau2"):
            sim.step(torques=(0.0, bad))
        with pytest.raises(ValueError, match="evader_heading"):
            sim.step(evader_heading=bad)
    # Nothing was stepped by the refused calls.
    assert sim.time == 0.0
    k = pursuit.Simulation(pursuit.Scenario.preset("classical").replace({"solver.nodes": 101}), coarse_game)
    with pytest.raises(ValueError, match="turn"):
        k.step(turn=math.nan)


def test_a_large_schedule_is_converted_whole_and_a_bad_knot_is_named():
    n = 1_000_000
    t = np.linspace(0.0, 10.0, n)
    tau = np.full(n, 0.2)
    s = pursuit.Scenario.preset("open-loop-turn").replace({"pursuer.schedule": {"t": t, "tau1": tau, "tau2": tau}})
    back = s.to_dict()["pursuer"]["schedule"]
    assert len(back["t"]) == n and back["t"][-1] == 10.0 and back["tau2"][123] == 0.2
    tau[777] = np.nan
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.Scenario.preset("open-loop-turn").replace({"pursuer.schedule": {"t": t, "tau1": tau, "tau2": tau}})
    assert e.value.key == "pursuer.schedule.tau1[777]"

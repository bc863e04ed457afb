"""The adversary from Python is the library's: its worst case is at least the own evader's, and
the scenario it returns re-plays the worst case to the bit."""

from __future__ import annotations

import pytest

import pursuit


def test_the_worst_case_re_plays_and_is_never_below_the_own_evader():
    seen = []
    # Stage 1 (cheap runs) with a small budget: the own evader, flight, constant headings and a
    # few CMA-ES generations.
    r = pursuit.challenge(
        "classical", budget=60, without=["variant-a", "variant-b"], progress=lambda n, t: seen.append((n, t))
    )
    assert r["worst_capture_time"] >= r["own_capture_time"]
    assert r["evaluations"] <= 60
    names = [t["evader"] for t in r["tried"]]
    assert "own game's evader" in names and "flee" in names
    assert r["worst_evader"] in names
    # The progress never goes down.
    best = [p["best"] for p in r["progress"]]
    assert best == sorted(best)
    again = pursuit.run(r["worst"])
    assert again.capture_time == r["worst_schedule_time"]
    assert abs(again.capture_time - r["worst_capture_time"]) < 1e-9


def test_a_bad_candidate_or_budget_is_refused_by_name():
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.challenge("classical", without=["variant-c"])
    assert e.value.key == "without"
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.challenge("classical", budget=0)
    assert e.value.key == "budget"

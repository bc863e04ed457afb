"""The reproduction as data: Table I's rows are the runs' own capture times."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import pursuit


@pytest.fixture(scope="module")
def reproduction(game):
    """The reproduction's record: `reproduction.json` of the one reproduction the test suite makes
    (`scripts/test` runs `chauffeur reproduce` into `$CHAUFFEUR_REPRODUCTION/paper`; it is the
    library's `Reproduction::data`, the record `pursuit.reproduce()` returns), else
    `pursuit.reproduce()` itself (a few minutes)."""
    shared = os.environ.get("CHAUFFEUR_REPRODUCTION")
    if shared:
        return json.loads((Path(shared) / "paper" / "reproduction.json").read_text(encoding="utf-8"))
    return pursuit.reproduce(game)


def test_reproduce_refuses_a_game_that_is_not_the_presets(coarse_game):
    # The binding's own door, checked before any run: the presets' game is 401² nodes.
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.reproduce(coarse_game)
    assert e.value.key == "solver.nodes"


def test_reproduce_returns_table_one_and_the_sensitivity(game, reproduction):
    r = reproduction
    table = {row["preset"]: row for row in r["table"]}
    assert {"classical", "feedback", "near-optimal"} <= set(table)
    # Our column is the stage's run (the same library call as pursuit.run).
    for preset in ("feedback", "near-optimal"):
        assert table[preset]["ours"] == pursuit.run(preset, game).capture_time
    # The paper's column is the paper's: 8.7 s for the classical game, 6.8 s for Stage 3.
    assert table["classical"]["paper"] == 8.7 and table["near-optimal"]["paper"] == 6.8
    # The paper's qualitative result: Stage 3 captures before Stage 2 on the base surface.
    assert table["near-optimal"]["ours"] < table["feedback"]["ours"]
    mus = {s["variant"]["Surface"] for s in r["sensitivity"] if "Surface" in s["variant"]}
    assert {0.2, 0.3, 0.5, 0.7, 1.0} <= mus
    assert r["game_value"]["extrapolated"] > 0 and len(r["optimum"]) == 5
    # Variant B (the yaw rate built up by the wheels within the torque bound) can only be slower
    # than variant A (any yaw rate at once): the yaw inertia costs time on every surface, by far
    # more than B's lower least speed (0 against 0.3 m/s) could give back (measured: 21 to 109 %).
    for row in r["optimum"]:
        a, b = row["value"]["values"][2], row["wheel_forces"]["values"][2]
        assert b > a, row
    # The traction-aware pursuer's top-speed games, on its own speed band and one grid: where it
    # turns at once (μ ≥ 0.5) building the yaw rate up under the torque bound costs well over 10 %
    # against turning instantly (measured 16 % on μ = 0.5 to 86 % on μ = 1); on μ ≤ 0.3 it runs
    # away first and the two are within 1 % (so not asserted there).
    surfaces = [b for b in r["beyond"] if "Surface" in b["variant"]]
    assert len(surfaces) == 5
    for b in surfaces:
        top = b["top_speed"]
        assert top["least_speed"] <= b["least_speed"] + 1e-12 and top["least_speed"] < 2.0
        if b["variant"]["Surface"] >= 0.5:
            a, w = top["instant_turn"]["values"][2], top["wheel_forces"]["values"][2]
            assert w > 1.1 * a, b
    # Every pursuer against the adversary: its worst case at least its own evader's time.
    assert [w["preset"] for w in r["worst_case"]] == [
        "classical",
        "feedback",
        "near-optimal",
        "traction-aware",
        "traction-optimal",
    ]
    for w in r["worst_case"]:
        assert w["worst"] >= w["own"], w
    # The slip pursuers under disturbances: undisturbed is their own run (the worst-case table's
    # own time), and each row has every disturbance.
    own = {w["preset"]: w["own"] for w in r["worst_case"]}
    assert [x["preset"] for x in r["robustness"]] == ["feedback", "near-optimal", "traction-aware", "traction-optimal"]
    for x in r["robustness"]:
        assert len(x["capture"]) == 9 and x["capture"][0] == own[x["preset"]], x
        # With every disturbance on, the adversary's worst case is at least the own evader's.
        if x["capture"][-1] is not None and x["worst_with_all"] is not None:
            assert x["worst_with_all"] >= x["capture"][-1], x

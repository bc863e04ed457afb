"""The reproduction as data: Table I's rows are the runs' own capture times."""

from __future__ import annotations

import pursuit


def test_reproduce_returns_table_one_and_the_sensitivity(game):
    r = pursuit.reproduce(game)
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
    # more than B's lower least speed (0 against 0.3 m/s) could give back (measured: 15 to 62 %).
    for row in r["optimum"]:
        a, b = row["value"]["values"][2], row["wheel_forces"]["values"][2]
        assert b > a, row

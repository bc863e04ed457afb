"""The Python package's overhead (BENCHMARKS.md): a stepped 10-s Stage 3 run driven from Python,
and `pursuit.run` against the library's own run of the same scenario.

    python crates/chauffeur-py/bench/overhead.py          # after scripts/test or maturin develop
    cargo run --release -p chauffeur --example profile_stage3   # the library's figures

The scenario is profile_stage3's: near-optimal, evader at (0, -6), time limit 10 s, the study
integrator (etdrk4, 1 ms). Medians of REPS repetitions, one thread; the game is solved once,
outside the timings.
"""

from __future__ import annotations

import math
import os
import statistics
import time

import pursuit

REPS = int(os.environ.get("REPS", "15"))

base = pursuit.Scenario.preset("near-optimal").replace(
    {
        "start.evader": [0.0, -6.0],
        "game.time_limit": 10.0,
        "numerics.plant_step": 1e-3,
        "numerics.integrator": "etdrk4",
    }
)
game = pursuit.Game.solve(base)

# 1. 10 000 step calls with the evader's heading from Python (it runs along −y, so the
#    10-s run is not cut short by a capture: the gap grows at first).
far = base.replace({"start.evader": [0.0, -30.0]})
stepped = []
for _ in range(REPS):
    sim = pursuit.Simulation(far, game)
    t0 = time.perf_counter()
    calls = 0
    for _ in range(10_000):
        calls += 1
        if sim.step(evader_heading=-math.pi / 2):
            break
    stepped.append(time.perf_counter() - t0)
    assert calls == 10_000, calls
# 2. pursuit.run (the rows as numpy arrays) of profile_stage3's run.
runs = []
for _ in range(REPS):
    t0 = time.perf_counter()
    r = pursuit.run(base, game)
    runs.append(time.perf_counter() - t0)

med = statistics.median
print(f"stepped from Python, 10 000 steps with an outside evader: {med(stepped) * 1e3:.1f} ms")
print(f"pursuit.run of profile_stage3's 10-s run (rows as numpy arrays): {med(runs) * 1e3:.2f} ms ({r})")

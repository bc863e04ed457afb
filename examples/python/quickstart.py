"""chauffeur from Python in five steps: a run, its paths and traction, the game's heat map and a
small study in a DataFrame.

    pip install ./crates/chauffeur-py matplotlib pandas
    python examples/python/quickstart.py [OUT_DIR]

Writes paths.png, traction.png and game.png into OUT_DIR (default out/python) and prints the
study's table.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pursuit  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)

# 1. The classical game, solved once (401² nodes, about a second) and shared by the runs.
game = pursuit.Game.solve("near-optimal")

# 2. The paper's Stage 3 run: the summary as attributes, the trajectory as numpy arrays.
s = pursuit.Scenario.preset("near-optimal")
r = pursuit.run(s, game)
print(f"Stage 3 on mu = {s.to_dict()['surface']['mu']}: {r}")
tr = r.trajectory

# 3. Paths, and the lateral traction F3 with the observer's estimate against the peak.
fig, ax = plt.subplots(figsize=(5, 5))
ax.plot(tr["px"], tr["py"], label="pursuer")
ax.plot(tr["ex"], tr["ey"], label="evader")
ax.set(xlabel="x (m)", ylabel="y (m)", title="Stage 3 paths", aspect="equal")
ax.legend()
fig.savefig(out / "paths.png", dpi=120)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(tr["t"], tr["F3"], label="F3 (true)")
ax.plot(tr["t"], tr["F3_hat"], "--", label="F3 estimate")
ax.set(xlabel="t (s)", ylabel="lateral traction F3 (N)", title="Lateral traction")
ax.legend()
fig.tight_layout()
fig.savefig(out / "traction.png", dpi=120)

# 4. The game's value T(x, y) in the pursuer's frame (x ahead, y to the left).
x, y, T = game.plane()
fig, ax = plt.subplots(figsize=(5.5, 5))
mesh = ax.pcolormesh(x, y, np.where(np.isfinite(T), T, np.nan), shading="auto")
fig.colorbar(mesh, label="capture time T (s)")
ax.set(xlabel="x, ahead of the pursuer (m)", ylabel="y, to its left (m)", title="Classical game value", aspect="equal")
fig.savefig(out / "game.png", dpi=120)

# 5. A small study: Stage 3 over the surface, as a DataFrame (pandas).
study = {
    "base": "near-optimal",
    "vary": [
        {"key": "numerics.integrator", "values": ["etdrk4"]},
        {"key": "numerics.plant_step", "values": [0.001]},
        {"key": "surface.mu", "values": [0.3, 0.5, 0.7]},
    ],
}
try:
    df = pursuit.run_study(study, as_frame=True)
    print(df[["surface.mu", "captured", "capture_time"]].to_string(index=False))
except ImportError:
    cols = pursuit.run_study(study)
    print(dict(mu=cols["surface.mu"], T=cols["capture_time"]))
print(f"figures in {out}")

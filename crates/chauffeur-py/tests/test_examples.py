"""The Python examples run as written."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import REPO

EXAMPLES = REPO / "examples" / "python"


def run_example(name, *args, cwd):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_quickstart_writes_its_figures(tmp_path):
    pytest.importorskip("matplotlib")
    stdout = run_example("quickstart.py", str(tmp_path / "figs"), cwd=tmp_path)
    for f in ("paths.png", "traction.png", "game.png"):
        data = (tmp_path / "figs" / f).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", f
    assert "captured at" in stdout


def test_check_envs_rolls_out_the_baselines(tmp_path):
    pytest.importorskip("pettingzoo")
    stdout = run_example("check_envs.py", cwd=tmp_path)
    assert "Stage 3: return" in stdout and "two-player" in stdout

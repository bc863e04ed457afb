"""Shared fixtures: the program's binary (for the same-numbers tests) and one solved game."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

import pursuit

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `chauffeur` program (`CHAUFFEUR_BIN`, else the release build of this checkout;
    scripts/test builds it first)."""
    path = Path(os.environ.get("CHAUFFEUR_BIN", REPO / "target" / "release" / "chauffeur")).resolve()
    if not path.is_file():
        pytest.fail(f"the program is not built at {path}: run `cargo build --release` (scripts/test does)")
    return path


def run_cli(cli: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    out = subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out


@pytest.fixture(scope="session")
def game() -> pursuit.Game:
    """The presets' classical game (401² nodes, about a second)."""
    return pursuit.Game.solve("near-optimal")


@pytest.fixture(scope="session")
def coarse_game() -> pursuit.Game:
    """A coarse classical game (101² nodes) for the game's own tests."""
    return pursuit.Game.solve("classical", nodes=101)

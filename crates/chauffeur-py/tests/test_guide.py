"""The guide's walkthrough runs as written: every ``python`` block of
docs/guide/src/walkthrough.md, in order, in one namespace, in a fresh folder (its own asserts are
the checks)."""

from __future__ import annotations

import re

import pytest

from conftest import REPO

WALKTHROUGH = REPO / "docs" / "guide" / "src" / "walkthrough.md"


def blocks(text: str) -> list[str]:
    """The fenced ``python`` blocks of a Markdown text (not ``python,ignore`` or other tags)."""
    return re.findall(r"^```python\n(.*?)^```$", text, flags=re.S | re.M)


def test_the_block_reader_takes_only_python_blocks():
    text = "a\n```python\nx = 1\n```\n```sh\nls\n```\n```python,ignore\ny\n```\n```python\nz = 2\n```\n"
    assert blocks(text) == ["x = 1\n", "z = 2\n"]


def test_the_walkthrough_runs(tmp_path, monkeypatch):
    pytest.importorskip("gymnasium")
    pytest.importorskip("pandas")
    code = blocks(WALKTHROUGH.read_text(encoding="utf-8"))
    assert len(code) >= 5, "the walkthrough has its cells"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "walkthrough"}
    for k, cell in enumerate(code):
        exec(compile(cell, f"{WALKTHROUGH.name}, block {k + 1}", "exec"), namespace)

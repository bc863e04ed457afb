"""The tests run against the package as pip installs it (scripts/test sets CHAUFFEUR_INSTALLED
after ``pip install ./crates/chauffeur-py``), not against the source tree."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import pursuit
from conftest import REPO


@pytest.mark.skipif(not os.environ.get("CHAUFFEUR_INSTALLED"), reason="not run from an installed wheel (scripts/test)")
def test_the_package_is_imported_from_its_install_not_the_source_tree():
    where = Path(pursuit.__file__).resolve()
    assert "site-packages" in where.parts, where
    source = REPO / "crates" / "chauffeur-py"
    assert source not in where.parents, f"{where} is the source tree's"
    native = Path(pursuit._native.__file__).resolve()
    assert native.parent == where.parent and native.name.endswith((".abi3.so", ".pyd")), native

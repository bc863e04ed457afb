"""Scenarios from presets, TOML, files and dicts; bad input raises ScenarioError naming the key."""

from __future__ import annotations

import math

import pytest

import pursuit
from pursuit import Scenario, ScenarioError


def test_presets_load_and_round_trip_through_toml_and_dict():
    names = Scenario.presets()
    assert {"classical", "feedback", "near-optimal"} <= set(names)
    for name in names:
        s = Scenario.preset(name)
        assert Scenario.from_toml(s.to_toml()) == s
        assert Scenario.from_dict(s.to_dict()) == s
        assert Scenario.load(name) == s


def test_omitted_keys_take_the_defaults_and_replace_sets_dotted_keys():
    s = Scenario.from_dict({"pursuer": {"kind": "near-optimal"}, "surface": {"mu": 0.5}})
    assert s.to_dict()["surface"]["mu"] == 0.5
    assert s.to_dict()["robot"] == Scenario.preset("near-optimal").to_dict()["robot"]
    t = Scenario.preset("near-optimal").replace({"surface.mu": 0.7, "start.evader": [1.0, -4.0]})
    d = t.to_dict()
    assert d["surface"]["mu"] == 0.7 and d["start"]["evader"] == [1.0, -4.0]
    # The original is unchanged (scenarios are values).
    assert Scenario.preset("near-optimal").to_dict()["surface"]["mu"] == 0.3


def test_wrong_type_names_the_key():
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict({"surface": {"mu": "wet"}})
    assert e.value.key == "surface.mu"
    assert "surface.mu" in str(e.value)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("bad", [-1.0, 0.0, math.nan, math.inf, 1e300])
def test_out_of_range_and_non_finite_values_name_key_value_and_range(bad):
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict({"surface": {"mu": bad}})
    assert e.value.key == "surface.mu"
    assert e.value.allowed, "the message says what is allowed"


def test_unknown_key_is_refused_by_name():
    with pytest.raises(ScenarioError) as e:
        Scenario.from_toml("[surface]\nmuu = 0.3\n")
    assert "muu" in str(e.value)


def test_syntax_errors_missing_files_and_unknown_presets_raise():
    with pytest.raises(ScenarioError):
        Scenario.from_toml("[surface\nmu = 0.3\n")
    with pytest.raises(ScenarioError):
        Scenario.from_file("/nonexistent/scenario.toml")
    with pytest.raises(ScenarioError) as e:
        Scenario.preset("no-such-preset")
    assert "near-optimal" in str(e.value)  # the message lists the presets
    with pytest.raises(ScenarioError):
        Scenario.from_dict([1, 2])  # not a dict of sections


def test_schedule_file_is_read_beside_the_scenario_file(tmp_path):
    (tmp_path / "torques.csv").write_text("t,tau1,tau2\n0,0.1,0.1\n1,0.2,0.1\n")
    (tmp_path / "s.toml").write_text('[pursuer]\nkind = "open-loop"\nschedule_file = "torques.csv"\n')
    s = Scenario.from_file(tmp_path / "s.toml")
    assert s.to_dict()["pursuer"]["schedule"]["tau1"] == [0.1, 0.2]
    (tmp_path / "bad.csv").write_text("t,tau1,tau2\n0,x,0.1\n")
    (tmp_path / "b.toml").write_text('[pursuer]\nkind = "open-loop"\nschedule_file = "bad.csv"\n')
    with pytest.raises(ScenarioError) as e:
        Scenario.from_file(tmp_path / "b.toml")
    assert e.value.key == "pursuer.schedule_file" and "row 2" in str(e.value)


def test_version_is_the_library_s():
    assert pursuit.__version__.count(".") == 2

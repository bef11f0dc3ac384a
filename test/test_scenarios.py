"""Scenario presets: every figure has one, each loads, and bad files fail clearly."""

import math

import pytest

from drill_sim_ros.model.cases import CASES
from drill_sim_ros.scenarios import ScenarioError, list_scenarios, load_scenario

PAPER_FIGURES = ["7a", "7b", "8a", "8b", "8c", "9a", "9b", "9c", "10a", "10b", "10c", "11a",
                 "11b", "11c", "12a", "12b", "12c", "12d", "14a", "14b", "14c", "14d", "15"]


def test_every_paper_figure_has_a_preset():
    figures = sorted(s.figure for s in list_scenarios())
    assert figures == sorted(PAPER_FIGURES)


def test_presets_name_their_case_and_claim():
    for s in list_scenarios():
        assert s.case in CASES
        assert len(s.claim) > 20
        assert s.duration > 0


def test_pi_expressions_and_case_defaults_are_applied():
    s = load_scenario("fig12a")
    assert s.params.theta == pytest.approx(5 * math.pi / 3)
    assert s.params.gravity and s.params.lateral and not s.params.lumped
    s = load_scenario("fig7b")
    assert s.params.lumped and s.params.bit_law == "switch_friction"
    assert s.params.mu_sd == 0.7


def write(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return str(path)


def test_unknown_top_level_key_is_named(tmp_path):
    path = write(tmp_path, "case: III\nclaim: something long enough\nduration: 5\nspeed: 3\n")
    with pytest.raises(ScenarioError, match="speed"):
        load_scenario(path)


def test_unknown_parameter_is_named(tmp_path):
    path = write(tmp_path, "case: III\nclaim: x\nduration: 5\noverrides:\n  mu_x: 0.3\n")
    with pytest.raises(ScenarioError, match="mu_x"):
        load_scenario(path)


@pytest.mark.parametrize("value, needle", [("-0.3", "mu_r"), (".nan", "mu_r"),
                                           ('"abc"', "finite number|could not convert"),
                                           ("true", "mu_r")])
def test_bad_parameter_values_are_refused(tmp_path, value, needle):
    path = write(tmp_path, f"case: III\nclaim: x\nduration: 5\noverrides:\n  mu_r: {value}\n")
    with pytest.raises(ScenarioError, match=needle):
        load_scenario(path)


@pytest.mark.parametrize("text, needle", [
    ("case: V\nclaim: x\nduration: 5\n", "unknown case"),
    ("case: III\nclaim: x\nduration: -1\n", "duration"),
    ("case: III\nduration: 5\n", "missing"),
    ("- just\n- a list\n", "mapping"),
    ("case: [unclosed\n", "cannot read"),
])
def test_malformed_files_give_clear_errors(tmp_path, text, needle):
    with pytest.raises(ScenarioError, match=needle):
        load_scenario(write(tmp_path, text))


def test_unknown_scenario_name_lists_the_known_ones():
    with pytest.raises(ScenarioError, match="fig12a"):
        load_scenario("fig99")

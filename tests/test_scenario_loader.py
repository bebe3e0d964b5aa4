"""Scenario files: every packaged one loads, overrides apply, and bad input fails naming file, line and key."""

import pytest

from motesim.scenarios import DEFAULTS, ScenarioError, load, packaged

EXPECTED = {"fire-building", "rect-grid", "rect-disturbed", "corridors-grid", "corridors-disturbed",
            "narrow-corridor", "broad-corridor", "stray", "fire-escape"}


def test_every_packaged_scenario_loads_with_all_keys():
    """The scenarios of the issue (and fire-escape) are shipped and load with every default key filled in."""
    assert EXPECTED <= set(packaged())
    for name in EXPECTED:
        scenario = load(name)
        assert scenario.name == name
        assert set(scenario.data) == set(DEFAULTS)
        assert scenario["scenario.description"]


def test_overrides_apply_with_types():
    """--set values are parsed as TOML values and checked against the parameter's type."""
    scenario = load("fire-building", ["robot.step=15", "radio.k=1.3", "robot.firmware=reference",
                                      "world.fires.0.peak=600"])
    assert scenario["robot.step"] == 15.0 and isinstance(scenario["robot.step"], float)
    assert scenario["radio.k"] == 1.3
    assert scenario["world.fires.0.peak"] == 600.0
    assert scenario.overrides[0] == "robot.step=15"


@pytest.mark.parametrize("override, message", [
    ("robot.stepp=3", "unknown key 'robot.stepp'"),
    ("robot.step=fast", "robot.step must be a number"),
    ("robot.step=-1", "robot.step must be positive"),
    ("radio.k", "expected KEY=VALUE"),
    ("robot.gradient=3", "robot.gradient must be one of 1, 2"),
    ("world.fires.5.x=1", "has 1 item"),
])
def test_bad_overrides_say_what_is_wrong(override, message):
    """Each bad --set raises ScenarioError with a message naming the key and the problem."""
    with pytest.raises(ScenarioError, match=message.replace(".", r"\.").replace("(", r"\(")):
        load("fire-building", [override])


def test_unknown_scenario_lists_the_known_ones():
    """An unknown scenario name is refused with the list of packaged scenarios."""
    with pytest.raises(ScenarioError, match="unknown scenario 'nope'.*fire-building"):
        load("nope")


def test_file_errors_carry_line_and_column(tmp_path):
    """TOML syntax errors, unknown keys (with the closest known one) and bad values all give file:line:col."""
    bad = tmp_path / "bad.toml"
    bad.write_text('[robot]\nstep = 10\nspeed = = 2\n')
    with pytest.raises(ScenarioError, match=r"bad\.toml:3:\d+: TOML syntax error"):
        load(bad)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text('[robot]\nstep = 10\n\n[radio]\nkay = 1.3\n')
    with pytest.raises(ScenarioError, match=r"unknown\.toml:5:1: unknown key 'radio\.kay' \(did you mean 'radio\.k'\?\)"):
        load(unknown)
    typed = tmp_path / "typed.toml"
    typed.write_text('[robot]\nalert = "hot"\n')
    with pytest.raises(ScenarioError, match=r"typed\.toml:2:1: robot\.alert must be a number"):
        load(typed)

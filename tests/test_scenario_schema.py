"""The scenario schema table drives the loader, --set and the committed parameter reference."""

from pathlib import Path

import pytest

from motesim.scenarios import DEFAULTS, ITEM_DEFAULTS, ScenarioError, from_dict, load
from motesim.scenarios.__main__ import replace_reference
from motesim.scenarios.schema import PARAMS, item_of

DOC = Path(__file__).resolve().parent.parent / "docs" / "scenarios.md"


def test_committed_parameter_reference_is_current():
    """docs/scenarios.md's parameter table is what `python -m motesim.scenarios --doc` generates from the schema."""
    text = DOC.read_text()
    assert replace_reference(text) == text, "run: python -m motesim.scenarios --write docs/scenarios.md"


def test_defaults_are_the_tables_rows():
    """Every schema row is a key of the defaults (or of a list item's), nothing else is, and an empty scenario
    loads with each row's default."""
    keys = {f"{s}.{k}" for s, table in DEFAULTS.items() for k in table}
    keys |= {f"{parent}.{k}" for parent, table in ITEM_DEFAULTS.items() for k in table}
    assert keys == {p.key for p in PARAMS}
    scenario = from_dict({})
    for p in PARAMS:
        if item_of(p.key) is None and p.key != "scenario.name":
            assert scenario[p.key] == p.default, p.key


def test_set_checks_list_item_fields_against_the_table():
    """A list item's field set by --set is checked against its row's choices, and a typo gets a suggestion."""
    with pytest.raises(ScenarioError, match=r"--set world\.obstacles\.0\.shape: .*one of rect, circle, "
                                            r"polygon, got 'hexagon'"):
        load("corridors-grid", ["world.obstacles.0.shape=hexagon"])
    with pytest.raises(ScenarioError, match=r"unknown key 'robot\.stepp' \(did you mean 'robot\.step'\?\)"):
        load("fire-building", ["robot.stepp=3"])


def test_the_doc_writer_refuses_a_missing_or_unmarked_file(tmp_path, capsys) -> None:
    """`python -m motesim.scenarios --write FILE` names a missing file or one without the reference's markers and
    exits 2, instead of a traceback, and leaves the unmarked file as it was."""
    import pytest

    from motesim.scenarios.__main__ import main
    with pytest.raises(SystemExit) as missing:
        main(["--write", str(tmp_path / "absent.md")])
    assert missing.value.code == 2 and "absent.md: cannot read it" in capsys.readouterr().err
    plain = tmp_path / "plain.md"
    plain.write_text("no markers here\n")
    with pytest.raises(SystemExit) as unmarked:
        main(["--write", str(plain)])
    assert unmarked.value.code == 2 and "no generated reference" in capsys.readouterr().err
    assert plain.read_text() == "no markers here\n"

"""Error quality: one root cause gives one error (no cascades), errors name the field or variable, say "integer",
and are listed in file order."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from motesim.lang import RuleErrors, RuleNameError, RuleSyntaxError, RuleTypeError, check_file, load_program

FLOOD = """message hopcount <integer hopcount> as AM type 0x21.
integer hopcount := INFINITY.
parameter window := 128 ms.
defrule Initiate : become an event owner => send -1 hopcount to myself.
defrule Push : receive a hopcount at least two hops smaller than mine =>
    update my hopcount as the received hopcount plus one; activate rule Propagate.
defrule Propagate : choose a backoff (jitter up to window); send my hopcount to vicinity;
    resend my hopcount to vicinity.
"""


def problems(tmp_path: Path, text: str, name: str = "t.rules") -> list:
    path = tmp_path / name
    path.write_text(text)
    return check_file(path)


@pytest.mark.parametrize("broken, replacement", [
    ("message hopcount", "messge hopcount"),                       # misspelt keyword
    ("<integer hopcount>", "<intger hopcount>"),                   # misspelt field type
    ("as AM type 0x21.", "as AM typ 0x21."),                       # misspelt words later in the declaration
    ("integer hopcount := INFINITY.", "integer hopcount = INFINITY."),  # '=' for ':='
    ("parameter window := 128 ms.", "parameter window := 128 ms"),  # missing '.'
    ("defrule Propagate : choose", "defrule Propagate : chose"),  # a rule that activate names
])
def test_one_mistake_in_a_definition_is_one_error(tmp_path, broken, replacement):
    """A syntax error in a definition is the only error: the uses of what it defines are not reported again."""
    assert broken in FLOOD
    errors = problems(tmp_path, FLOOD.replace(broken, replacement))
    assert len(errors) == 1, "\n".join(e.format() for e in errors)
    assert isinstance(errors[0], RuleSyntaxError)


def test_a_missing_dot_that_swallows_the_next_definition_is_one_error(tmp_path):
    """A missing '.' before an indented definition reports the '.', not the swallowed rule as unknown."""
    text = FLOOD.replace("activate rule Propagate.\ndefrule Propagate", "activate rule Propagate\n  defrule Propagate")
    [error] = problems(tmp_path, text)
    assert error.hint == "'.' missing at the end of the definition"


def test_an_undefined_name_is_reported_once_with_its_other_uses(tmp_path):
    """An undefined name used on three lines is one error at its first use, listing the other lines."""
    text = FLOOD + "defrule A : boot => hopcont := 1.\ndefrule B : become an event owner ^ hopcont > 2 => do nothing.\n" \
                   "defrule C : my hopcount is updated => hopcont := 3.\n"
    [error] = problems(tmp_path, text)
    assert isinstance(error, RuleNameError) and error.span.line == 9 and error.uses == [10, 11]
    assert "(also used on lines 10, 11)" in error.format()


def test_an_unknown_message_in_a_trigger_does_not_cascade_into_its_fields(tmp_path):
    """A receive of an undeclared message is one error: its bound names and 'the received' field are not."""
    text = FLOOD + "defrule X : receive a hopcont <h> => hopcount := h + the received hopcount.\n"
    [error] = problems(tmp_path, text)
    assert error.message == "unknown message type hopcont" and error.hint == "did you mean hopcount?"


def test_a_broken_imported_file_does_not_cascade_into_the_importer(tmp_path):
    """A typo in an imported file's message is reported there, once; the importer's uses stay quiet."""
    (tmp_path / "base.rules").write_text(FLOOD.replace("<integer hopcount>", "<intger hopcount>"))
    text = 'import state hopcount from "base.rules".\nimport rule Propagate from "base.rules".\n' \
           "defrule Pull : receive a hopcount at least two hops larger than mine => activate rule Propagate.\n"
    [error] = problems(tmp_path, text)
    assert error.span.file.endswith("base.rules") and isinstance(error, RuleSyntaxError)


@pytest.mark.parametrize("line, words", [
    ("integer x := 1.\ndefrule A : boot => x := 1.5.", "cannot assign a double to an integer (state variable x)"),
    ("bool flag := 1.", "cannot assign an integer to a bool (state variable flag)"),
    ("struct force <double dx, bool on>.\ndefrule A : boot => force.on := 2.",
     "cannot assign an integer to a bool (field on of force)"),
    ("defrule A : boot => send 2.5 hopcount to vicinity.",
     "cannot assign a double to an integer (field hopcount of message hopcount)"),
    ("defrule A : boot => let t := 1; t := TRUE.", "cannot assign a bool to an integer (local t)"),
])
def test_type_errors_name_the_variable_or_field(tmp_path, line, words):
    """A type error says which variable, field or local it is about."""
    [error] = problems(tmp_path, FLOOD + line + "\n")
    assert isinstance(error, RuleTypeError) and error.message == words


def test_messages_say_integer_never_int(tmp_path):
    """Type errors over integer and long values call them integers (or long), never 'int'."""
    text = FLOOD + ("long big := 5.\nmessage wide <long w from 0.5 to 2> as AM type 0x22.\n"
                    "defrule A : boot => big := 1.5; hopcount := TRUE; hopcount := big + 0.5.\n"
                    "defrule B : my hopcount is updated => send 2.5 wide to vicinity.\n")
    errors = problems(tmp_path, text)
    assert len(errors) == 5
    for error in errors:
        assert not re.search(r"\bint\b|\ban long\b|\ban bool\b", error.format()), error.format()


def test_all_problems_are_listed_in_file_order(tmp_path):
    """Syntax, name and type errors of one file come together, sorted by line and column."""
    text = FLOOD + ("defrule A : boot => nothere := 1.\n"
                    "defrule B : boot ^ hopcount = 1 => hopcount := 1.5.\n"
                    "defrule C : recieve a hopcount => do nothing.\n"
                    "defrule D : become an event owner ^ TRUE => activate rule Nowhere.\n")
    errors = problems(tmp_path, text)
    assert [e.span.line for e in errors] == [9, 10, 11, 12]
    with pytest.raises(RuleErrors) as info:
        load_program(tmp_path / "t.rules")
    assert [e.span.line for e in info.value.errors] == [9, 10, 11, 12]


def test_parameter_and_sensor_period_problems_come_with_the_others(tmp_path):
    """A bad send_queue, no_route_retry or sensor period is listed beside the file's other problems, in line order,
    and a period naming an undefined parameter is reported once (as the name)."""
    text = ("parameter send_queue := 0.\n"
            "parameter no_route_retry := -5.\n"
            "sensor s read every 0 ms.\n"
            "sensor u read every nowhere.\n"
            "integer x := 1.\n"
            "defrule A : boot => y := 3.\n")
    errors = problems(tmp_path, text)
    assert [e.span.line for e in errors] == [1, 2, 3, 4, 6]
    assert "undefined name nowhere" in errors[3].format()


def test_a_table_keyed_by_a_missing_field_is_one_error_not_a_crash(tmp_path):
    """A table keyed by a name that is not one of its fields is reported at the table; rules using its key are
    checked without failing (found by mutation fuzzing of collection.rules)."""
    text = ("table seen of struct <uint16 origin, uint8 seqno> keyed by origit holding at most 10.\n"
            "integer n := 0.\ndefrule A : boot => if 3 is in seen then n := the seqno of entry 3 in seen.\n")
    errors = problems(tmp_path, text)
    assert len(errors) == 1 and "origit" in errors[0].message


def test_a_misspelt_local_type_is_named_with_the_types(tmp_path):
    """`let uint9 q := 1` is one syntax error whose hint says uint9 is no type, lists the types and suggests uint8."""
    errors = problems(tmp_path, "integer x := 0.\ndefrule A : boot =>\n    let uint9 q := 1;\n    x := q.\n")
    assert len(errors) == 1 and errors[0].span.line == 3
    text = errors[0].format()
    assert "uint9 is not a type" in text and "uint32" in text and "did you mean uint8?" in text

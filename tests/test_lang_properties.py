"""Property tests: generated programs round-trip through the printer, and any input parses or raises a RuleError."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motesim.lang import RuleError, parse_text
from motesim.lang import ast as A
from motesim.lang.printer import print_file

NAMES = st.sampled_from(["alpha", "beta", "gamma", "x1", "hopcount", "count_2", "nbr", "aoa", "force", "guides"])
RULE_NAMES = st.sampled_from(["Push", "Pull", "Ignore", "StartMission", "MoveAStep", "R2"])
UNITS = st.sampled_from([None, None, "ms", "s", "ft"])
TEXT = st.text(alphabet="abcdefgh xyz:=_-0123456789", max_size=12)

numbers = st.builds(A.Num, st.one_of(st.integers(0, 40000), st.integers(-50, 50).map(lambda i: i / 4)), UNITS)
atoms = st.one_of(
    numbers,
    st.builds(A.Bool, st.booleans()),
    st.builds(A.Infinity),
    st.builds(A.Name, NAMES),
    st.builds(A.Dotted, NAMES, st.tuples(NAMES)),
    st.builds(A.Mine),
    st.builds(A.Received, NAMES),
    st.builds(A.MyId),
    st.builds(A.Reading, NAMES),
)


def _unary(op: str, operand: A.Expr) -> A.Expr:
    if op == "-" and isinstance(operand, A.Num) and operand.value >= 0:
        return A.Unary(op, A.Name("alpha"))  # '-3' reads back as the number -3
    return A.Unary(op, operand)


def _extend(children: st.SearchStrategy) -> st.SearchStrategy:
    return st.one_of(
        st.builds(_unary, st.sampled_from(["-", "not", "half", "jitter"]), children),
        st.builds(A.Binary, st.sampled_from(["+", "-", "*", "/", "%", "min", "max", "=", "!=", "<", "<=", ">", ">=", "and", "or"]),
                  children, children),
        st.builds(A.Norm, children),
        st.builds(A.Sensed, NAMES, st.sampled_from(["above", "below"]), children),
        st.builds(A.Sensed, st.just("impassable"), st.just("nonzero"), st.none()),
        st.builds(A.Tuple, st.lists(children, min_size=1, max_size=3).map(tuple)),
    )


exprs = st.recursive(atoms, _extend, max_leaves=8)
tuples = st.builds(A.Tuple, st.lists(exprs, min_size=1, max_size=3).map(tuple))
triggers = st.one_of(
    st.builds(A.BootTrigger),
    st.builds(A.OwnerTrigger),
    st.builds(A.ReceiveTrigger, NAMES, st.lists(NAMES, max_size=3).map(tuple), st.none() | NAMES, st.none() | NAMES),
    st.builds(A.UpdatedTrigger, NAMES, st.none() | exprs),
)
simple_actions = st.one_of(
    st.builds(A.Nothing),
    st.builds(A.Assign, st.one_of(NAMES.map(lambda n: (n,)), st.tuples(NAMES, NAMES)), exprs),
    st.builds(A.Send, NAMES, st.none() | exprs | tuples, st.sampled_from(["vicinity", "myself"]) | exprs,
              st.booleans()).map(lambda s: s if s.value is None else A.Send(s.message, s.value, s.dest, False)),
    st.builds(A.Let, NAMES, exprs),
    st.builds(A.Activate, RULE_NAMES),
    st.builds(A.Wait, st.sampled_from(["backoff", "wait", "still", "converge"]), exprs),
    st.builds(A.Gradient, NAMES, NAMES, st.sampled_from([1, 2]) | NAMES),
    st.builds(A.EscapeVector, NAMES),
    st.builds(A.MoveStep, NAMES),
    st.builds(A.StopMotor),
    st.builds(A.ClearList, NAMES),
    st.builds(A.Append, tuples, NAMES),
    st.builds(A.SetLeds, exprs),
    st.builds(A.ToggleLed, st.integers(0, 2)),
    st.builds(A.Dbg, TEXT, TEXT, st.lists(exprs, max_size=2).map(tuple)),
)
actions = st.recursive(simple_actions, lambda inner: st.one_of(
    st.builds(A.If, exprs, inner),
    st.builds(A.If, exprs, inner, otherwise=inner),
    st.builds(A.Block, st.lists(inner, min_size=2, max_size=3).map(tuple)),
), max_leaves=4)
fields = st.lists(st.builds(A.FieldDef, st.sampled_from(["integer", "long", "double", "bool"]), NAMES),
                  min_size=1, max_size=3).map(tuple)
params = st.one_of(numbers, st.builds(A.Bool, st.booleans()), st.builds(A.Infinity))
items = st.one_of(
    st.builds(A.StateDef, st.builds(A.TypeRef, st.sampled_from(["integer", "long", "double", "bool"])), NAMES, exprs),
    st.builds(A.StateDef, st.builds(A.TypeRef, st.sampled_from(["struct", "list"]), fields), NAMES),
    st.builds(A.ParamDef, NAMES, params),
    st.builds(A.MessageDef, NAMES, fields, st.integers(0, 255)),
    st.builds(A.SensorDef, NAMES, st.none() | exprs),
    st.builds(A.Import, st.sampled_from(["state", "rule"]), st.lists(NAMES, min_size=1, max_size=3).map(tuple),
              st.sampled_from(["wavefront.rules", "other.rules"])),
    st.builds(A.LedsDisplay, NAMES),
    st.builds(A.Rule, RULE_NAMES,
              st.none() | st.lists(st.one_of(triggers, exprs), min_size=1, max_size=3).map(tuple),
              st.lists(actions, min_size=1, max_size=4).map(tuple)),
)
files = st.builds(A.RuleFile, st.just("gen.rules"), st.lists(items, max_size=6).map(tuple))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(files)
def test_print_then_parse_gives_the_same_tree(tree):
    """Printing a tree and parsing the text again gives an equal tree."""
    text = print_file(tree)
    assert parse_text(text, "printed.rules") == tree, text


TOKENS = st.sampled_from(["defrule", "X", ":", "=>", ".", ";", "^", "receive", "a", "hopcount", "h", "at", "least",
                          "two", "hops", "smaller", "than", "mine", "send", "my", "to", "vicinity", "(", ")", "|",
                          "<", ">", ",", ":=", "integer", "INFINITY", "1", "-", "+", "#", "\n", '"', "import",
                          "state", "from", "activate", "rule", "do", "nothing", "$", "0x1F", "2.5", "ms"])


@settings(max_examples=300, deadline=None)
@given(st.lists(TOKENS, max_size=25).map(" ".join))
def test_any_token_soup_parses_or_raises_rule_error(text):
    """Every input either parses or raises a RuleError (never another exception)."""
    try:
        parse_text(text, "soup.rules")
    except RuleError as error:
        assert error.format()


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=80))
def test_any_text_parses_or_raises_rule_error(text):
    """Arbitrary unicode text either parses or raises a RuleError."""
    try:
        parse_text(text, "text.rules")
    except RuleError:
        pass

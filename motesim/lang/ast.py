"""The syntax tree of rule files: frozen dataclasses, each carrying the :class:`Span` it came from.

Spans do not take part in equality (``compare=False``), so two trees parsed from differently formatted texts of the
same program compare equal: the printer round trip (:mod:`motesim.lang.printer`) relies on it. Readable phrases of
the surface language are desugared here into a small core (see docs/rule-language.md), e.g. ``update my hopcount as
E`` is an :class:`Assign` and ``h is at least two hops smaller than mine`` is ``h <= mine - 2``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Union


INFINITY = 0x7FFF
"""The value of ``INFINITY``: the largest integer (int16) hop count, as TinyOS code writes 0x7FFF."""


@dataclass(frozen=True, slots=True)
class Span:
    """Where a node starts (1-based line and column) in which file."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NOWHERE = Span("<generated>", 1, 1)


def _span() -> Span:
    return field(default=NOWHERE, compare=False, repr=False)


# -- expressions -------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Num:
    value: int | float
    unit: str | None = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Bool:
    value: bool
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Infinity:
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Name:
    name: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Dotted:
    """``force.dx``: a field of a struct variable."""

    base: str
    fields: tuple[str, ...]
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Mine:
    """``mine``: in a receive rule, my state variable named like the message's first field."""

    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Received:
    """``the received hopcount``: a field of the message that triggered the rule."""

    field: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class MyId:
    """``my id``: the mote's own id (TOS_NODE_ID)."""

    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Reading:
    """``the temperature reading``: the latest completed reading of a declared sensor (0 before the first)."""

    sensor: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Index:
    """``a[i]`` (an element of a fixed-length array: a state variable, or a received field bound to a name) or
    ``a[i].q`` (``field``: a field of a struct element); an index outside 0..N-1 is a run-time error."""

    base: str
    index: "Expr"
    field: str | None = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Now:
    """``the time`` (or ``now``): the mote's clock, TinyOS's ``Timer.getNow()``, in binary milliseconds since the
    simulation started (an integer, comparable with durations such as ``5 s``)."""

    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Convert:
    """``uint8(E)``: E stored into a value of that type (integers wrap, as into a state variable of the type); the
    explicit conversion that silences the checker's warning about a narrowing store."""

    type: str
    operand: "Expr"
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Unary:
    op: str  # "-", "not", "half", "jitter"
    operand: "Expr"
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Binary:
    op: str  # + - * / % min max = != < <= > >= and or
    left: "Expr"
    right: "Expr"
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Norm:
    """``|e|``: absolute value of a number, length of a vector."""

    operand: "Expr"
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Sensed:
    """``sensed temperature is above E`` (op above/below) or ``my vicinity is not suitable for passage``
    (sensor ``impassable``, op ``nonzero``): a predicate on the latest reading of a declared sensor."""

    sensor: str
    op: str
    value: "Expr | None" = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Tuple:
    items: tuple["Expr", ...]
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class StatusCode:
    """``EBUSY``: a TinyOS ``error_t`` code (SUCCESS 0, FAIL 1, ESIZE 2, ECANCEL 3, EOFF 4, EBUSY 5, EINVAL 6,
    ENOMEM 10, ENOACK 11), an integer, compared with the status a send outcome or ``the store status`` gives."""

    name: str
    span: Span = _span()


# -- tables (expressions) ----------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class TableEntry:
    """An entry of a table, as a value: ``the entry K in T`` (by key; the zero entry when K is missing) or ``the
    entry with the least F in T`` (``order`` least/greatest, ``by`` the field; the zero entry when T is empty)."""

    table: str
    key: "Expr | None" = None
    order: str | None = None
    by: str | None = None
    span: Span = _span()
    at: Span = _span()
    """Where the table's name is written (the checker's caret for an undefined table)."""


@dataclass(frozen=True, slots=True)
class Field:
    """``the etx of entry K in T``: one field of an entry value."""

    of: TableEntry
    field: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class TableSize:
    """``the size of T``: the number of entries in table T."""

    table: str
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class Member:
    """``K is in T``: whether table T holds an entry with key K."""

    key: "Expr"
    table: str
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class TableIs:
    """``T is full`` / ``T is empty`` (``what``)."""

    table: "Expr"
    what: str
    span: Span = _span()


# -- timers (expression) -----------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class TimerRunning:
    """``timer T is running``: Timer.isRunning() of the named timer."""

    timer: str
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class SendStatus:
    """``the send status``: what this firing's latest send action got (SUCCESS: accepted, or waiting in the send
    queue; EBUSY: the queue was full; EINVAL, EOFF, ESIZE, FAIL: refused by the AM layer); SUCCESS before any."""

    span: Span = _span()


@dataclass(frozen=True, slots=True)
class StoreStatus:
    """``the store status``: what this firing's latest ``store`` got (SUCCESS: stored; ENOMEM: the table was full,
    the key new and no eviction asked for, so nothing was stored); SUCCESS before any."""

    span: Span = _span()


Expr = Union[Num, Bool, Infinity, Name, Dotted, Mine, Received, MyId, Reading, Unary, Binary, Norm, Sensed, Tuple,
             StatusCode, SendStatus, StoreStatus, TableEntry, Field, TableSize, Member, TableIs, TimerRunning, Now,
             Convert, Index]


# -- triggers ----------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class BootTrigger:
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class OwnerTrigger:
    span: Span = _span()
    ceased: bool = False
    """``cease to be an event owner`` (the external event ``unowned``) rather than ``become an event owner``."""


@dataclass(frozen=True, slots=True)
class ReceiveTrigger:
    message: str
    binders: tuple[str, ...] = ()
    sender: str | None = None
    angle: str | None = None
    span: Span = _span()
    snoop: bool = False
    """``snoop a report ...``: a frame of this type addressed to another mote, overheard (TinyOS's Snoop)."""


@dataclass(frozen=True, slots=True)
class SentTrigger:
    """``the send of a report <o, s> to the neighbor p fails with status st after n attempts``: the final outcome
    of a send of message type ``message`` (outcome ``fails``, ``succeeds`` or ``acknowledged``), or ``... is not
    acknowledged``: one attempt of it that got no ack (outcome ``not acknowledged``, after every such attempt)."""

    message: str
    outcome: str
    binders: tuple[str, ...] = ()
    dest: str | None = None
    status: str | None = None
    attempts: str | None = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class UpdatedTrigger:
    variable: str
    to: "Expr | None" = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class TimerTrigger:
    """``timer T fires``: the named timer's Timer.fired()."""

    timer: str
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class SensorEdge:
    """``when sensed T rises above E`` (op ``rises``) / ``falls below E`` (``falls``): an event, the reading of
    sensor T crossing E (the previous reading at or below E and this one above it, or the reverse). Not a guard:
    it takes no other event, so it shields no rule after it."""

    sensor: str
    op: str
    value: "Expr"
    span: Span = _span()


Trigger = Union[BootTrigger, OwnerTrigger, ReceiveTrigger, UpdatedTrigger, SentTrigger, TimerTrigger, SensorEdge]
TRIGGERS = (BootTrigger, OwnerTrigger, ReceiveTrigger, UpdatedTrigger, SentTrigger, TimerTrigger, SensorEdge)
"""The condition terms that name an event (every other term is a test); a rule has at most one."""
Term = Union[Trigger, Expr]


# -- actions -----------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Nothing:
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Assign:
    """``x := E``, ``s.f := E``; with ``index``, ``a[i] := E`` (target ``(a,)``) or ``a[i].q := E`` (``(a, q)``)."""

    target: tuple[str, ...]
    value: Expr
    span: Span = _span()
    index: "Expr | None" = None


@dataclass(frozen=True, slots=True)
class Let:
    """``let t := E``: a local variable of the rule, from here to the end of its body (one per firing);
    ``let uint8 t := E`` states its type (``type``), so every store into it converts (integers wrap) as a state
    variable's does."""

    name: str
    value: Expr
    span: Span = _span()
    type: str | None = None


@dataclass(frozen=True, slots=True)
class Send:
    """Send message ``message``; ``value`` None means my state values of its fields (``send my hopcount``)."""

    message: str
    value: "Expr | None"
    dest: "str | Expr"  # "vicinity", "myself" or an expression giving a mote id
    resend: bool = False
    span: Span = _span()
    queued: bool = False
    """``queue ...``: the message joins the mote's send queue and the rule goes on at once (``send`` waits while
    this message type's sender is busy, and a restart of the rule withdraws a message still waiting)."""
    ack: bool = False
    """``with acknowledgement``: request a link-layer ack (PacketAcknowledgements); no ack is a failed attempt."""
    retries: "int | str" = 0
    """``retrying up to N times``: further attempts after a failed one (a number, or a parameter's name)."""
    delay: "Expr | None" = None
    """``retrying up to N times after D``: each retry waits D ms after the failed attempt (evaluated then, so
    ``32 ms + jitter up to 32 ms`` draws anew); None: at once."""
    late: bool = False
    """``to the neighbor named by E``: ``dest`` is evaluated each time the message is handed to the radio (when
    it reaches the head of its queue, and before each retry), not when the send is made."""
    computed: tuple[str, ...] = ()
    """``with etx computed at send``: these fields are evaluated each time the message is handed to the radio (as
    CTP's sendTask writes the path ETX into the header of every transmission), not when the send is made."""


@dataclass(frozen=True, slots=True)
class Activate:
    """``activate rule X`` / ``activate rule X(a, b)``: the arguments bind the rule's parameters, in order."""

    rule: str
    span: Span = _span()
    args: tuple["Expr", ...] = ()


@dataclass(frozen=True, slots=True)
class Wait:
    kind: str  # backoff, wait, still, converge
    duration: Expr
    span: Span = _span()
    limit: Expr | None = None
    """converge only: the longest the wait lasts however busy the air stays (``quiet for D, at most L``)."""


@dataclass(frozen=True, slots=True)
class Gradient:
    target: str
    guides: str
    equation: int | str  # 1, 2, or the name of a parameter holding 1 or 2
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class EscapeVector:
    target: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class MoveStep:
    force: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class StopMotor:
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class ClearList:
    """``clear the guides list`` / ``clear the neighbors table`` (``kind``)."""

    name: str
    span: Span = _span()
    kind: str = "list"
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class Append:
    item: Tuple
    name: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class If:
    """``if C then A`` or ``if C then A else B``; a branch of several actions is a :class:`Block`."""

    condition: Expr
    then: "Action"
    span: Span = _span()
    otherwise: "Action | None" = None


@dataclass(frozen=True, slots=True)
class Block:
    """``(A; B; ...)``: actions run in order, as one branch of an ``if``."""

    actions: tuple["Action", ...]
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class SetLeds:
    value: Expr
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class ToggleLed:
    led: int
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Dbg:
    channel: str
    text: str
    args: tuple[Expr, ...] = ()
    span: Span = _span()


# -- tables (actions) ---------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Store:
    """``store <a, b, c> in T`` (insert, or replace the entry with the same key); ``evict`` (order, field): when T
    is full and the key is new, the entry with the least/greatest field goes first. Without it a full table keeps
    its entries and the new one is not stored."""

    item: "Expr"
    table: str
    evict: tuple[str, str] | None = None
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class Remove:
    """``remove entry K from T`` (nothing when T has no entry K)."""

    key: "Expr"
    table: str
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class ForEach:
    """``for each n in T do A``: A once per entry of T as it was when the loop began, in table order; ``n`` is a
    local copy of the entry."""

    var: str
    table: str
    body: "Action"
    span: Span = _span()
    at: Span = _span()


# -- timers (actions) ---------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class StartTimer:
    """``start timer T every E`` (periodic) / ``start timer T after E`` (one-shot); starting a running timer
    re-arms it from now, as TinyOS's Timer.startPeriodic/startOneShot do."""

    timer: str
    period: "Expr"
    periodic: bool
    span: Span = _span()
    at: Span = _span()


@dataclass(frozen=True, slots=True)
class StopTimer:
    timer: str
    span: Span = _span()
    at: Span = _span()


Action = Union[Nothing, Assign, Let, Send, Activate, Wait, Gradient, EscapeVector, MoveStep, StopMotor, ClearList, Append,
               If, Block, SetLeds, ToggleLed, Dbg, Store, Remove, ForEach, StartTimer, StopTimer]
WAITING_ACTIONS = (Wait, EscapeVector, MoveStep)
ROBOT_ACTIONS = (MoveStep, StopMotor, Gradient, EscapeVector)
"""The actions only a robot can take: its motor, the gradient and the escape vector."""


# -- definitions -------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class FieldDef:
    type: str  # integer long int8 uint8 int16 uint16 int32 uint32 double bool
    name: str
    span: Span = _span()
    low: int | float | None = None
    """Declared range ``from LOW to HIGH`` (message fields only): a received frame outside it is dropped."""
    high: int | float | None = None
    length: int = 0
    """A fixed-length array of ``length`` elements (``uint16 ids[8]``); 0: a scalar."""
    fields: tuple["FieldDef", ...] = ()
    """The fields of a struct element (``struct <uint16 id, uint8 q> nbrs[8]``; ``type`` is then ``struct``)."""


@dataclass(frozen=True, slots=True)
class TypeRef:
    kind: str  # integer long int8 uint8 int16 uint16 int32 uint32 double bool struct list table
    fields: tuple[FieldDef, ...] = ()
    key: str | None = None
    """A table's key field."""
    capacity: int = 0
    """A table's bound: ``holding at most N``."""


@dataclass(frozen=True, slots=True)
class StateDef:
    type: TypeRef
    name: str
    init: "Expr | None" = None
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class ParamDef:
    name: str
    value: "Num | Bool | Infinity"
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class MessageDef:
    name: str
    fields: tuple[FieldDef, ...]
    am_type: int
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class SensorDef:
    name: str
    period: "Expr | None" = None  # None: read once at boot
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Import:
    kind: str  # state or rule
    names: tuple[str, ...]
    path: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class LedsDisplay:
    variable: str
    span: Span = _span()


@dataclass(frozen=True, slots=True)
class Rule:
    name: str
    condition: "tuple[Term, ...] | None"
    actions: tuple[Action, ...]
    span: Span = _span()
    params: tuple[tuple[str, str | None], ...] = ()
    """``defrule Store(uint16 n, v) : ...``: the parameters (name, stated type or None) that ``activate rule
    Store(a, b)`` binds, in order."""


@dataclass(frozen=True, slots=True)
class TimerDef:
    """``timer beacon.``: a named TimerMilliC the rules start, stop and react to."""

    name: str
    span: Span = _span()


Item = Union[StateDef, ParamDef, MessageDef, SensorDef, Import, LedsDisplay, Rule, TimerDef]


@dataclass(frozen=True, slots=True)
class RuleFile:
    path: str = field(compare=False)
    items: tuple[Item, ...]
    span: Span = _span()
    broken: tuple[str, ...] = field(default=(), compare=False)
    """Names the definitions that failed to parse would have defined: their uses are not reported again."""

    def rules(self) -> list[Rule]:
        return [item for item in self.items if isinstance(item, Rule)]


def walk_actions(actions: Iterable[Action]) -> Iterable[Action]:
    """Every action of a body, nested ones (the branches of ``if``, blocks) right after the action holding them."""
    for a in actions:
        yield a
        match a:
            case If(then=then, otherwise=otherwise):
                yield from walk_actions([then] if otherwise is None else [then, otherwise])
            case Block(actions=inner):
                yield from walk_actions(inner)
            case ForEach(body=body):
                yield from walk_actions([body])


def walk_expr(e: "Expr | TableEntry") -> Iterable["Expr | TableEntry"]:
    """An expression and every expression inside it, outermost first."""
    yield e
    for name in e.__dataclass_fields__:
        value = getattr(e, name)
        for v in value if isinstance(value, tuple) else (value,):
            if hasattr(v, "__dataclass_fields__") and not isinstance(v, Span):
                yield from walk_expr(v)

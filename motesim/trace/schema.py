"""JSON schemas and encoders for bus records, generated from the record dataclasses.

A motesim channel in a trace carries *batches*: one MCAP message holds the ``n`` records of one topic published
during one window of simulated time (a quarter of a second by default), stored column-wise::

    {"n": 5, "at": [[120, 2], [131, 3]],
     "same": {"src": 0, "am_type": 33, "rssi": null},
     "runs": {"time": [[51200000000, 2], [51213000000, 3]], "seq": [[7, 2], [8, 3]]},
     "each": {"mote": [3, 7, 1, 2, 9], "outcome": ["ok", "noise", "ok", "ok", "crc"], "ber": [...], ...}}

Every field of the record type is in exactly one of ``same`` (one value shared by all ``n`` records), ``runs``
(``[value, count]`` pairs whose counts add up to ``n``: the fields a publisher shared by a group of records, such
as one frame's time and sender among all its receptions) or ``each`` (an array of ``n`` values, in publication
order). ``at`` gives the records' positions in the recorder's single sequence of bus records, as ``[first,
count]`` runs: a reader merges the batches of all topics back into publication order with it. A flood's radio
publishes the fate of one frame at every receiver that could hear it in one call, so batching turns a hundred
thousand records into a few dozen messages and keeps tracing cheap; any other topic gets the same treatment
without asking (a lone record is ``{"n": 1, "at": [[i, 1]], "same": {...}, "runs": {}, "each": {}}``).

Types map to JSON as follows: ``int`` -> integer, ``float`` -> number (non-finite values as the strings ``"NaN"``,
``"Infinity"``, ``"-Infinity"``), ``str``, ``bool``, ``bytes`` -> lower-case hex string (``contentEncoding:
base16``), ``X | None`` -> X or null, ``list``/``tuple``/``set`` -> array, ``dict`` -> object, nested dataclasses
-> objects, enums -> their name, numpy scalars and arrays -> numbers and arrays, ``Any`` -> any JSON value.
Objects JSON cannot hold are written as their ``repr`` (memory addresses removed, so traces stay deterministic).
"""

from __future__ import annotations

import dataclasses
import enum
import itertools
import json
import math
import operator
import re
import sys
import types
import typing
from json.encoder import encode_basestring_ascii
from pathlib import PurePath
from typing import Any, Callable, Iterable, Sequence

SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"
LAYOUT_COLUMNS = "columns"
NONFINITE = ("NaN", "Infinity", "-Infinity")
MAX_BATCH = 32768  # records in one batch message: the recorder never writes more, the reader refuses more
MAX_MEMO = 1 << 17  # scalar texts kept per type
_NOTHING = object()
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


# -- JSON values ---------------------------------------------------------------------------------------------
def to_json_value(value: Any) -> Any:
    """``json.JSONEncoder.default``: turn a value JSON cannot hold into one it can (see the module docstring)."""
    if isinstance(value, (bytes, bytearray, memoryview)):
        return bytes(value).hex()
    np = sys.modules.get("numpy")  # no numpy value exists where numpy was never imported (the writer process)
    if np is not None and isinstance(value, np.generic):
        return value.item()
    if np is not None and isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, (set, frozenset)):
        items = [to_json_value(v) if not isinstance(v, (str, int, float, bool, type(None))) else v for v in value]
        try:
            return sorted(items)
        except TypeError:
            return sorted(items, key=repr)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, PurePath):
        return str(value)
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, Sequence) and not isinstance(value, str):
        return list(value)
    return _ADDRESS.sub("", repr(value))


def sanitize(value: Any) -> Any:
    """A copy of ``value`` with non-finite floats replaced by ``"NaN"``/``"Infinity"``/``"-Infinity"`` and
    dictionary keys turned into strings (the slow path, taken only when the fast encoder refuses a value)."""
    if isinstance(value, float):
        if math.isfinite(value):
            return value
        return "NaN" if value != value else ("Infinity" if value > 0 else "-Infinity")
    if isinstance(value, (str, int, bool, type(None))):
        return value
    if isinstance(value, dict):
        return {(k if isinstance(k, str) else json.dumps(sanitize(k), default=to_json_value)): sanitize(v)
                for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [sanitize(v) for v in value]
    return sanitize(to_json_value(value))


_FAST = json.JSONEncoder(separators=(",", ":"), allow_nan=False, default=to_json_value)
# The C encoder made once (json.JSONEncoder.encode makes one per call): same output, less work per message.
# json.encoder.c_make_encoder is CPython's accelerator (None without it), absent from the typing stubs.
_c_make_encoder: Callable[..., Callable[[Any, int], Iterable[str]]] | None = \
    getattr(json.encoder, "c_make_encoder", None)
_C_ENCODE = _c_make_encoder(None, to_json_value, encode_basestring_ascii, None, ":", ",", False,
                            False, False) if _c_make_encoder is not None else None


def _encode(value: Any) -> str:
    if _C_ENCODE is not None:
        return "".join(_C_ENCODE(value, 0))
    return _FAST.encode(value)


def dumps(value: Any) -> bytes:
    """Compact, deterministic JSON bytes for ``value`` (ASCII only; insertion order of dictionaries kept)."""
    return dumps_text(value).encode("ascii")


def dumps_text(value: Any) -> str:
    """:func:`dumps` as text."""
    try:
        return _encode(value)
    except (ValueError, TypeError, RecursionError):
        return _FAST.encode(sanitize(value))


# -- schemas -------------------------------------------------------------------------------------------------
def type_schema(annotation: Any, _seen: frozenset[type] = frozenset()) -> dict[str, Any]:
    """The JSON schema of one annotated field type."""
    if annotation is Any or annotation is object or isinstance(annotation, (str, typing.ForwardRef)):
        return {}
    if annotation is type(None) or annotation is None:
        return {"type": "null"}
    if annotation is bool:
        return {"type": "boolean"}
    if annotation is int:
        return {"type": "integer"}
    if annotation is float:
        return {"anyOf": [{"type": "number"}, {"enum": list(NONFINITE)}]}
    if annotation is str:
        return {"type": "string"}
    if annotation in (bytes, bytearray, memoryview):
        return {"type": "string", "contentEncoding": "base16"}
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        options = [type_schema(a, _seen) for a in args]
        if any(o == {} for o in options):
            return {}
        return {"anyOf": options}
    if origin is typing.Literal:
        return {"enum": [to_json_value(a) if isinstance(a, enum.Enum) else a for a in args]}
    if origin in (list, set, frozenset, Sequence, Iterable) or annotation in (list, set, frozenset):
        return {"type": "array", "items": type_schema(args[0], _seen) if args else {}}
    if origin is tuple or annotation is tuple:
        if not args or (len(args) == 2 and args[1] is Ellipsis):
            return {"type": "array", "items": type_schema(args[0], _seen) if args else {}}
        return {"type": "array", "prefixItems": [type_schema(a, _seen) for a in args],
                "minItems": len(args), "maxItems": len(args)}
    if origin is dict or annotation is dict or origin is typing.Mapping:
        value = type_schema(args[1], _seen) if len(args) == 2 else {}
        return {"type": "object", "additionalProperties": value}
    if isinstance(annotation, type):
        if issubclass(annotation, enum.Enum):
            return {"enum": [m.name for m in annotation]}
        if issubclass(annotation, bool):
            return {"type": "boolean"}
        if issubclass(annotation, int):
            return {"type": "integer"}
        if issubclass(annotation, float):
            return type_schema(float)
        if issubclass(annotation, str):
            return {"type": "string"}
        np = sys.modules.get("numpy")
        if np is not None and annotation is np.ndarray:
            return {"type": "array"}
        if dataclasses.is_dataclass(annotation) and annotation not in _seen:
            return object_schema(annotation, _seen | {annotation})
    return {}


def field_types(record_type: type) -> list[tuple[str, Any]]:
    """(name, annotation) of every field of a record type: a dataclass, a NamedTuple, or (fallback) one ``value``."""
    if dataclasses.is_dataclass(record_type):
        try:
            hints = typing.get_type_hints(record_type)
        except Exception:  # unresolvable annotations: fields stay untyped
            hints = {}
        return [(f.name, hints.get(f.name, Any)) for f in dataclasses.fields(record_type)]
    fields = getattr(record_type, "_fields", None)
    if isinstance(fields, tuple):
        hints = getattr(record_type, "__annotations__", {})
        return [(name, hints.get(name, Any)) for name in fields]
    return [("value", Any)]


def object_schema(record_type: type, _seen: frozenset[type] = frozenset()) -> dict[str, Any]:
    """The JSON schema of one record (an object with every field required)."""
    fields = field_types(record_type)
    return {
        "type": "object",
        "properties": {name: type_schema(ann, _seen | {record_type}) for name, ann in fields},
        "required": [name for name, _ in fields],
    }


def schema_name(record_type: type) -> str:
    """The MCAP schema name of a record type, e.g. ``motesim.events.PacketSent``."""
    return f"{record_type.__module__}.{record_type.__qualname__}"


def batch_schema(record_type: type, topic: str = "", description: str = "") -> dict[str, Any]:
    """The JSON schema of a batch message (see the module docstring). ``each.properties`` lists every field, in
    the record type's order."""
    fields = field_types(record_type)
    doc = (record_type.__doc__ or "").strip() if dataclasses.is_dataclass(record_type) else ""
    if doc.startswith(record_type.__name__ + "("):  # dataclass's generated signature: not a description
        doc = ""
    text = " ".join(p for p in (description, doc) if p)
    seen = frozenset({record_type})
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": schema_name(record_type),
        "description": (f"{topic}: " if topic else "") + (text + " " if text else "")
        + "A batch of n records published during one window of simulated time: each field is in 'same' (one value "
          "shared by every record), in 'runs' ([value, count] pairs adding up to n) or in 'each' (an array of n "
          "values, in publication order); 'at' holds the records' positions in the run's sequence of bus records "
          "as [first, count] pairs.",
        "type": "object",
        "properties": {
            "n": {"type": "integer", "minimum": 1},
            "at": {"type": "array", "items": _pair({"type": "integer", "minimum": 0})},
            "same": {"type": "object", "properties": {name: type_schema(ann, seen) for name, ann in fields},
                     "additionalProperties": False},
            "runs": {"type": "object",
                     "properties": {name: {"type": "array", "items": _pair(type_schema(ann, seen))}
                                    for name, ann in fields},
                     "additionalProperties": False},
            "each": {"type": "object",
                     "properties": {name: {"type": "array", "items": type_schema(ann, seen)} for name, ann in fields},
                     "additionalProperties": False},
        },
        "required": ["n", "at", "same", "runs", "each"],
        "additionalProperties": False,
    }


def _pair(value: dict[str, Any]) -> dict[str, Any]:
    """The schema of a ``[value, count]`` run."""
    return {"type": "array", "prefixItems": [value, {"type": "integer", "minimum": 1}], "minItems": 2, "maxItems": 2}


# -- codecs --------------------------------------------------------------------------------------------------
_CONTAINERS = (list, tuple, dict)


def _identical(a: Any, b: Any) -> bool:
    """Same value, same type, same sign of zero: what a run may merge without changing a decoded record."""
    if type(a) in _CONTAINERS:  # [0, False] == [0, 0]: compare what would be written
        return type(a) is type(b) and dumps_text(a) == dumps_text(b)
    return type(a) is type(b) and a == b and (type(a) is not float or math.copysign(1.0, a) == math.copysign(1.0, b))


def _part_fragment(part: tuple[Any, ...], index: int, name: str,
                   shared: dict[int, tuple[str, bool, Any]]) -> tuple[str, bool, Any]:
    """(JSON of a part's values of field ``name`` without brackets, whether they are all one value, the first)."""
    if part[0] == "r":
        return _fragment([row[index] for row in part[1]])
    _, n, same, each = part
    values = each.get(name)
    if values is None:
        value = same[name]
        return ",".join([dumps_text(value)] * n), True, value
    known = shared.get(id(values))
    if known is None:
        known = shared[id(values)] = _fragment(values)
    return known


def _fragment(values: Sequence[Any]) -> tuple[str, bool, Any]:
    """(JSON of a non-empty column without its brackets, whether all its values are one value, the first).

    A column of plain ints, floats or strings is joined from memoised texts (the same bytes :func:`dumps` gives):
    simulation columns repeat a few values (mote ids, outcomes, link bit-error rates) over and over."""
    first = values[0]
    if type(first) is str:
        try:
            joined = '","'.join(values)  # all strings, or TypeError
        except TypeError:
            joined = None
        if joined is not None:
            distinct = set(values)
            if all(map(_PLAIN.__getitem__, distinct)):  # no value needs escaping: the joined text is the JSON
                return '"' + joined + '"', len(distinct) == 1, first
    types = set(map(type, values))
    if len(types) == 1:
        memo = _MEMOS.get(types.pop())
        if memo is not None:
            return ",".join(map(memo.__getitem__, values)), _uniform(values), first
    return dumps_text(values)[1:-1], _uniform(values), first


class _TextMemo(dict[Any, str]):
    """JSON texts of scalars of one type, made on first use and kept (up to ``MAX_MEMO`` of them) when ``keep``
    says the text is the value's only one (not for zeros, whose sign a float key forgets, nor NaN)."""

    def __init__(self, encode: Callable[[Any], str], keep: Callable[[Any], bool]) -> None:
        super().__init__()
        self._encode = encode
        self._keep = keep

    def __missing__(self, value: Any) -> str:
        text = self._encode(value)
        if len(self) < MAX_MEMO and self._keep(value):
            self[value] = text
        return text


def _float_json(value: float) -> str:
    if math.isfinite(value):
        return repr(value)
    return '"NaN"' if value != value else ('"Infinity"' if value > 0 else '"-Infinity"')


class _PlainMemo(dict[str, bool]):
    """Whether a string is its own JSON text between quotes (nothing to escape), memoised for short strings."""

    def __missing__(self, value: str) -> bool:
        plain = len(encode_basestring_ascii(value)) == len(value) + 2
        if len(self) < MAX_MEMO and len(value) <= 64:
            self[value] = plain
        return plain


_PLAIN = _PlainMemo()
FLOAT_TEXT = _TextMemo(_float_json, lambda v: v != 0.0 and math.isfinite(v))
"""JSON text of a float (``FLOAT_TEXT[0.25] == "0.25"``), memoised: float formatting is costly."""
_MEMOS: dict[type, _TextMemo] = {
    int: _TextMemo(int.__repr__, lambda v: True),
    float: FLOAT_TEXT,
    str: _TextMemo(encode_basestring_ascii, lambda v: len(v) <= 64),
}


def _uniform(column: Sequence[Any]) -> bool:
    """True when every value of a non-empty column is the same value (same type, same sign of zero)."""
    first = column[0]
    if type(first) in _CONTAINERS:
        return all(_identical(first, v) for v in column)
    return column.count(first) == len(column) and (first is None or type(first) is str or len(set(map(type, column))) == 1) \
        and not (first == 0.0 and type(first) is float and len({math.copysign(1.0, v) for v in column}) > 1)


def _runs(parts: Sequence[Any], name: str) -> list[list[Any]]:
    """``[value, count]`` runs of a field every part shares, adjacent equal values merged."""
    pairs: list[list[Any]] = []
    last: list[Any] = [_NOTHING, 0]
    for part in parts:
        value = part[2][name]
        if value is last[0] or _identical(last[0], value):
            last[1] += part[1]
        else:
            last = [value, part[1]]
            pairs.append(last)
    return pairs


def _one_field(name: str) -> Callable[[Any], tuple[Any, ...]]:
    """A record's one field as a 1-tuple (attrgetter of one name gives the bare value)."""
    get = operator.attrgetter(name)
    return lambda record: (get(record),)


class BatchCodec:
    """Encodes records of one type as a column-wise batch, and decodes batches back into rows."""

    def __init__(self, record_type: type) -> None:
        self.record_type = record_type
        fields = field_types(record_type)
        self.names: tuple[str, ...] = tuple(name for name, _ in fields)
        self.bytes_fields = frozenset(name for name, ann in fields if _is_bytes(ann))
        self.float_fields = frozenset(name for name, ann in fields if _is_float(ann))
        if self.names == ("value",) and not _has_value_field(record_type):
            self.row: Callable[[Any], tuple[Any, ...]] = lambda record: (record,)
        else:  # attrgetter gives a tuple for two names or more
            self.row = operator.attrgetter(*self.names) if len(self.names) > 1 else _one_field(self.names[0])

    @classmethod
    def for_rows(cls, names: Sequence[str]) -> "BatchCodec":
        """An encoder for records given as tuples of field values in the order ``names`` (the trace writer's)."""
        codec = cls.__new__(cls)
        codec.record_type = tuple
        codec.names = tuple(names)
        codec.bytes_fields = codec.float_fields = frozenset()
        codec.row = tuple
        return codec

    def encode(self, records: Sequence[Any], at: Sequence[Sequence[int]] | None = None) -> bytes:
        """JSON bytes of a batch of ``records`` (at positions ``0 .. n-1`` unless ``at`` says otherwise)."""
        return self.encode_parts([("r", [self.row(record) for record in records])], len(records), at)

    def encode_parts(self, parts: Sequence[tuple[Any, ...]], n: int, at: Sequence[Sequence[int]] | None = None) -> bytes:
        """JSON bytes of one batch of ``n`` records given as ``parts``, in order: ``("r", rows)`` (tuples of field
        values) or ``("c", n, same, each)`` (a :class:`~motesim.kernel.bus.Columns`' counts and mappings). A field
        that every part of columns shares becomes runs (``same`` when there is one run), never a per-record array."""
        at = [[0, n]] if at is None else at
        if n == 1 and parts[0][0] == "r":
            return dumps({"n": 1, "at": at, "same": dict(zip(self.names, parts[0][1][0])), "runs": {}, "each": {}})
        columnar = all(part[0] == "c" for part in parts)
        same: dict[str, Any] = {}
        runs: dict[str, Any] = {}
        each: list[str] = []
        shared: dict[int, tuple[str, bool, Any]] = {}  # fragments of the column lists parts share, by list
        for index, name in enumerate(self.names):
            if columnar and all(name in part[2] for part in parts):
                pairs = _runs(parts, name)
                if len(pairs) == 1:
                    same[name] = pairs[0][0]
                else:
                    runs[name] = pairs
                continue
            fragments = [_part_fragment(part, index, name, shared) for part in parts]
            first = fragments[0][2]
            if all(f[1] and _identical(f[2], first) for f in fragments):
                same[name] = first
            else:
                each.append(f'"{name}":[' + ",".join(f[0] for f in fragments) + "]")
        head = dumps_text({"n": n, "at": at, "same": same, "runs": runs})
        return "".join((head[:-1], ',"each":{', ",".join(each), "}}")).encode("ascii")

    def rows(self, data: bytes | dict[str, Any]) -> list[dict[str, Any]]:
        """Decode a batch into one dictionary per record (bytes fields back to ``bytes``)."""
        batch = json.loads(data) if isinstance(data, (bytes, bytearray, str)) else data
        return batch_rows(batch, self.names, self.bytes_fields, self.float_fields)


def batch_rows(batch: Any, order: Sequence[str] = (), bytes_fields: Iterable[str] = (),
               float_fields: Iterable[str] = ()) -> list[dict[str, Any]]:
    """Rows of a decoded batch, fields in ``order`` (then any others); raises ``ValueError`` if it is not one."""
    if not isinstance(batch, dict):
        raise ValueError("a batch must be a JSON object")
    n, same, each = batch.get("n"), batch.get("same"), batch.get("each")
    runs = batch.get("runs", {})
    if not isinstance(n, int) or isinstance(n, bool) or n < 1 or not isinstance(same, dict) or not isinstance(each, dict) \
            or not isinstance(runs, dict):
        raise ValueError("a batch needs 'n' (a positive integer), 'same', 'runs' and 'each' (objects)")
    if n > MAX_BATCH:
        raise ValueError(f"a batch holds at most {MAX_BATCH} records, this one claims n = {n}")
    if not all(isinstance(c, list) and len(c) == n for c in each.values()):
        raise ValueError(f"every array of 'each' must hold n = {n} values")
    expanded = {name: _expand(pairs, n, f"'runs' of {name!r}") for name, pairs in runs.items()}
    given = list(same) + list(expanded) + list(each)
    names = [k for k in order if k in same or k in each or k in expanded] + [k for k in given if k not in order]
    columns = []
    for name in names:
        if name in each:
            column = each[name]
        elif name in expanded:
            column = expanded[name]
        else:
            column = [same[name]] * n
        if name in bytes_fields:
            column = [bytes.fromhex(v) if isinstance(v, str) else v for v in column]
        elif name in float_fields:
            column = [float(v) if isinstance(v, str) and v in NONFINITE else v for v in column]
        columns.append(column)
    return [dict(zip(names, row)) for row in zip(*columns)]


def batch_positions(batch: dict[str, Any]) -> list[int] | None:
    """The records' positions in the run's sequence of bus records (from ``at``), None for a batch without them."""
    pairs = batch.get("at")
    if pairs is None:
        return None
    n = batch.get("n")
    if not isinstance(n, int) or not 1 <= n <= MAX_BATCH or not isinstance(pairs, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(v, int) and not isinstance(v, bool) for v in p)
            and p[0] >= 0 and p[1] >= 1 for p in pairs):
        raise ValueError("'at' must be a list of [first, count] pairs of integers (first >= 0, count >= 1)")
    if sum(count for _, count in pairs) != n:
        raise ValueError(f"the counts of 'at' must add up to n = {n}")
    return expand_positions(pairs)


def expand_positions(at: Iterable[Sequence[int]]) -> list[int]:
    """The positions ``[first, count]`` runs stand for, in order."""
    return [i for first, count in at for i in range(first, first + count)]


def _expand(pairs: Any, n: int, what: str) -> list[Any]:
    """The ``n`` values of ``[value, count]`` runs."""
    if not isinstance(pairs, list) or not all(
            isinstance(p, list) and len(p) == 2 and isinstance(p[1], int) and not isinstance(p[1], bool) and p[1] >= 1
            for p in pairs):
        raise ValueError(f"{what} must be a list of [value, count] pairs with positive counts")
    if sum(p[1] for p in pairs) != n:
        raise ValueError(f"the counts of {what} must add up to n = {n}")
    return list(itertools.chain.from_iterable(itertools.repeat(value, count) for value, count in pairs))


def schema_field_kinds(schema: dict[str, Any]) -> tuple[tuple[str, ...], frozenset[str], frozenset[str]]:
    """(field order, bytes fields, float fields) of a batch schema, read from the schema itself (a schema read from a
    trace is untrusted JSON: parts of the wrong type count as absent)."""
    props = _object(_object(_object(_object(schema).get("properties")).get("each")).get("properties"))  # in order
    bytes_fields: set[str] = set()
    float_fields: set[str] = set()
    for name, column in props.items():
        items = column.get("items", {}) if isinstance(column, dict) else {}
        if _schema_is_bytes(items):
            bytes_fields.add(name)
        if _schema_is_float(items):
            float_fields.add(name)
    return tuple(props), frozenset(bytes_fields), frozenset(float_fields)


def _object(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _options(schema: dict[str, Any]) -> list[Any]:
    options = schema.get("anyOf", [])
    return options if isinstance(options, list) else []


def _schema_is_bytes(schema: Any) -> bool:
    if not isinstance(schema, dict):
        return False
    if schema.get("contentEncoding") == "base16":
        return True
    return any(_schema_is_bytes(s) for s in _options(schema))


def _schema_is_float(schema: Any) -> bool:
    if not isinstance(schema, dict):
        return False
    options = _options(schema)
    return any(isinstance(o, dict) and o.get("type") == "number" for o in options) or any(
        _schema_is_float(o) for o in options if isinstance(o, dict) and "anyOf" in o)


def _is_bytes(annotation: Any) -> bool:
    return _schema_is_bytes(type_schema(annotation))


def _is_float(annotation: Any) -> bool:
    return _schema_is_float(type_schema(annotation))


def _has_value_field(record_type: type) -> bool:
    return dataclasses.is_dataclass(record_type) or isinstance(getattr(record_type, "_fields", None), tuple)


def rebuild(record_type: type, row: dict[str, Any]) -> Any:
    """A record of ``record_type`` from a decoded row (fields it does not know are ignored)."""
    if dataclasses.is_dataclass(record_type):
        names = {f.name for f in dataclasses.fields(record_type) if f.init}
        return record_type(**{k: v for k, v in row.items() if k in names})
    fields = getattr(record_type, "_fields", None)  # a NamedTuple
    if isinstance(fields, tuple):
        return record_type(**{k: row[k] for k in fields if k in row})
    return row.get("value")

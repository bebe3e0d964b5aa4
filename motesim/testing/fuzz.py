"""Mutation fuzzing of motesim's input formats: rule files, scenarios (TOML and ``--set``), topology files, TinyOS 2
noise traces and MCAP traces.

Each format has a *mutator* (``mutate_rules(rng) -> str`` ...) that damages a valid input the way a careless user
or an attacker would (cut, duplicate, splice, huge and non-finite numbers, odd paths, NUL bytes, deep nesting),
and a *target* that feeds one input to motesim. A target returns normally or raises a
:class:`motesim.MotesimError`; any other exception is a bug. The same mutators drive the hypothesis property tests
(seeded from ``st.integers()``) and ``benchmarks/fuzz.py`` (a plain ``random.Random`` per chunk of inputs, for
hundreds of thousands of inputs).

The targets stop at the depth where each format is checked, and no deeper: a scenario is loaded and its world,
topology and robot placement validated without building a network (the ``mission`` target builds the whole
mission, as a smaller extra); a trace is read, every event decoded, summarised and its run spec turned into the
command line ``replay --verify`` would run, without running it. :func:`memo_parsing` lets a long fuzz skip the
LALR parse of rule-file definitions it has parsed before (a pure function of the definition's text); everything
after it (the AST, the checker, the compiler) runs on every input.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import shutil
import tempfile
from collections import OrderedDict
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterator

from motesim.errors import MotesimError
from motesim.testing.mutation import ODD_NUMBERS, ODD_TEXT
from motesim.testing.mutation import mutate as _mutate
from motesim.testing.mutation import write_input as _write

DATA = Path(__file__).resolve().parent / "data"


# ---- rule files ------------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _rule_texts() -> tuple[str, ...]:
    from motesim.lang import rules_dir

    shipped = sorted(rules_dir().glob("*.rules")) + sorted(rules_dir().glob("protocols/*.rules"))
    return tuple(p.read_text() for p in shipped)


RULE_PIECES = ODD_NUMBERS + ODD_TEXT + [
    "import state x from \"../../../etc/passwd\".\n", "import rule R from \"/proc/self/environ\".\n",
    "import state x from \"a\x00b.rules\".\n", "parameter p := 1e999.\n", "sensor t read every 0 ms.\n",
    "integer p := 250.\nsensor t read every p.\n", "integer x := 70000.\n", "defrule A : boot => => .\n",
    "send 1 hopcount to neighbor 70000", " plus one", " + 1" * 50, " - " * 50, " not " * 50, "(" * 60 + "1" + ")" * 60,
    "defrule ", "receive a hopcount ", "activate rule Nope", "update my hopcount as ", "my ", "choose a backoff ",
]


def mutate_rules(rng: random.Random) -> str:
    """A damaged rule file: a shipped one with a few edits, or a splice of two."""
    texts = _rule_texts()
    text = rng.choice(texts)
    if rng.random() < 0.1:
        other = rng.choice(texts)
        text = text[:rng.randrange(len(text) + 1)] + other[rng.randrange(len(other) + 1):]
    if rng.random() < 0.02:  # a long file of broken definitions or a deep expression
        text += rng.choice(["defrule R : boot => => .\n" * rng.randint(10, 300),
                            "integer y := 1.\ndefrule D : boot => y := " + " + ".join(["1"] * rng.randint(50, 900))
                            + ".\n"])
    return _mutate(rng, text, RULE_PIECES)


def check_rules(text: str, folder: Path) -> None:
    """Target: write the text as a rule file and check it (and, when clean, compile it)."""
    from motesim.lang import check_file, compile_program, load_program

    path = _write(folder / "fuzz.rules", text)
    if not check_file(path):
        compile_program(load_program(path))


class _MemoParser:
    """A lark parser whose ``parse`` remembers its last few thousand results (trees, or the syntax error)."""

    def __init__(self, parser: Any, size: int = 4096) -> None:
        self._parser = parser
        self._size = size
        self._memo: OrderedDict[str, tuple[bool, Any]] = OrderedDict()

    def parse(self, text: str) -> Any:
        hit = self._memo.get(text)
        if hit is None:
            try:
                hit = (True, self._parser.parse(text))
            except Exception as exc:  # lark's UnexpectedInput, re-raised on every later parse of the same text
                hit = (False, exc)
            self._memo[text] = hit
            if len(self._memo) > self._size:
                self._memo.popitem(last=False)
        else:
            self._memo.move_to_end(text)
        ok, value = hit
        if not ok:
            raise value
        return value

    def __getattr__(self, name: str) -> Any:
        return getattr(self._parser, name)


@contextlib.contextmanager
def memo_parsing() -> Iterator[None]:
    """Within the block, rule-file parsing remembers what it has parsed (see the module docstring): the LALR parse
    of each definition's text, and the whole parse of a file's text when it had no syntax error (the unchanged
    shipped files a mutated file imports). Most of a mutated file is unchanged, and parsing it again finds
    nothing new; the checker and the compiler still run on every input."""
    from motesim.lang import loader, parser as rule_parser

    real_parser, real_partial = rule_parser.get_parser, loader.parse_partial
    memo = _MemoParser(real_parser())
    clean: OrderedDict[tuple[str, str], Any] = OrderedDict()

    def parse_partial(text: str, filename: str = "<string>") -> Any:
        key = (text, filename)
        tree = clean.get(key)
        if tree is not None:
            return tree, []
        tree, errors = real_partial(text, filename)
        if not errors:  # a clean parse is a frozen tree; error objects are mutable, so never shared
            clean[key] = tree
            if len(clean) > 256:
                clean.popitem(last=False)
        return tree, errors

    rule_parser.get_parser = lambda: memo  # type: ignore[assignment]
    loader.parse_partial = parse_partial  # type: ignore[assignment]
    try:
        yield
    finally:
        rule_parser.get_parser = real_parser  # type: ignore[assignment]
        loader.parse_partial = real_partial  # type: ignore[assignment]


# ---- scenarios -------------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _scenario_texts() -> tuple[str, ...]:
    from importlib import resources

    base = resources.files("motesim.scenarios")
    return tuple(p.read_text() for p in sorted(base.iterdir(), key=lambda p: p.name) if p.name.endswith(".toml"))


@lru_cache(maxsize=1)
def _keys() -> tuple[str, ...]:
    from motesim.scenarios import DEFAULTS, ITEM_DEFAULTS

    keys = [f"{s}.{k}" for s, table in DEFAULTS.items() for k in table]
    keys += [f"{k}.0.{f}" for k, table in ITEM_DEFAULTS.items() for f in table]
    return tuple(keys)


SET_VALUES = ODD_NUMBERS + ["true", "'x'", "[]", "[1.5]", "[[1]]", "[-1, 70000]", "{a = 1}", "[" * 50 + "]" * 50,
                            "'../escaped'", "'a/b'", "'.'", "[[0, 0], [1]]", "[[0, 0], [1, 1], [nan, 2]]", "rules",
                            "reference", "-273.2", "1e-300", "x" * 200, "'file'", "'topo.txt'", "'/dev/zero'",
                            "'../../etc/passwd'", "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]", "99", "100", "50"]
TOML_PIECES = ODD_NUMBERS + ODD_TEXT + ["[robot]\n", "[[world.obstacles]]\nshape = 'polygon'\npoints = [[0, 0]]\n",
                                        "[[world.fires]]\n", "exclude = [1.5]\n", "x = " + "[" * 40 + "]" * 40 + "\n",
                                        "name = '../escaped'\n", " = ", "'''", '"""',
                                        "[topology]\nkind = 'file'\nfile = 'topo.txt'\n",
                                        "[[world.obstacles]]\nx0 = 0\ny0 = 0\nx1 = 50\ny1 = 50\n",
                                        "[[world.fires]]\nx = 1\ny = 1\n"]
TOPOLOGY_FILE = "".join(f"{i} {i % 5 * 10 + 5} {i // 5 * 10 + 5}\n" for i in range(25))


def mutate_scenario(rng: random.Random) -> tuple[str, list[str]]:
    """A damaged scenario: a packaged TOML with edits (or intact), and a few odd ``--set`` overrides."""
    text = rng.choice(_scenario_texts())
    if rng.random() < 0.6:
        text = _mutate(rng, text, TOML_PIECES)
    overrides = [f"{rng.choice(_keys())}={rng.choice(SET_VALUES)}" for _ in range(rng.choice([0, 0, 1, 1, 2, 3]))]
    if rng.random() < 0.05:
        overrides.append(rng.choice(["=1", "robot", "robot.=1", "a.b.c.d=1", "world.obstacles.9.x=1"]))
    return text, overrides


def check_scenario(case: tuple[str, list[str]], folder: Path, build: bool = False) -> None:
    """Target: load the scenario with its overrides and validate what the mission would be built from (world,
    topology, robot and owner placement: :func:`motesim.mission.build.validate`); with ``build``, build the
    whole mission instead (the network and its firmware; nothing is run)."""
    from motesim.mission.build import validate
    from motesim.scenarios import load

    text, overrides = case
    (folder / "topo.txt").exists() or _write(folder / "topo.txt", TOPOLOGY_FILE)
    path = _write(folder / "fuzz.toml", text)
    scenario = load(path, overrides)
    if build:
        from motesim.mission import Mission

        Mission(scenario)
    else:
        validate(scenario)


# ---- topology files --------------------------------------------------------------------------------------
TOPOLOGY_PIECES = ODD_NUMBERS + ODD_TEXT + ["1 2", "1 2 3 4", "# c\n", "5 1.0 1.0\n5 2.0 2.0\n", "-1 0 0\n",
                                            "65535 0 0\n", "0 nan 0\n", "0 1e999 0\n"]


def mutate_topology(rng: random.Random) -> str:
    """A damaged 'id x y' file."""
    n = rng.randint(0, 30)
    text = "".join(f"{i} {rng.uniform(0, 100):.2f} {rng.uniform(0, 100):.2f}\n" for i in range(n))
    return _mutate(rng, text, TOPOLOGY_PIECES)


def check_topology(text: str, folder: Path) -> None:
    """Target: read the file as a topology."""
    from motesim.topology import load as load_topology

    load_topology(_write(folder / "fuzz.txt", text))


# ---- noise traces ----------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _noise_lines() -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(p.read_text().splitlines()) for p in sorted(DATA.glob("noise-*.txt")))


NOISE_VALUES = ["-115", "-116", "-5", "-4", "0", "127", "128", "-128", "-129", "-96.0", "-96.5", "-96.0e0", "nan",
                "inf", "-inf", "1e999", "9" * 400, "-" + "9" * 30, "0x10", "1_0", "", "   ", "-96 -97", "-96,",
                "\x00", "\u221296", "\ufeff-96", "+96", "-0", "-96\r", "#", "- 96", "1e-300", "-1e2", "-9.6e1"]


def mutate_noise(rng: random.Random) -> str | bytes:
    """A damaged noise trace (one dBm reading per line, TinyOS 2's format): a slice of a shipped trace, cut short
    (around TOSSIM's 20-reading key), with odd readings, repeated runs or text edits; now and then not UTF-8."""
    lines = list(rng.choice(_noise_lines()))
    size = rng.choice([0, 1, 19, 20, 21, 22, 40, 100, 300, len(lines)])
    start = rng.randrange(max(1, len(lines) - size + 1))
    lines = lines[start:start + size]
    for _ in range(rng.choice([0, 1, 1, 2, 3, 8])):
        kind = rng.randrange(4)
        at = rng.randrange(len(lines) + 1)
        if kind == 0:
            lines[at:at + 1] = [rng.choice(NOISE_VALUES)]
        elif kind == 1 and lines:
            lines[at:at] = [rng.choice(lines)] * rng.choice([1, 20, 200])
        elif kind == 2:
            del lines[at:at + rng.choice([1, 5, 50])]
        else:
            lines[at:at] = [str(rng.randint(-140, 140))]
    text = "\n".join(lines) + rng.choice(["\n", "", "\n\n", "\r\n"])
    if rng.random() < 0.2:
        text = _mutate(rng, text, NOISE_VALUES + ["\n", "."], edits=2)
    if rng.random() < 0.03:
        return text.encode() + b"\xff\xfe-96\n"
    return text


def check_noise(data: str | bytes, folder: Path) -> None:
    """Target: read the file as a noise trace (``read_trace``), build its CPM model (``model_for``) and draw noise
    from it before, at and after the 20-reading key, as TOSSIM's radio would."""
    import numpy as np

    from motesim.radio.tossim2.noise import NoiseBank, model_for, read_trace

    readings = read_trace(str(_write(folder / "noise.txt", data)))
    model = model_for(readings)
    bank = NoiseBank([model, None, model], np.random.default_rng(len(readings)), block_ms=64)
    for ms in (0, 19, 20, 21, 100, 1000):
        bank.noise(np.arange(3), ms)


# ---- MCAP traces -----------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _trace_bytes() -> tuple[bytes, ...]:
    """The seed traces: the small ones shipped beside this module first, then the repository's sample traces."""
    root = Path(__file__).resolve().parents[2] / "traces"
    return tuple(p.read_bytes() for p in sorted(DATA.glob("seed-*.mcap")) + sorted(root.glob("*.mcap")))


@lru_cache(maxsize=1)
def _small_seeds() -> int:
    return len(list(DATA.glob("seed-*.mcap")))


def _seed_index(rng: random.Random) -> int:
    """Which seed trace to damage: a small one (``data/seed-*.mcap``, 60 to 600 events) 99.5 % of the time, one of
    the repository's sample traces (13 000 events each: reading one costs as much as 40 small ones) otherwise."""
    small = _small_seeds()
    count = len(_trace_bytes())
    if small and (small == count or rng.random() < 0.995):
        return rng.randrange(small)
    return rng.randrange(count)


@lru_cache(maxsize=1)
def seed_records() -> tuple[tuple[Any, ...], ...]:
    """Each seed trace as its sequence of MCAP records, chunks opened (for the structure-aware mutator)."""
    from mcap.records import Chunk, DataEnd, Footer, MessageIndex
    from mcap.stream_reader import StreamReader, breakup_chunk

    out = []
    for data in _trace_bytes():
        records: list[Any] = []
        for record in StreamReader(io.BytesIO(data), emit_chunks=True).records:
            if isinstance(record, Chunk):
                records.extend(breakup_chunk(record))
            elif isinstance(record, (DataEnd, Footer)):
                break
            elif not isinstance(record, MessageIndex):
                records.append(record)
        out.append(tuple(records))
    return tuple(out)


ODD_JSON: list[Any] = [None, True, -1, 0, 2**64, -2**63 - 1, 1e308, -1e308, 0.5, "", "x", "nan", "\x00", [], {},
                       [None], {"n": -1}, [[]], "../../etc/passwd", "/tmp/x", "x" * 2000, 65535, 32767]


def _mutate_json(rng: random.Random, value: Any) -> Any:
    """``value`` (decoded JSON) with one random node replaced, removed, or its list cut or repeated."""
    if isinstance(value, dict) and value and rng.random() < 0.8:
        key = rng.choice(list(value))
        value = dict(value)
        if rng.random() < 0.15:
            del value[key]
        else:
            value[key] = _mutate_json(rng, value[key])
        return value
    if isinstance(value, list) and value and rng.random() < 0.7:
        value = list(value)
        roll = rng.random()
        if roll < 0.1:
            return value[:rng.randrange(len(value))]
        if roll < 0.15:
            return value * 2
        at = rng.randrange(len(value))
        value[at] = _mutate_json(rng, value[at])
        return value
    return rng.choice(ODD_JSON)


def _mutate_text_json(rng: random.Random, text: str | bytes) -> str:
    try:
        value = json.loads(text)
    except ValueError:
        return _mutate(rng, text.decode(errors="replace") if isinstance(text, bytes) else text, ODD_TEXT)
    return json.dumps(_mutate_json(rng, value))


def _mutate_record(rng: random.Random, record: Any) -> Any:
    """One field of an MCAP record changed: a message's JSON payload, ids and times; a metadata value; a
    channel's topic or metadata; a schema's JSON; an attachment's name or bytes."""
    from dataclasses import replace

    from mcap.records import Attachment, Channel, Message, Metadata, Schema

    if isinstance(record, Message):
        roll = rng.random()
        if roll < 0.7:
            return replace(record, data=_mutate_text_json(rng, record.data).encode())
        if roll < 0.8:
            return replace(record, channel_id=rng.choice([0, 1, 99, 65535]))
        field = rng.choice(["log_time", "publish_time"])
        return replace(record, **{field: rng.choice([0, 1, 2**63, 2**64 - 1, getattr(record, field) // 2])})
    if isinstance(record, Metadata) and record.metadata:
        key = rng.choice(list(record.metadata))
        values = dict(record.metadata)
        values[key] = _mutate_text_json(rng, values[key]) if rng.random() < 0.8 else rng.choice(ODD_TEXT)
        return replace(record, metadata=values)
    if isinstance(record, Channel):
        if rng.random() < 0.5 and record.metadata:
            key = rng.choice(list(record.metadata))
            return replace(record, metadata={**record.metadata, key: rng.choice(["", "columns", "x", "\x00"])})
        return replace(record, topic=rng.choice(["radio.rx", "radio.tx", "/field", "motesim.field", "", "x"]),
                       schema_id=rng.choice([record.schema_id, 0, 99]))
    if isinstance(record, Schema):
        return replace(record, data=_mutate_text_json(rng, record.data).encode())
    if isinstance(record, Attachment):
        if rng.random() < 0.5:
            return replace(record, name=rng.choice(["input/../x", "/etc/passwd", "input/a\x00b", "input/", "x" * 2000,
                                                    "input/ok.rules"]))
        return replace(record, data=_mutate(rng, record.data.decode(errors="replace"), ODD_TEXT).encode())
    return record


def encode_records(records: list[Any]) -> bytes:
    """An unchunked, uncompressed MCAP file of ``records`` without CRCs (so every damage reaches the decoder)."""
    from mcap.data_stream import RecordBuilder
    from mcap.records import DataEnd, Footer

    from motesim.trace.reader import MAGIC

    builder = RecordBuilder()
    for record in records:
        record.write(builder)
    DataEnd(0).write(builder)
    Footer(0, 0, 0).write(builder)
    return MAGIC + builder.end() + MAGIC


def mutate_trace(rng: random.Random) -> bytes:
    """A damaged trace: half the time the bytes of a seed trace with bit flips, a cut, appended or overwritten
    bytes (framing, CRCs, compression); else a seed's records with one to three fields, records or their order
    changed, re-encoded without CRCs (the decoding of every field)."""
    if rng.random() < 0.5:
        records = list(seed_records()[_seed_index(rng)])
        for _ in range(rng.randint(1, 3)):
            at = rng.randrange(len(records))
            roll = rng.random()
            if roll < 0.75:
                records[at] = _mutate_record(rng, records[at])
            elif roll < 0.85:
                del records[at]
            elif roll < 0.95:
                records.insert(rng.randrange(len(records) + 1), records[at])
            else:
                other = rng.randrange(len(records))
                records[at], records[other] = records[other], records[at]
        return encode_records(records)
    samples = _trace_bytes()
    data = bytearray(samples[_seed_index(rng)]) if samples else bytearray(b"\x89MCAP0\r\n")
    for _ in range(rng.randint(1, 3)):
        kind = rng.randrange(5)
        at = rng.randrange(len(data) + 1)
        if kind == 0 and data:
            data[min(at, len(data) - 1)] ^= 1 << rng.randrange(8)
        elif kind == 1:
            del data[at:]
        elif kind == 2:
            data[at:at] = bytes(rng.randrange(256) for _ in range(rng.choice([1, 8, 9, 64])))
        elif kind == 3:
            data += rng.choice(samples) if samples and rng.random() < 0.3 else b"garbage"
        else:
            data[at:at + 8] = (rng.randrange(2**64)).to_bytes(8, "little")
    return bytes(data)


def check_trace(data: bytes, folder: Path) -> None:
    """Target: read the bytes as a trace, decode every event, summarise it, and check its run spec as ``replay
    --verify`` would (inputs re-created in a scratch folder, every value checked, the scenario and overrides
    loaded; nothing is run)."""
    from motesim.scenarios import load
    from motesim.trace.reader import parse_trace
    from motesim.trace.replay import summarize
    from motesim.trace.verify import rerun_spec

    trace = parse_trace(data, folder / "fuzz.mcap")
    for _ in trace.events():
        pass
    summarize(trace)
    if trace.spec is not None:
        work = folder / "verify"
        try:
            run, _ = rerun_spec(trace, work)
            load(run["scenario"], run["overrides"])
        finally:
            shutil.rmtree(work, ignore_errors=True)


FORMATS: dict[str, tuple[Callable[[random.Random], Any], Callable[[Any, Path], None]]] = {
    "rules": (mutate_rules, check_rules),
    "scenario": (mutate_scenario, check_scenario),
    "topology": (mutate_topology, check_topology),
    "noise": (mutate_noise, check_noise),
    "trace": (mutate_trace, check_trace),
    "mission": (mutate_scenario, lambda case, folder: check_scenario(case, folder, build=True)),
}


def _more_formats() -> None:
    """The formats of the sweep store, LinkLayerModel configurations, gain files, driver calls and rule programs
    run (motesim.testing.fuzz_files and fuzz_calls, which use this module's mutators)."""
    from motesim.testing import fuzz_calls as calls, fuzz_files as files

    FORMATS.update({
        "store": (files.mutate_store, files.check_store),
        "linkgain": (files.mutate_linkgain, files.check_linkgain),
        "gain": (files.mutate_gain, files.check_gain),
        "tossim": (calls.mutate_tossim, calls.check_tossim),
        "tython": (calls.mutate_tython, calls.check_tython),
        "program": (calls.mutate_program, calls.check_program),
    })


HANG_SECONDS = 20.0
"""Wall seconds one input may take before it counts as a hang (a :class:`FuzzHang` finding)."""


class FuzzHang(Exception):
    """An input whose target was still running after :data:`HANG_SECONDS` (stopped by a timer signal)."""


def _hang(signum: int, frame: Any) -> None:
    raise FuzzHang(f"still running after {HANG_SECONDS:g} s")


def run_one(fmt: str, rng: random.Random, folder: Path, bound: float | None = HANG_SECONDS) -> BaseException | None:
    """Make one input of ``fmt`` and feed it: None when motesim handled it (fine or a MotesimError), else the
    exception that escaped the error family, or a :class:`FuzzHang` when it ran past ``bound`` wall seconds (in
    the main thread of a process with ``setitimer``)."""
    import signal
    import threading

    mutate, check = FORMATS[fmt]
    case = mutate(rng)
    timed = bound is not None and hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGALRM, _hang) if timed else None
    try:
        if timed and bound is not None:
            signal.setitimer(signal.ITIMER_REAL, bound)
        check(case, folder)
    except MotesimError:
        return None
    except Exception as exc:  # the finding: anything outside the family (a FuzzHang too)
        exc.fuzz_input = case  # type: ignore[attr-defined]
        return exc
    finally:
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
    return None


_more_formats()


def scratch() -> Path:
    """A private temporary folder for the targets' files (in memory, ``/dev/shm``, where the system has one)."""
    shm = Path("/dev/shm")
    base = str(shm) if shm.is_dir() and os.access(shm, os.W_OK) else None
    return Path(tempfile.mkdtemp(prefix="motesim-fuzz-", dir=base))

"""Mutation fuzzing of motesim's input formats: rule files, scenarios (TOML and ``--set``), topology files and
MCAP traces.

Each format has a *mutator* (``mutate_rules(rng) -> str`` ...) that damages a valid input the way a careless user
or an attacker would (cut, duplicate, splice, huge and non-finite numbers, odd paths, NUL bytes, deep nesting),
and a *target* that feeds one input to motesim. A target returns normally or raises a
:class:`motesim.MotesimError`; any other exception is a bug. The same mutators drive the hypothesis property tests
(``strategies``, seeded from ``st.randoms()``) and ``benchmarks/fuzz.py`` (a plain ``random.Random`` loop, for
hundreds of thousands of inputs).
"""

from __future__ import annotations

import random
import tempfile
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

from motesim.errors import MotesimError

ODD_NUMBERS = ["0", "-1", "1e999", "-1e999", "nan", "inf", "1e-300", "1e300", "70000", "65536", "-32769",
               "4294967296", "9" * 400, "0x7FFF", "0xFFFFFFFFFFFFFFFFFFFF", "1.5", "-0.0", "00", "1_000"]
ODD_TEXT = ["\x00", "../../../../etc/passwd", "/proc/self/environ", "x" * 300, "\u00b7", "\u2264", '"', "#",
            "\n", ".", ":=", "=>", ";", "(", ")", "[", "]", "{", "}", "INFINITY", "TRUE", "\t", "\r"]


def _splice(rng: random.Random, text: str, pieces: list[str]) -> str:
    """One random edit of ``text``: delete, duplicate or move a slice, or insert a piece."""
    if not text:
        return rng.choice(pieces)
    a = rng.randrange(len(text) + 1)
    b = min(len(text), a + rng.choice([1, 2, 5, 20, 200]))
    kind = rng.randrange(5)
    if kind == 0:
        return text[:a] + text[b:]
    if kind == 1:
        return text[:b] + text[a:b] + text[b:]
    if kind == 2:
        return text[:a] + rng.choice(pieces) + text[a:]
    if kind == 3:
        c = rng.randrange(len(text) + 1)
        return text[:a] + text[c:c + (b - a)] + text[b:]
    return text[:a] + rng.choice(pieces) + text[b:]


def _mutate(rng: random.Random, text: str, pieces: list[str], edits: int = 4) -> str:
    for _ in range(rng.randint(1, edits)):
        text = _splice(rng, text, pieces)
    return text


# ---- rule files ------------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _rule_texts() -> tuple[str, ...]:
    from motesim.lang import rules_dir

    return tuple(p.read_text() for p in sorted(rules_dir().glob("*.rules")))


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

    path = folder / "fuzz.rules"
    path.write_text(text, errors="surrogatepass")
    if not check_file(path):
        compile_program(load_program(path))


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
                            "reference", "-273.2", "1e-300", "x" * 200]
TOML_PIECES = ODD_NUMBERS + ODD_TEXT + ["[robot]\n", "[[world.obstacles]]\nshape = 'polygon'\npoints = [[0, 0]]\n",
                                        "[[world.fires]]\n", "exclude = [1.5]\n", "x = " + "[" * 40 + "]" * 40 + "\n",
                                        "name = '../escaped'\n", " = ", "'''", '"""']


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
    """Target: load the scenario with its overrides; with ``build``, also build the mission (no run)."""
    from motesim.scenarios import load

    text, overrides = case
    path = folder / "fuzz.toml"
    path.write_text(text, errors="surrogatepass")
    scenario = load(path, overrides)
    if build:
        from motesim.mission import Mission

        Mission(scenario)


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

    path = folder / "fuzz.txt"
    path.write_text(text, errors="surrogatepass")
    load_topology(path)


# ---- MCAP traces -----------------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _trace_bytes() -> tuple[bytes, ...]:
    root = Path(__file__).resolve().parents[2] / "traces"
    return tuple(p.read_bytes() for p in sorted(root.glob("*.mcap")))


def mutate_trace(rng: random.Random) -> bytes:
    """A damaged trace: bit flips, a cut, appended or overwritten bytes."""
    samples = _trace_bytes()
    data = bytearray(rng.choice(samples)) if samples else bytearray(b"\x89MCAP0\r\n")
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
    """Target: read the bytes as a trace and decode every event, the summary and the field."""
    from motesim.trace.reader import parse_trace
    from motesim.trace.replay import summarize

    trace = parse_trace(data, folder / "fuzz.mcap")
    for _ in trace.events():
        pass
    summarize(trace)


FORMATS: dict[str, tuple[Callable[[random.Random], Any], Callable[[Any, Path], None]]] = {
    "rules": (mutate_rules, check_rules),
    "scenario": (mutate_scenario, check_scenario),
    "mission": (mutate_scenario, lambda case, folder: check_scenario(case, folder, build=True)),
    "topology": (mutate_topology, check_topology),
    "trace": (mutate_trace, check_trace),
}


def run_one(fmt: str, rng: random.Random, folder: Path) -> BaseException | None:
    """Make one input of ``fmt`` and feed it: None when motesim handled it (fine or a MotesimError), else the
    exception that escaped the error family."""
    mutate, check = FORMATS[fmt]
    case = mutate(rng)
    try:
        check(case, folder)
    except MotesimError:
        return None
    except Exception as exc:  # the finding: anything outside the family
        exc.fuzz_input = case  # type: ignore[attr-defined]
        return exc
    return None


def scratch() -> Path:
    """A private temporary folder for the targets' files."""
    return Path(tempfile.mkdtemp(prefix="motesim-fuzz-"))

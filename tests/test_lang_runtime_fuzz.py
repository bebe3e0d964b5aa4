"""A program that passes the checker does not crash at run time: mutants of the protocol library (tables full or
empty, missing keys, wrapping integers, timers with odd periods) that the checker accepts run on a small network
without any exception outside the error family."""

from __future__ import annotations

import random
from pathlib import Path

from motesim.errors import MotesimError
from motesim.lang import check_file, load_program, protocol_rules
from motesim.testing.fuzz import RULE_PIECES, _mutate
from motesim.testing.harness import RuleNetwork
from motesim.topology import grid

PIECES = RULE_PIECES + [
    " evicting the entry with the greatest id", " for each q in heard do (", ")", " is in heard", " is full",
    " is empty", "the size of heard", " start timer report after -5", " start timer refresh every 0",
    " stop timer report", "timer report fires", " 70000", " -1", " * 300", "uint8 ", "int8 ", "uint32 ",
    "table t of struct <uint8 id, int8 v> keyed by id holding at most 1.\n", "store <300, 200> in t",
    "the id of the entry with the least v in t", "remove entry 999999 from t", "the v of entry 7 in t",
    "let e := the entry with the greatest times in heard; e.times := e.times + 250; store e in heard",
]


def test_mutated_protocols_that_pass_the_checker_run_cleanly(tmp_path: Path) -> None:
    """150 mutants (fixed seed); each one the checker accepts runs 10 s on a 3 x 3 grid with an owner event, and
    nothing raises but MotesimError (at least 15 mutants get that far)."""
    rng = random.Random(13)
    texts = [p.read_text() for p in protocol_rules("gossip", "trickle", "leader", "aggregation")]
    path = tmp_path / "mutant.rules"
    ran = 0
    for i in range(150):
        text = _mutate(rng, rng.choice(texts), PIECES)
        path.write_text(text, errors="surrogatepass")
        if check_file(path):
            continue
        try:
            net = RuleNetwork(load_program(path), grid(3, 3), None, i)
            net.owner(4, at=0.3).run(10.0)
        except MotesimError:
            pass
        except Exception as exc:  # pragma: no cover - the failure report
            raise AssertionError(f"mutant {i} crashed at run time: {exc!r}\n{text}") from exc
        ran += 1
    assert ran >= 15

"""Mutation fuzzing of the sweep's results store, TOSSIM 2 LinkLayerModel configurations and TOSSIM topology (gain)
files: the mutators and targets :mod:`motesim.testing.fuzz` registers as the formats ``store``, ``linkgain`` and
``gain``.

* ``store``: a valid results store (two runs) damaged either as bytes (bit flips, cuts, overwritten pages) or as
  SQL (a JSON column broken, a value of the wrong type or too big, a column or table dropped or replaced, the
  format changed); the target opens it and reads everything a sweep reads (counts, finished keys, rows, columns,
  the recorded specs, a CSV export).
* ``linkgain``: the mica2grid configuration with odd values, keys and punctuation, sometimes a ``TOPOLOGY_FILE``;
  the target reads and checks it and, for at most :data:`MAX_GENERATED` nodes, generates the topology (larger
  ones are checked, not drawn: the generator's bound is :data:`motesim.radio.tossim2.linkgain.MAX_LINKS`).
* ``gain``: ``gain SRC DST DB`` / ``noise NODE MEAN RANGE`` files; the target reads one into a gain table.
"""

from __future__ import annotations

import random
import sqlite3
from functools import lru_cache
from pathlib import Path

from motesim.testing.mutation import ODD_NUMBERS, ODD_TEXT
from motesim.testing.mutation import mutate as _mutate
from motesim.testing.mutation import write_input as _write

MAX_GENERATED = 400
"""The most nodes the ``linkgain`` target draws a topology for (larger valid configurations are only checked)."""


# ---- the results store -----------------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _store_bytes() -> bytes:
    """A valid results store of two runs, as bytes (made once, in a scratch file, without WAL)."""
    import tempfile

    from motesim.experiments import ResultStore
    from motesim.experiments.spec import RunSpec

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "seed.sqlite"
        with ResultStore(path) as store:
            store.add(RunSpec("rect-grid", ("radio.k=1.3",), 1), {"l_t": 10.5, "arrived": True}, None, 0.5)
            store.add(RunSpec("rect-grid", ("radio.k=1",), 2), None, "RunTimeout: stopped", 1.0, traceback="tb")
        db = sqlite3.connect(path)
        db.execute("PRAGMA journal_mode=DELETE")
        db.close()
        return path.read_bytes()


SQL_VALUES = ["NULL", "''", "'{broken'", "'[]'", "'{}'", "'[1, 2]'", "'null'", "'\"x\"'", "'[\"a=1\"]'",
              "'[\"=\"]'", "'[\"a.b=1\", 5]'", "9223372036854775807", "-1", "1e308", "x'ff00'", "'ok'", "'crashed'",
              "'nope'", "'{\"a\": " * 40 + "1" + "}" * 40 + "'", "'" + "9" * 5000 + "'", "'\x00'"]
SQL_EDITS = ["UPDATE runs SET {column} = {value}", "UPDATE meta SET value = {value}", "DROP TABLE runs",
             "DROP TABLE meta", "ALTER TABLE runs DROP COLUMN {column}", "ALTER TABLE runs ADD COLUMN extra TEXT",
             "DELETE FROM meta", "CREATE TABLE other (x)", "INSERT INTO runs (key, scenario, overrides, seed, kind, "
             "params, status, metrics, wall_seconds, finished, version) VALUES ({value}, {value}, {value}, {value}, "
             "{value}, {value}, 'ok', {value}, 0, '', '')"]
COLUMNS = ["key", "scenario", "overrides", "seed", "kind", "params", "status", "error", "metrics", "wall_seconds",
           "cpu_seconds", "finished", "version"]


def mutate_store(rng: random.Random) -> tuple[str, bytes | list[str]]:
    """("bytes", damaged file bytes) or ("sql", statements to run on a valid store)."""
    if rng.random() < 0.4:
        data = bytearray(_store_bytes())
        for _ in range(rng.randint(1, 4)):
            kind = rng.randrange(4)
            at = rng.randrange(len(data))
            if kind == 0:
                data[at] ^= 1 << rng.randrange(8)
            elif kind == 1:
                del data[at:]
                if not data:
                    data = bytearray(b"SQLite format 3\x00")
            elif kind == 2:
                data[at:at + 16] = bytes(rng.randrange(256) for _ in range(16))
            else:
                data[at:at + 4] = rng.choice([b"\xff\xff\xff\xff", b"\x00\x00\x00\x00", b"\x00\x00\x10\x00"])
        return "bytes", bytes(data)
    statements = []
    for _ in range(rng.randint(1, 3)):
        statements.append(rng.choice(SQL_EDITS).format(column=rng.choice(COLUMNS), value=rng.choice(SQL_VALUES)))
    return "sql", statements


def check_store(case: tuple[str, bytes | list[str]], folder: Path) -> None:
    """Target: open the store and read what a sweep reads of it (see the module docstring)."""
    from motesim.experiments import ResultStore

    kind, payload = case
    path = folder / "results.sqlite"
    for companion in ("-wal", "-shm", "-journal"):
        Path(f"{path}{companion}").unlink(missing_ok=True)
    if kind == "bytes":
        assert isinstance(payload, bytes)
        _write(path, payload)
    else:
        assert isinstance(payload, list)
        _write(path, _store_bytes())
        db = sqlite3.connect(path)
        for statement in payload:
            try:
                db.execute(statement)
            except sqlite3.Error:
                pass  # a statement that does not apply: the store stays as the others left it
        db.commit()
        db.close()
    with ResultStore(path, root=folder) as store:
        len(store)
        store.done()
        store.rows()
        store.columns()
        for _ in store.recorded():
            pass
        store.to_csv(folder / "results.csv", root=folder)


# ---- LinkLayerModel configurations -----------------------------------------------------------------------
MICA2GRID = ("PATH_LOSS_EXPONENT = 3.0;\nSHADOWING_STANDARD_DEVIATION = 4.0;\nPL_D0 = 55.0;\nD0 = 1.0;\n"
             "NOISE_FLOOR = -105.0;\nWHITE_GAUSSIAN_NOISE = 4;\nS11 = 3.7;\nS12 = -3.3;\nS21 = -3.3;\nS22 = 6.0;\n"
             "TOPOLOGY = 1;\nGRID_UNIT = 5.0;\nNUMBER_OF_NODES = 25;\nTERRAIN_DIMENSIONS_X = 50.0;\n"
             "TERRAIN_DIMENSIONS_Y = 50.0;\n")
LINKGAIN_PIECES = ODD_NUMBERS + ODD_TEXT + [
    "= ;", "NUMBER_OF_NODES = 100000000;\n", "NUMBER_OF_NODES = 65535;\n", "NUMBER_OF_NODES = 16;\n",
    "TOPOLOGY = 4;\nTOPOLOGY_FILE = topo.txt;\n", "TOPOLOGY = 4;\nTOPOLOGY_FILE = /dev/zero;\n",
    "TOPOLOGY = 3;\n", "TOPOLOGY = 2;\n", "D0 = 0;\n", "S11 = 0;\nS22 = 0;\n", "GRID_UNIT = 1e308;\n",
    "PL_D0 = nan;\n", "UNKNOWN = 1;\n", "%", "\xff", ";;", "==", "NUMBER_OF_NODES", "TOPOLOGY_FILE = ;\n"]
POSITIONS = "".join(f"{i} {i % 4 * 3.0} {i // 4 * 3.0}\n" for i in range(16))


def mutate_linkgain(rng: random.Random) -> tuple[str, str]:
    """(a damaged configuration, a damaged or intact positions file for ``TOPOLOGY = 4``)."""
    config = _mutate(rng, MICA2GRID, LINKGAIN_PIECES)
    positions = POSITIONS if rng.random() < 0.7 else _mutate(rng, POSITIONS, ODD_NUMBERS + ODD_TEXT + ["1 nan 5\n"])
    return config, positions


def check_linkgain(case: tuple[str, str], folder: Path) -> None:
    """Target: read and check the configuration; draw its topology when it has at most MAX_GENERATED nodes."""
    from motesim.radio.tossim2.linkgain import check, generate, read_config

    config_text, positions = case
    _write(folder / "topo.txt", positions)
    config = read_config(str(_write(folder / "config.txt", config_text)))
    check(config)
    if config.number_of_nodes <= MAX_GENERATED:
        generate(config, seed=3, min_gain=-110.0 if config.number_of_nodes > 100 else None)


# ---- TOSSIM topology (gain) files ------------------------------------------------------------------------
GAIN_PIECES = ODD_NUMBERS + ODD_TEXT + ["gain 1 2\n", "noise 1 -98 nan\n", "gain 70000 1 -50\n", "1 2 -50 9\n",
                                        "gain\t0\t1\t-54.2\n", "noise 0 -98 4\n", "gain 1_0 2 -5\n", "# c\n"]


def mutate_gain(rng: random.Random) -> str | bytes:
    """A damaged topology file of ``gain`` and ``noise`` lines (sometimes bare ``SRC DST DB`` ones, or not UTF-8)."""
    n = rng.randint(0, 12)
    lines = [f"gain\t{i}\t{(i + 1) % n}\t{rng.uniform(-110, -40):.2f}" for i in range(n)]
    lines += [f"noise\t{i}\t{rng.uniform(-105, -90):.2f}\t{rng.uniform(0, 6):.2f}" for i in range(n)]
    text = _mutate(rng, "\n".join(lines) + "\n", GAIN_PIECES)
    return text.encode() + b"\xfe\n" if rng.random() < 0.02 else text


def check_gain(data: str | bytes, folder: Path) -> None:
    """Target: read the file into a gain table (``motesim.radio.tossim2.gain.read_topology``)."""
    from motesim.radio.tossim2.gain import read_topology

    read_topology(str(_write(folder / "gain.txt", data)))

"""The real TOSSIM 1.x side of the TOSSIM 1.x comparison: run a built ``main.exe`` and count per-link frames.

    python benchmarks/tossim1_real.py --real DIR --app LinkProbe --nss FILE --seconds 60 --seed 1 --csv OUT
    python benchmarks/tossim1_real.py --real DIR --airtime          # air time of every LinkProbe build
    python benchmarks/tossim1_real.py --real DIR --time --nss FILE --seconds 60   # CPU of CntToLedsAndRfm, DBG=none

``DIR`` holds the applications built by ``benchmarks/tossim1/build.sh`` (docs/tossim1.md), one folder each:

* ``DIR/LinkProbe/build/pc/main.exe`` — the collision-free probe (4-byte payload);
* ``DIR/LinkProbe-L<n>/build/pc/main.exe`` — the same with an n-byte payload (app name ``LinkProbe-L<n>``);
* ``DIR/CntToLedsAndRfmLog/build/pc/main.exe`` — CntToLedsAndRfm with a pass-through logger (app name
  ``CntToLedsAndRfm``; the logger prints each accepted send and each IntMsg reception and changes nothing else);
* ``DIR/CntToLedsAndRfm/build/pc/main.exe`` — the unmodified CntToLedsAndRfm, for :func:`time_real`.

:func:`run_real` runs one of them under ``unshare -n`` (every ``main.exe`` binds TinyViz's TCP ports 10584/10585,
so each run gets a private loopback), with ``DBG=usr1`` only (the apps' own lines, each carrying the simulation
tick), ``-rf=NSS``, ``-t``, ``-seed`` and ``-b``. It counts, for every ordered pair of the ``.nss`` file, the frames
the source sent after the last mote booted + 0.5 s and before the end - 0.5 s (by the send's time) and how many of
them the destination received. A reception that does not carry its source's latest sequence number or counter value
(a corrupted frame that passed the CRC) is not counted for any link. Air time per payload length is measured on the same binary by a
short two-mote run with ``DBG=radio``: the time from the sender's first bit on the air to the end of its last bit.
CPU seconds are those of the child (``RUSAGE_CHILDREN``), the air-time run excluded.

Importing this module needs no TOSSIM build; calling :func:`run_real` without one raises :class:`RealTossimError`.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from motesim.errors import MotesimError

TICKS_PER_S = 4_000_000  # TOSSIM 1.x's simulation clock (Nido.nc: -t multiplies by 4000000)
MARGIN_S = 0.5  # frames are counted from the last boot + MARGIN_S to the end - MARGIN_S
CNT_PAYLOAD = 4  # sizeof(IntMsg): CntToLedsAndRfm's payload length
CNT_APP = "CntToLedsAndRfm"
CNT_BUILD = "CntToLedsAndRfmLog"
PROBE_APP = "LinkProbe"
_PROBE_LENGTH = re.compile(r"LinkProbe-L(\d+)")


class RealTossimError(MotesimError):
    """The real TOSSIM 1.x could not be run as asked (no build, a bad argument or .nss file, a failed run)."""


@dataclass(frozen=True)
class RealResult:
    """One real TOSSIM 1.x run: per-link (sent, received) counts in the window, totals, air time, cost."""

    links: dict[tuple[int, int], tuple[int, int]]
    sends: int
    receptions: int
    airtime_s: dict[int, float]
    cpu_s: float
    sim_s: float
    false_passes: int = 0
    """Receptions of corrupted frames that passed the CRC: the real side's unmatched receptions (in the whole run: a
    corrupted frame's send time is unknown), motesim's good receptions with bit errors of frames sent in the window."""


@dataclass(frozen=True)
class Topology:
    """The ordered pairs of a ``.nss`` file (self pairs dropped, as TOSSIM does) and the number of motes."""

    links: dict[tuple[int, int], float]
    motes: int


@dataclass(frozen=True)
class ParsedRun:
    """What a run's ``DBG=usr1`` output says: boot ticks, windowed sends, matched and unmatched receptions."""

    boots: dict[int, int]
    sent: dict[int, int]
    received: dict[tuple[int, int], int]
    unmatched: int
    sends_total: int
    receptions_total: int
    lengths: frozenset[int]


def read_nss(path: Path) -> Topology:
    """The links of a LossyBuilder ``.nss`` file (``src:dst:ber`` separated by white space; ``.gz``: gzipped)."""
    try:
        raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
        text = raw.decode("ascii")
    except (OSError, UnicodeDecodeError, EOFError, gzip.BadGzipFile) as error:
        raise RealTossimError(f"cannot read the .nss file {path}: {error}") from None
    links: dict[tuple[int, int], float] = {}
    highest = -1
    for number, line in enumerate(text.splitlines(), start=1):
        for column, word in _words(line):
            parts = word.split(":")
            try:
                if len(parts) != 3:
                    raise ValueError
                src, dst, ber = int(parts[0]), int(parts[1]), float(parts[2])
                if src < 0 or dst < 0 or not 0.0 <= ber <= 1.0:
                    raise ValueError
            except ValueError:
                raise RealTossimError(
                    f"{path}:{number}:{column}: {word!r} is not a link 'src:dst:ber' (ids >= 0, 0 <= ber <= 1)"
                ) from None
            highest = max(highest, src, dst)
            if src != dst:
                links[(src, dst)] = ber
    if highest < 0:
        raise RealTossimError(f"{path}: no links in the .nss file")
    return Topology(links=links, motes=highest + 1)


def _plain_nss(nss: Path, workdir: Path) -> Path:
    """``nss`` itself, or for a ``.gz`` file its contents unpacked into ``workdir`` (TOSSIM reads plain files)."""
    if nss.suffix != ".gz":
        return nss.resolve()
    plain = workdir / nss.stem
    plain.write_bytes(gzip.decompress(nss.read_bytes()))
    return plain


def _words(line: str) -> Iterator[tuple[int, str]]:
    for match in re.finditer(r"\S+", line):
        yield match.start() + 1, match.group()


def app_executable(real_dir: Path, app: str) -> Path:
    """The ``main.exe`` that runs ``app`` in ``real_dir`` (see the module docstring for the layout)."""
    match app:
        case "CntToLedsAndRfm":
            folder = CNT_BUILD
        case _ if app == PROBE_APP or _PROBE_LENGTH.fullmatch(app):
            folder = app
        case _:
            raise RealTossimError(
                f"unknown TOSSIM 1.x application {app!r}: expected {CNT_APP}, {PROBE_APP} or LinkProbe-L<n>"
            )
    exe = real_dir / folder / "build" / "pc" / "main.exe"
    if not exe.is_file() or not os.access(exe, os.X_OK):
        raise RealTossimError(
            f"no real TOSSIM 1.x build of {app} at {exe}: build it with benchmarks/tossim1/build.sh "
            "(docs/tossim1.md) and pass the folder holding the applications"
        )
    return exe


_LINE = re.compile(
    r"^(?P<mote>\d+): (?P<tag>LP|CL) (?P<kind>BOOT|SEND|RECV)(?P<fields>(?: \w+=-?\d+)*)\s*$"
)


def parse_output(lines: Iterable[str], seconds: float) -> ParsedRun:
    """Count the windowed sends and receptions in LinkProbe's or CntToLedsAndRfmLog's ``DBG=usr1`` lines.

    The lines are in simulation-time order (one process prints them as it handles events). A source has at most
    one frame on the air (the next send waits for sendDone), so a reception belongs to its source's latest send
    before it and must carry that send's sequence number (LinkProbe) or counter value (CntToLedsAndRfm); any other
    reception, or one LinkProbe flags ``bad``, is a corrupted frame that passed the CRC and is counted as unmatched.
    """
    boots: dict[int, int] = {}
    pending: list[tuple[int, int, int]] = []  # (tick, src, key) of every send, in order
    recvs: list[tuple[int, int, int, int, bool]] = []  # (tick, src, dst, key, bad)
    lengths: set[int] = set()
    for line in lines:
        match = _LINE.match(line)
        if match is None:
            continue
        fields = dict(item.split("=") for item in match.group("fields").split())
        tick = int(fields["t"])
        kind = match.group("kind")
        key_name = "seq" if match.group("tag") == "LP" else "val"
        if kind == "BOOT":
            boots[int(match.group("mote"))] = tick
        elif kind == "SEND":
            pending.append((tick, int(fields["src"]), int(fields[key_name])))
            lengths.add(int(fields.get("len", CNT_PAYLOAD)))
        else:
            bad = fields.get("bad", "0") != "0"
            recvs.append((tick, int(fields["src"]), int(fields["dst"]), int(fields[key_name]), bad))
    if not boots:
        raise RealTossimError("the run printed no boot line: is DBG=usr1 reaching a LinkProbe/CntToLedsAndRfmLog?")
    start = max(boots.values()) + round(MARGIN_S * TICKS_PER_S)
    end = round((seconds - MARGIN_S) * TICKS_PER_S)
    sent: dict[int, int] = {}
    received: dict[tuple[int, int], int] = {}
    latest: dict[int, tuple[int, bool]] = {}  # src -> (key of its latest send, that send is in the window)
    unmatched = 0
    sends_total = 0
    index = 0
    for tick, src, dst, key, bad in recvs:
        while index < len(pending) and pending[index][0] <= tick:
            send_tick, send_src, send_key = pending[index]
            latest[send_src] = (send_key, start < send_tick < end)
            index += 1
        if bad or src not in latest or latest[src][0] != key:
            unmatched += 1
        elif latest[src][1]:
            received[(src, dst)] = received.get((src, dst), 0) + 1
    for send_tick, send_src, _ in pending:
        if start < send_tick < end:
            sent[send_src] = sent.get(send_src, 0) + 1
            sends_total += 1
    return ParsedRun(
        boots=boots,
        sent=sent,
        received=received,
        unmatched=unmatched,
        sends_total=sends_total,
        receptions_total=sum(received.values()),
        lengths=frozenset(lengths),
    )


def _check_run_arguments(seconds: float, seed: int, boot_spread: float | None) -> tuple[int, int | None]:
    if not float(seconds).is_integer() or seconds < 2 * MARGIN_S + 1:
        raise RealTossimError(f"seconds must be a whole number >= 2 (TOSSIM 1.x's -t takes integers), not {seconds!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
        raise RealTossimError(f"seed must be an int in [0, 2**31) (TOSSIM 1.x's -seed), not {seed!r}")
    if boot_spread is None:
        return int(seconds), None
    if not float(boot_spread).is_integer() or boot_spread < 0:
        raise RealTossimError(
            f"boot_spread must be a whole number of seconds >= 0 (TOSSIM 1.x's -b takes integers), not {boot_spread!r}"
        )
    return int(seconds), int(boot_spread)


def _arguments(seconds: int, seed: int, spread: int | None, nss: Path, motes: int) -> list[str]:
    boot = [] if spread is None else [f"-b={spread}"]
    return [f"-t={seconds}", *boot, f"-seed={seed}", f"-rf={nss}", str(motes)]


def _unshare() -> str:
    found = shutil.which("unshare")
    if found is None:
        raise RealTossimError("the real TOSSIM 1.x is run under 'unshare -n' (util-linux), which is not installed")
    return found


def _execute(exe: Path, arguments: list[str], dbg: str, workdir: Path, output: Path, timeout_s: float) -> float:
    """Run ``exe`` in its own network namespace; return the child's CPU seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    environment = dict(os.environ, DBG=dbg)
    with output.open("wb") as out, (workdir / "stderr.txt").open("wb") as err:
        try:
            completed = subprocess.run(
                [_unshare(), "-n", str(exe), *arguments], cwd=workdir, env=environment, stdout=out, stderr=err,
                timeout=timeout_s, check=False,
            )
        except subprocess.TimeoutExpired:
            raise RealTossimError(f"{exe} {' '.join(arguments)} did not finish within {timeout_s:.0f} s") from None
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if completed.returncode != 0:
        tail = (workdir / "stderr.txt").read_text(errors="replace")[-400:]
        raise RealTossimError(f"{exe} {' '.join(arguments)} exited with {completed.returncode}: {tail}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


_SPI = re.compile(r"^\d+: RADIO: Spi Byte event (?:handled|ending) for mote (\d+) at (\d+):(\d+):(\d+)\.(\d+)")
_SPI_TICKS = re.compile(r"^\d+: RADIO: Spi Byte event (?:handled|ending) for mote (\d+) at (\d+) ")
_SENT_BIT = re.compile(r"^\d+: RFM: Mote (\d+) sent bit (\d)")
_PREAMBLE = "111100001111000011110000"  # TOSH_MHSR_start's first three bytes, f0 f0 f0 (hpl.c)


def frames_on_air(lines: Iterable[str]) -> list[tuple[int, int, str]]:
    """Every run of bits a mote put on the air, from ``DBG=radio`` lines: (mote, duration in ticks, bits).

    A run is the mote's consecutive ``sent bit`` events 100 ticks apart; it lasts until the mote's next SPI event
    after the last bit (the event that withdraws the bit), which is how long the last bit was on the air.
    """
    events: dict[int, list[tuple[int, str]]] = {}  # mote -> its SPI events in order: (tick, sent bit or "")
    for line in lines:
        spi = _SPI.match(line)
        spi_ticks = None if spi else _SPI_TICKS.match(line)
        if spi is not None:
            hours, minutes, secs, nanos = (int(spi.group(i)) for i in range(2, 6))
            tick = ((hours * 60 + minutes) * 60 + secs) * TICKS_PER_S + nanos // 25
            events.setdefault(int(spi.group(1)), []).append((tick, ""))
        elif spi_ticks is not None:
            events.setdefault(int(spi_ticks.group(1)), []).append((int(spi_ticks.group(2)), ""))
        else:
            sent = _SENT_BIT.match(line)
            if sent is not None:
                mote_events = events[int(sent.group(1))]
                mote_events[-1] = (mote_events[-1][0], sent.group(2))
    closed: list[tuple[int, int, str]] = []
    for mote, mote_events in sorted(events.items()):
        first = -1
        bits: list[str] = []
        for tick, bit in mote_events:
            if bit:
                if not bits:
                    first = tick
                bits.append(bit)
            elif bits:
                closed.append((mote, tick - first, "".join(bits)))
                bits = []
    return closed


def measure_airtime(exe: Path, timeout_s: float = 300.0) -> dict[int, float]:
    """Air time (s) of ``exe``'s data frames per payload length, from a two-mote BER-0 run with ``DBG=radio``."""
    with tempfile.TemporaryDirectory(prefix="tossim1-air-") as tmp:
        workdir = Path(tmp)
        (workdir / "pair.nss").write_text("0:1:0.0\n1:0:0.0\n", encoding="ascii")
        output = workdir / "stdout.txt"
        _execute(exe, ["-t=1", "-b=0", "-seed=1", "-rf=pair.nss", "2"], "radio,usr1", workdir, output, timeout_s)
        with output.open(encoding="ascii", errors="replace") as handle:
            runs = frames_on_air(handle)
        with output.open(encoding="ascii", errors="replace") as handle:
            lengths = parse_output(handle, 1 + 2 * MARGIN_S).lengths
    frames = [duration for _, duration, bits in runs if bits.startswith(_PREAMBLE)]
    if not frames or len(lengths) != 1:
        raise RealTossimError(f"{exe}: the air-time run showed {len(frames)} frames of lengths {sorted(lengths)}")
    return {next(iter(lengths)): statistics.median(frames) / TICKS_PER_S}


def run_real(
    real_dir: Path, app: str, nss: Path, seconds: float, seed: int, boot_spread: float | None
) -> RealResult:
    """Run ``app`` of the real TOSSIM 1.x in ``real_dir`` on ``nss`` and count per-link frames (module docstring).

    ``boot_spread`` is TOSSIM's ``-b`` in whole seconds (0: mote i boots at tick i); None leaves it at TOSSIM's
    default (motes boot at uniform random ticks in the first 10 s).
    """
    return run_real_parsed(real_dir, app, nss, seconds, seed, boot_spread)[0]


def run_real_parsed(
    real_dir: Path, app: str, nss: Path, seconds: float, seed: int, boot_spread: float | None
) -> tuple[RealResult, ParsedRun]:
    """:func:`run_real`, and the parsed log too (boot ticks, receptions no send matches)."""
    exe = app_executable(Path(real_dir), app)
    whole_seconds, spread = _check_run_arguments(seconds, seed, boot_spread)
    topology = read_nss(Path(nss))
    airtime = measure_airtime(exe)
    timeout_s = 120.0 + 20.0 * whole_seconds * max(1.0, topology.motes / 100)
    with tempfile.TemporaryDirectory(prefix="tossim1-run-") as tmp:
        workdir = Path(tmp)
        arguments = _arguments(whole_seconds, seed, spread, _plain_nss(Path(nss), workdir), topology.motes)
        output = workdir / "stdout.txt"
        cpu_s = _execute(exe, arguments, "usr1", workdir, output, timeout_s)
        with output.open(encoding="ascii", errors="replace") as handle:
            parsed = parse_output(handle, whole_seconds)
    links = {
        (src, dst): (parsed.sent.get(src, 0), parsed.received.get((src, dst), 0)) for src, dst in topology.links
    }
    result = RealResult(
        links=links,
        sends=parsed.sends_total,
        receptions=sum(received for _, received in links.values()),
        airtime_s=airtime,
        cpu_s=cpu_s,
        sim_s=float(whole_seconds),
        false_passes=parsed.unmatched,
    )
    return result, parsed


def time_real(real_dir: Path, nss: Path, seconds: float, seed: int, boot_spread: float | None) -> float:
    """CPU seconds of the unmodified CntToLedsAndRfm (``DIR/CntToLedsAndRfm``) on ``nss`` with ``DBG=none``."""
    exe = Path(real_dir) / "CntToLedsAndRfm" / "build" / "pc" / "main.exe"
    if not exe.is_file():
        raise RealTossimError(f"no real TOSSIM 1.x build of the unmodified CntToLedsAndRfm at {exe}: see docs/tossim1.md")
    whole_seconds, spread = _check_run_arguments(seconds, seed, boot_spread)
    topology = read_nss(Path(nss))
    with tempfile.TemporaryDirectory(prefix="tossim1-time-") as tmp:
        workdir = Path(tmp)
        arguments = _arguments(whole_seconds, seed, spread, _plain_nss(Path(nss), workdir), topology.motes)
        timeout_s = 120.0 + 20.0 * whole_seconds * max(1.0, topology.motes / 100)
        return _execute(exe, arguments, "none", workdir, workdir / "stdout.txt", timeout_s)


def write_links_csv(result: RealResult, path: Path) -> None:
    """Write ``src,dst,sent,received`` for every link, sorted by (src, dst)."""
    with path.open("w", newline="", encoding="ascii") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["src", "dst", "sent", "received"])
        for (src, dst), (sent, received) in sorted(result.links.items()):
            writer.writerow([src, dst, sent, received])


def _probe_builds(real_dir: Path) -> list[str]:
    names = [PROBE_APP] + sorted(
        (path.name for path in real_dir.glob("LinkProbe-L*") if _PROBE_LENGTH.fullmatch(path.name)),
        key=lambda name: int(name.rsplit("L", 1)[1]),
    )
    return [name for name in names if (real_dir / name / "build" / "pc" / "main.exe").is_file()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--real", type=Path, required=True, help="folder holding the built TOSSIM 1.x apps")
    parser.add_argument("--app", default=PROBE_APP, help="LinkProbe, LinkProbe-L<n> or CntToLedsAndRfm")
    parser.add_argument("--nss", type=Path, help="LossyBuilder topology (.nss)")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--boot-spread", type=float, default=None, help="TOSSIM's -b (default: TOSSIM's, 10 s)")
    parser.add_argument("--csv", type=Path, help="write src,dst,sent,received here")
    parser.add_argument("--airtime", action="store_true", help="only measure the air time of every LinkProbe build")
    parser.add_argument("--time", action="store_true", help="only time the unmodified CntToLedsAndRfm (DBG=none)")
    args = parser.parse_args(argv)
    try:
        if args.airtime:
            for name in _probe_builds(args.real):
                for length, seconds in measure_airtime(app_executable(args.real, name)).items():
                    print(f"{name}: payload {length} bytes: air time {seconds * 1e3:.4f} ms")
            return 0
        if args.nss is None:
            parser.error("--nss is required unless --airtime")
        if args.time:
            cpu_s = time_real(args.real, args.nss, args.seconds, args.seed, args.boot_spread)
            motes = read_nss(args.nss).motes
            print(f"CntToLedsAndRfm, {motes} motes, {args.seconds:.0f} s, DBG=none: CPU {cpu_s:.2f} s "
                  f"({cpu_s / args.seconds:.3f} per simulated s)")
            return 0
        result = run_real(args.real, args.app, args.nss, args.seconds, args.seed, args.boot_spread)
    except MotesimError as error:
        print(f"tossim1_real: {error}", file=sys.stderr)
        return error.exit_status
    if args.csv is not None:
        write_links_csv(result, args.csv)
    print(
        f"{args.app} on {args.nss} for {result.sim_s:.0f} s, seed {args.seed}: {result.sends} sends, "
        f"{result.receptions} receptions ({result.receptions / max(1, result.sends):.3f} per send), "
        f"air time {', '.join(f'{k} B: {v * 1e3:.4f} ms' for k, v in sorted(result.airtime_s.items()))}, "
        f"CPU {result.cpu_s:.2f} s ({result.cpu_s / result.sim_s:.3f} per simulated s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

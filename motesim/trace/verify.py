"""``motesim replay --verify``: run the recorded run spec again through the experiment runner and compare.

The trace stores the run's spec (the experiment's ``RunSpec``: scenario, overrides, seed, kind; see
:mod:`motesim.trace.cli`) and the bytes of every input file. Verification writes the inputs back into a temporary
folder (keeping their relative layout), checks every value of the spec (:func:`motesim.trace.cli.read_spec`),
points the file keys at the copies, hands the run to ``rerun`` (the experiment runner's
``motesim.experiments.runner.record``, which the command passes in) with that folder as the working directory, and
compares the two traces message by message: topic, simulated log time and the exact JSON bytes. The first
difference is reported with the record and the field that differ. The final metrics are compared too.

The stored command line (``argv``) is shown by ``replay`` but never run: a crafted trace can only choose a
scenario, overrides, a seed and a kind, never where anything is written. Its inputs come only from its attachments
or packaged names: an override naming a file (``topology.file``) is refused, and the re-run reads files only inside
the temporary folder and motesim's own package (:func:`motesim.safeio.confined`), so no value a trace holds makes
motesim read ``/proc/self/environ``. A trace of an older motesim, whose spec lists a command's options instead of
a run spec, is refused with a message saying so.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any, Callable, Mapping

from motesim.errors import MotesimError
from motesim.safeio import confined, write_bytes
from motesim.trace.reader import CorruptTrace, Trace, TraceChannel, TraceError, open_trace

Rerun = Callable[[Mapping[str, Any], Path, bool], None]
"""``rerun(run, trace_out, omit_noise)``: run ``run`` (scenario, overrides, seed, kind) recording a trace at
``trace_out``; bad values raise a :class:`motesim.MotesimError`."""


@dataclass
class VerifyResult:
    """``ok`` is True when the re-run produced the same messages (and metrics); ``report`` says so in words."""

    ok: bool
    report: str
    compared: int = 0
    index: int | None = None
    original: Trace | None = None
    rerun: Trace | None = None


def rerun_spec(trace: Trace, folder: Path) -> tuple[dict[str, Any], bool]:
    """The run (scenario, overrides, seed, kind) and omit-noise flag of the trace's run spec, with its inputs
    re-created under ``folder`` and the file keys pointing at them. The spec is checked value by value
    (:func:`motesim.trace.cli.read_spec`); the stored command line itself is never run."""
    from motesim.trace.cli import read_spec

    spec = trace.spec
    if spec is None:
        raise TraceError(f"{trace.path}: the trace holds no run spec, so it cannot be re-run (was it recorded "
                         "through the Python API, or by a motesim older than the run spec?)")
    files: dict[str, Path] = {}
    for entry in trace.inputs:
        name = str(entry.get("name", ""))
        attachment = trace.attachment(name)
        if attachment is None:
            raise CorruptTrace(f"{trace.path}: the input {str(entry.get('given'))[:80]!r} is listed but its "
                               f"attachment {name[:80]!r} is missing")
        rel = PurePosixPath(name.removeprefix("input/"))
        if not name.startswith("input/") or rel.is_absolute() or ".." in rel.parts or not rel.parts \
                or "\0" in name or len(name) > 1000:
            raise CorruptTrace(f"{trace.path}: refusing the input attachment name {name[:80]!r} (it leaves the "
                               "folder)")
        target = folder / "inputs" / Path(*rel.parts)
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write_bytes(target, attachment.data, folder, "input copy")
        except OSError as exc:
            raise CorruptTrace(f"{trace.path}: cannot re-create the input {name[:80]!r}: {exc}") from None
        files[name] = target
    try:
        return read_spec(spec, files)
    except ValueError as exc:
        raise CorruptTrace(f"{trace.path}: {exc}; refusing to re-run it") from None


def verify(path: str | os.PathLike[str], rerun: Rerun) -> VerifyResult:
    """Re-run the run spec recorded in the trace at ``path`` with ``rerun`` and compare (see the module
    docstring)."""
    original = open_trace(path)
    with tempfile.TemporaryDirectory(prefix="motesim-verify-") as tmp:
        folder = Path(tmp)
        out = folder / "rerun.mcap"
        run, omit_noise = rerun_spec(original, folder)
        stdout, stderr = io.StringIO(), io.StringIO()
        cwd = os.getcwd()
        try:
            os.chdir(folder)
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr), confined(folder):
                rerun(run, out, omit_noise)
        except MotesimError as exc:  # the spec held values a run refuses: bad input, not a difference
            raise TraceError(f"{original.path}: the re-run of the trace's run spec was refused: {str(exc)[:300]}; "
                             "nothing was compared") from None
        except Exception as exc:  # noqa: BLE001 - an internal failure of the re-run is its result
            return VerifyResult(False, f"the re-run failed: {type(exc).__name__}: {str(exc)[:300]}",
                                original=original)
        finally:
            os.chdir(cwd)
        if not out.exists():
            return VerifyResult(False, "the re-run wrote no trace", original=original)
        rerun_trace = open_trace(out)
        result = compare(original, rerun_trace)
        if result.ok and original.version != rerun_trace.version:
            result.report += f" (recorded with motesim {original.version}, re-run with {rerun_trace.version})"
        return result


def compare(original: Trace, rerun: Trace) -> VerifyResult:
    """Compare two traces message by message (a truncated ``original`` is compared as far as it goes)."""
    a = list(original.messages())
    b = list(rerun.messages())
    for index, ((ca, ma), (cb, mb)) in enumerate(zip(a, b)):
        if ca.topic != cb.topic or ma.log_time != mb.log_time or ma.data != mb.data:
            return VerifyResult(False, _difference(original, rerun, index, ca, ma, cb, mb), index, index,
                                original, rerun)
    compared = min(len(a), len(b))
    if len(a) > len(b):
        ca, ma = a[len(b)]
        return VerifyResult(False, f"the re-run stops early: it wrote {len(b)} messages, the trace holds {len(a)}; "
                                   f"the first missing one is on {ca.topic} at t = {ma.log_time / 1e9:.9f} s",
                            compared, compared, original, rerun)
    if len(b) > len(a) and original.complete:
        cb, mb = b[len(a)]
        return VerifyResult(False, f"the re-run goes on: it wrote {len(b)} messages, the trace holds {len(a)}; the "
                                   f"first extra one is on {cb.topic} at t = {mb.log_time / 1e9:.9f} s",
                            compared, compared, original, rerun)
    if original.complete and original.metrics != rerun.metrics:
        diffs = _dict_diff(original.metrics or {}, rerun.metrics or {})
        return VerifyResult(False, f"the messages are identical ({compared}) but the final metrics differ: {diffs}",
                            compared, None, original, rerun)
    if not original.complete:
        return VerifyResult(True, f"the {compared} messages the incomplete trace holds are identical in the re-run "
                                  f"(which wrote {len(b)})", compared, None, original, rerun)
    topics = len({c.topic for c, _ in a})
    return VerifyResult(True, f"identical: {compared} messages on {topics} topics, and the same final metrics",
                        compared, None, original, rerun)


def _difference(original: Trace, rerun: Trace, index: int, ca: TraceChannel, ma: Any, cb: TraceChannel,
                mb: Any) -> str:
    head = f"message {index} differs"
    if ca.topic != cb.topic or ma.log_time != mb.log_time:
        return (f"{head}: the trace has {ca.topic} at t = {ma.log_time / 1e9:.9f} s, the re-run {cb.topic} at "
                f"t = {mb.log_time / 1e9:.9f} s")
    where = f"{head} ({ca.topic} at t = {ma.log_time / 1e9:.9f} s)"
    try:
        rows_a = original.decode(ca, ma)
        rows_b = rerun.decode(cb, mb)
    except TraceError:
        return f"{where}: the bytes differ"
    for row, (ra, rb) in enumerate(zip(rows_a, rows_b)):
        if ra != rb:
            diff = _dict_diff(ra, rb)
            t = ra.get("time")
            when = f", t = {t / 1e10:.9f} s" if ca.batched and type(t) is int else ""
            label = f"record {row} of the batch{when}" if ca.batched else "the message"
            return f"{where}: {label}: {diff}"
    if len(rows_a) != len(rows_b):
        return f"{where}: the trace's batch holds {len(rows_a)} records, the re-run's {len(rows_b)}"
    return f"{where}: same values, different JSON bytes"


def _dict_diff(a: dict[str, Any], b: dict[str, Any]) -> str:
    parts = []
    for key in list(a) + [k for k in b if k not in a]:
        if a.get(key, "<missing>") != b.get(key, "<missing>"):
            parts.append(f"{key}: trace {_show(a.get(key, '<missing>'))}, re-run {_show(b.get(key, '<missing>'))}")
        if len(parts) == 3:
            break
    return "; ".join(parts) or "no field differs"


def _show(value: Any) -> str:
    if isinstance(value, bytes):
        return value.hex()
    text = json.dumps(value, default=str) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 100 else text[:97] + "..."

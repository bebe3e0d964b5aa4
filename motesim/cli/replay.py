"""``motesim replay``: summarise, list, verify or draw a recorded MCAP trace."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from motesim.cli.arguments import seconds
from motesim.cli.errors import UsageError


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "replay", help="summarise, list, verify or draw a recorded MCAP trace",
        description="Look at a trace written with --trace without re-simulating: a summary (default), a readable "
                    "timeline, the field figure (--plot), or re-run the recorded command and compare (--verify). "
                    "Exit status: 0 fine, 1 the re-run differs, 2 the file is unusable or incomplete (an incomplete "
                    "file is still read as far as it goes).")
    parser.add_argument("file", type=Path, metavar="FILE.mcap", help="the trace")
    parser.add_argument("--topic", action="append", default=None, metavar="TOPIC",
                        help="only this topic (repeatable; globs such as 'radio.*' work)")
    parser.add_argument("--from", dest="start", type=seconds, default=None, metavar="SECONDS",
                        help="only events at or after this simulated time")
    parser.add_argument("--to", dest="end", type=seconds, default=None, metavar="SECONDS",
                        help="only events at or before this simulated time")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--timeline", action="store_true", help="print one readable line per event")
    mode.add_argument("--json", action="store_true", help="print one JSON object per event (topic, time, data)")
    mode.add_argument("--verify", action="store_true",
                      help="re-run the recorded command from the trace and report the first differing message")
    mode.add_argument("--plot", type=Path, default=None, metavar="OUT.png",
                      help="draw the field (final hop counts, parent arrows, obstacles, trajectory) from the trace")
    mode.add_argument("--export", type=Path, default=None, metavar="OUT.mcap",
                      help="write a copy for Foxglove's Plot panel: every bus record as one message on "
                           "/records/<topic> (mote.state -> /records/mote/state), the Foxglove topics as they are")
    parser.add_argument("--limit", type=seconds, default=None, metavar="SECONDS",
                        help="only the first SECONDS simulated seconds (from --from, else from the start), as --limit "
                             "is simulated seconds in every command")
    parser.add_argument("--max-events", type=int, default=None, metavar="N", help="print at most N events")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from motesim.trace.reader import TraceError, open_trace

    if args.start is not None and args.end is not None and args.start > args.end:
        raise UsageError(f"motesim replay: --from {args.start:g} is after --to {args.end:g}")
    if args.max_events is not None and args.max_events < 0:
        raise UsageError("motesim replay: --max-events must be a non-negative number of events")
    if args.limit is not None:
        stop = (args.start or 0.0) + args.limit
        args.end = stop if args.end is None else min(args.end, stop)
    try:
        if args.verify:
            return _verify(args)
        trace = open_trace(args.file)
        status = _show(trace, args)
    except TraceError as exc:
        raise UsageError(f"motesim replay: {exc}") from None
    if not trace.complete:
        print(f"motesim replay: warning: {trace.warning}", file=sys.stderr)
        return 2
    return status


def _show(trace: Any, args: argparse.Namespace) -> int:
    from motesim.trace.replay import format_summary, summarize, timeline

    if args.export is not None:
        from motesim.trace.export import export, refuse_link

        problem = refuse_link(args.export)
        if problem is not None:
            raise UsageError(f"motesim replay: --export {args.export}: {problem}")
        records, copied = export(trace, args.export, args.topic, args.start, args.end)
        print(f"wrote {args.export}: {records} bus records as /records/... messages, {copied} Foxglove messages")
        return 0
    if args.plot is not None:
        from motesim.plot import plot_field
        from motesim.trace.replay import field_from_trace

        if not args.plot.parent.exists():
            raise UsageError(f"motesim replay: --plot {args.plot}: the folder {args.plot.parent} does not exist")
        try:
            plot_field(field_from_trace(trace), args.plot)
        except ValueError as exc:  # matplotlib: unknown image format
            raise UsageError(f"motesim replay: --plot {args.plot}: {exc}") from None
        print(f"wrote {args.plot}")
        return 0
    if args.timeline or args.json:
        from motesim.trace.schema import dumps

        shown = 0
        if args.timeline:
            for line in timeline(trace, args.topic, args.start, args.end):
                if args.max_events is not None and shown >= args.max_events:
                    break
                print(line)
                shown += 1
        else:
            for event in trace.events(args.topic, args.start, args.end):
                if args.max_events is not None and shown >= args.max_events:
                    break
                print(dumps({"topic": event.topic, "log_time": event.log_time, "data": event.data}).decode())
                shown += 1
        return 0
    print(format_summary(summarize(trace, args.topic, args.start, args.end)))
    return 0


def _verify(args: argparse.Namespace) -> int:
    from motesim.experiments.runner import record
    from motesim.trace.verify import verify

    result = verify(args.file, record)
    original = result.original
    if original is not None and not original.complete:
        print(f"motesim replay: warning: {original.warning}", file=sys.stderr)
    print(("OK: " if result.ok else "DIFFERS: ") + result.report)
    if original is not None and not original.complete:
        return 2
    return 0 if result.ok else 1

"""``motesim replay``: summary, filters, timeline, JSON lines, the field figure and --verify."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mcap.writer import CompressionType, Writer

from motesim.cli.main import main
from motesim.trace import Trace, open_trace
from motesim.trace.replay import field_from_trace, summarize
from motesim.experiments.runner import record
from motesim.trace.verify import compare, verify


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Run ``motesim`` in-process; (status, stdout, stderr)."""
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def flood_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``motesim flood`` on a 5 x 5 grid read from an 'id x y' file, traced."""
    folder = tmp_path_factory.mktemp("replay")
    topo = folder / "topo.txt"
    topo.write_text("".join(f"{i} {5 + 10 * (i % 5)} {5 + 10 * (i // 5)}\n" for i in range(25)))
    path = folder / "flood.mcap"
    assert main(["flood", "--topology", str(topo), "--seed", "3", "--limit", "20", "--trace", str(path)]) == 0
    return path


def test_summary_lists_topics_outcomes_and_metrics(flood_trace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The summary shows the command, seed, inputs, topic counts, reception outcomes and the run's metrics."""
    status, out, _ = run_cli(capsys, "replay", str(flood_trace))
    assert status == 0
    assert "motesim flood --topology" in out and "seed      3" in out and "input/topo.txt" in out
    for word in ("radio.rx", "radio.tx", "mote.state", "/field", "radio.rx outcomes", "metrics", "coverage"):
        assert word in out
    summary = summarize(open_trace(flood_trace))
    assert summary["motes"] == 25 and summary["complete"]
    assert sum(summary["outcomes"].values()) == summary["topics"]["radio.rx"]


def test_topic_and_time_filters(flood_trace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--topic (globs too), --from and --to restrict what is counted and listed."""
    trace = open_trace(flood_trace)
    window = list(trace.events(["radio.*"], start=1.0, end=2.0))
    assert window and all(1.0 <= e.time <= 2.0 and e.topic.startswith("radio.") for e in window)
    status, out, _ = run_cli(capsys, "replay", "--topic", "radio.tx", "--from", "1", "--to", "2", str(flood_trace))
    tx = sum(1 for e in window if e.topic == "radio.tx")
    assert status == 0 and f"holding {tx} records" in out
    status, _, err = run_cli(capsys, "replay", "--from", "3", "--to", "2", str(flood_trace))
    assert status == 2 and "after --to" in err


def test_timeline_and_json_lines(flood_trace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The timeline prints one readable line per event; --json prints decodable objects."""
    status, out, _ = run_cli(capsys, "replay", "--timeline", "--topic", "mote.state", "--topic", "radio.tx",
                             "--max-events", "40", str(flood_trace))
    lines = out.splitlines()
    assert status == 0 and len(lines) == 40
    assert any("hopcount = 0" in line for line in lines) and any("sends AM 0x21" in line for line in lines)
    times = [float(line.split()[0]) for line in lines]
    assert times == sorted(times)
    status, out, _ = run_cli(capsys, "replay", "--json", "--topic", "radio.rx", "--max-events", "5", str(flood_trace))
    rows = [json.loads(line) for line in out.splitlines()]
    assert status == 0 and len(rows) == 5 and all(r["topic"] == "radio.rx" and "outcome" in r["data"] for r in rows)


def test_plot_from_the_trace_alone(flood_trace: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--plot writes a PNG; the figure's hop counts and parents are the run's final ones."""
    out = tmp_path / "field.png"
    status, text, _ = run_cli(capsys, "replay", "--plot", str(out), str(flood_trace))
    assert status == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "wrote" in text
    trace = open_trace(flood_trace)
    figure = field_from_trace(trace)
    final: dict[int, int] = {}
    for event in trace.events(["mote.state"]):
        final[event["mote"]] = event["value"]
    assert figure.hopcounts == final and len(figure.ids) == 25
    assert any(p is not None for p in figure.parents.values())


def test_verify_passes_on_an_unchanged_run(flood_trace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--verify re-runs the command from the file (topology re-created from its attachment) and finds it identical."""
    status, out, _ = run_cli(capsys, "replay", "--verify", str(flood_trace))
    assert status == 0 and out.startswith("OK: identical")


def rewrite(trace: Trace, out: Path, change: int) -> None:
    """Copy a trace record by record, altering the ``ping`` bytes of message ``change``."""
    with out.open("wb") as stream:
        writer = Writer(stream, compression=CompressionType.NONE)
        writer.start(profile=trace.profile, library=trace.library)
        for name, data in trace.metadata:
            writer.add_metadata(name, data)
        for item in trace.attachments:
            writer.add_attachment(0, item.log_time, item.name, item.media_type, item.data)
        ids = {}
        for channel in trace.channels.values():
            sid = writer.register_schema(channel.schema_name, "jsonschema", json.dumps(channel.schema).encode())
            ids[channel.id] = writer.register_channel(channel.topic, "json", sid, channel.metadata)
        for index, message in enumerate(trace.raw):
            data = message.data
            if index == change:  # a digit put in front of the first mote id, in a shared value or a column
                data = data.replace(b'"mote":[', b'"mote":[1', 1) if b'"mote":[' in data else \
                    data.replace(b'"mote":', b'"mote":1', 1)
            writer.add_message(ids[message.channel_id], message.log_time, data, message.publish_time, message.sequence)
        writer.finish()


def test_verify_fails_on_a_tampered_file(flood_trace: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """One altered message makes --verify report that message and exit 1."""
    trace = open_trace(flood_trace)
    target = next(i for i, m in enumerate(trace.raw) if trace.channel_of(m).topic == "radio.tx" and i > 10)
    tampered = tmp_path / "tampered.mcap"
    rewrite(trace, tampered, target)
    status, out, _ = run_cli(capsys, "replay", "--verify", str(tampered))
    assert status == 1 and out.startswith(f"DIFFERS: message {target} differs (radio.tx")
    assert "mote: trace" in out


def test_verify_reports_a_changed_input(flood_trace: Path, tmp_path: Path) -> None:
    """An attachment edited to another topology changes the re-run, which verify reports."""
    trace = open_trace(flood_trace)
    trace.attachments = [type(a)(a.name, a.media_type, a.data.replace(b"5 5\n", b"6 5\n", 1), a.log_time)
                         for a in trace.attachments]
    edited = tmp_path / "edited.mcap"
    rewrite(trace, edited, -1)
    result = verify(edited, record)
    assert not result.ok and "differs" in result.report


def test_compare_of_a_trace_with_itself(flood_trace: Path) -> None:
    """compare() of identical traces says identical and counts every message."""
    trace = open_trace(flood_trace)
    result = compare(trace, trace)
    assert result.ok and result.compared == len(trace.raw)


def test_replay_plot_draws_the_runs_routing_path_and_lengths(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim replay --plot` of a `motesim run` trace draws the run's reversed routing path (from the robot's
    start, so its length is the run's l_r) under the run's title with l_t and l_r."""
    from importlib import resources

    from motesim.mission.metrics import polyline_length

    shipped = Path(str(resources.files("motesim.testing") / "data" / "seed-run.mcap"))
    trace = open_trace(shipped)
    figure = field_from_trace(trace)
    metrics = trace.metrics or {}
    assert figure.routing_path[0] == figure.trajectory[0]
    assert polyline_length([(0, x, y) for x, y in figure.routing_path]) == pytest.approx(metrics["l_r"])
    assert figure.title == f"rect-grid (seed 1): l_t = {metrics['l_t']:.0f} ft, l_r = {metrics['l_r']:.0f} ft"
    status, _, _ = run_cli(capsys, "replay", "--plot", str(tmp_path / "f.png"), str(shipped))
    assert status == 0 and (tmp_path / "f.png").is_file()


def test_replay_limit_is_simulated_seconds_like_every_command(flood_trace: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """`motesim replay --timeline --limit 2` shows the first 2 simulated seconds (as --limit means in flood and
    shell); `--max-events 3` prints three lines."""
    status, out, _ = run_cli(capsys, "replay", "--timeline", "--limit", "2", str(flood_trace))
    times = [float(line.split()[0]) for line in out.splitlines()]
    assert status == 0 and times and max(times) <= 2.0
    status, out, _ = run_cli(capsys, "replay", "--timeline", "--from", "1", "--limit", "0.5", str(flood_trace))
    times = [float(line.split()[0]) for line in out.splitlines()]
    assert status == 0 and times and 1.0 <= min(times) and max(times) <= 1.5
    status, out, _ = run_cli(capsys, "replay", "--timeline", "--max-events", "3", str(flood_trace))
    assert status == 0 and len(out.splitlines()) == 3

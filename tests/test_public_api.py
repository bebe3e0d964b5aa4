"""The curated public API of ``motesim`` is pinned: additions and removals are deliberate."""

from __future__ import annotations

import motesim

PUBLIC = {
    "AM_BROADCAST_ADDR", "CC2420", "EBUSY", "ECANCEL", "ENOACK", "EOFF", "ESIZE", "FAIL", "MICA", "SUCCESS",
    "TICKS_PER_SECOND", "Component", "Configuration", "EmpiricalChannel", "Interface", "Kernel", "Message", "Mote",
    "MotesimError", "Priority", "RadioProfile", "Simulation", "SimulationError", "Status", "Topology", "TopologyError",
    "UnitDiskChannel", "Wiring", "WiringError", "__version__", "disturbed_grid", "grid", "seconds_to_ticks",
    "ticks_to_seconds", "uniform_random",
}


def test_public_names_are_exactly_the_pinned_set() -> None:
    """motesim.__all__ lists exactly the pinned names and each of them exists."""
    assert set(motesim.__all__) == PUBLIC
    for name in PUBLIC:
        assert hasattr(motesim, name), name


def test_package_is_typed() -> None:
    """The package ships a py.typed marker (PEP 561)."""
    from importlib import resources

    assert (resources.files("motesim") / "py.typed").is_file()


def test_trace_public_api_is_pinned() -> None:
    """motesim.trace exports exactly the recorder, the reader and their errors."""
    import motesim.trace

    assert sorted(motesim.trace.__all__) == ["CorruptTrace", "EmptyTrace", "ForeignTrace", "NotMcap", "Recorder",
                                             "Trace", "TraceError", "TraceEvent", "TraceWriteError", "open_trace"]
    assert all(hasattr(motesim.trace, name) for name in motesim.trace.__all__)

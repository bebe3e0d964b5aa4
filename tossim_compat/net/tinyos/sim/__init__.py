"""``net.tinyos.sim``: TinyViz's Java classes. Those that exist only inside TinyViz's GUI and plug-ins (sensor
models, attributes drawn by the GUI) raise :class:`~tossim_compat.tython_events.TythonNotSupported` naming
themselves."""

from typing import Any

from tossim_compat.tython_events import TythonNotSupported


def _tinyviz_only(name: str, why: str) -> type:
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        raise TythonNotSupported(f"net.tinyos.sim.{name}", why)
    return type(name, (), {"__init__": __init__, "__doc__": f"TinyViz's {name}: {why}."})


_SENSOR = "it belongs to TinyViz's SensorModelPlugin; use comm.setADCValue or a SimObject with a temperature"
SensorAttribute = _tinyviz_only("SensorAttribute", _SENSOR)
LinearSensorModel = _tinyviz_only("LinearSensorModel", _SENSOR)
SensorModel = _tinyviz_only("SensorModel", _SENSOR)
MoteLabelAttribute = _tinyviz_only("MoteLabelAttribute", "it is drawn by TinyViz's GUI; use motes[i].setLabel")
TinyViz = _tinyviz_only("TinyViz", "motesim has no GUI (motesim replay draws traces)")
SimDriver = _tinyviz_only("SimDriver", "motesim's session is tossim_compat.simcore.current")

__all__ = ["LinearSensorModel", "MoteLabelAttribute", "SensorAttribute", "SensorModel", "SimDriver", "TinyViz"]

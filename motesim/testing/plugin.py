"""motesim's pytest plugin (entry point ``pytest11``): fixtures for testing rule files and firmware.

* ``rule_mote(*sources, overrides=None, robot=False, sensors=None, seed=0)`` -> :class:`~motesim.testing.harness.RuleMote`
  (one mote; ``sources`` are stems of rules/*.rules such as ``"wavefront"``, paths, or inline rule text);
* ``rule_network(*sources, topology=..., channel=None, overrides=None, sensors=None, seed=0)`` -> :class:`RuleNetwork`
  (``sensors`` for every mote, ``{"temperature": 20.0}``, or per mote, ``{3: {"temperature": 95.0}}``).

Times the harness reports (firings, sends, send outcomes) are seconds.

Importing this module is cheap: the simulator is imported when a fixture is first used.
"""

from __future__ import annotations

from typing import Any, Callable

import pytest


@pytest.fixture
def rule_mote(tmp_path: Any) -> Callable[..., Any]:
    """Factory: load rule files onto one mote, booted and ready for ``receive``/``owner``/``run``/assertions."""

    def make(*sources: Any, overrides: Any = None, robot: bool = False, sensors: Any = None, seed: int = 0,
             boot: bool = True, devices: Any = None) -> Any:
        from motesim.testing.harness import RuleMote, program_from

        mote = RuleMote(program_from(sources, overrides, tmp_path), robot=robot, seed=seed, sensors=sensors,
                        devices=devices)
        return mote.boot() if boot else mote

    return make


@pytest.fixture
def rule_network(tmp_path: Any) -> Callable[..., Any]:
    """Factory: load rule files onto every mote of a small topology (default a 3 x 3 grid at 10 ft, unit disk)."""

    def make(*sources: Any, topology: Any = None, channel: Any = None, overrides: Any = None, sensors: Any = None,
             seed: int = 0) -> Any:
        from motesim.testing.harness import RuleNetwork, program_from
        from motesim.topology import grid

        return RuleNetwork(program_from(sources, overrides, tmp_path), topology if topology is not None else grid(3, 3),
                           channel, seed, sensors)

    return make

"""mypy follows firmware/ and rules/ into motesim.firmware / motesim.rules: their imports are typed, not Any."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_in_tree_links_point_at_the_top_level_homes():
    """motesim/firmware and motesim/rules are links to the top-level folders, the one copy of each."""
    for name in ("firmware", "rules"):
        link = ROOT / "motesim" / name
        assert link.is_symlink() and link.resolve() == (ROOT / name).resolve(), link


def test_mypy_types_motesim_firmware_imports(tmp_path):
    """A firmware function's signature is revealed as declared, and misusing it is a mypy error."""
    probe = tmp_path / "probe.py"
    probe.write_text("from motesim.firmware.rule_sensor import sensor_program\n"
                     "from motesim.firmware.tinyos2 import BlinkAppC\n"
                     "reveal_type(sensor_program)\n"
                     "reveal_type(BlinkAppC())\n"
                     "sensor_program(pull='yes')\n")
    done = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                           "--follow-imports=silent", str(probe)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    out = done.stdout
    assert "def (pull: builtins.bool =" in out or "def (pull: bool =" in out, out
    assert '"motesim.firmware.tinyos2.BlinkAppC"' in out, out
    assert 'Argument "pull" to "sensor_program" has incompatible type "str"; expected "bool"' in out, out
    assert done.returncode == 1

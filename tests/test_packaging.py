"""The installed import names: firmware/ and rules/ install as motesim.firmware and motesim.rules, never as the
top-level packages ``firmware`` and ``rules`` (``rules`` is django-rules' import name)."""
import importlib.metadata
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_no_top_level_rules_or_firmware_in_the_package_list():
    """Every listed package is motesim or tossim_compat (or beneath them), and firmware/ and rules/ are mapped
    into motesim."""
    assert {p.split(".")[0] for p in SETUPTOOLS["packages"]} == {"motesim", "tossim_compat"}
    assert SETUPTOOLS["package-dir"]["motesim.firmware"] == "firmware"
    assert SETUPTOOLS["package-dir"]["motesim.rules"] == "rules"


def test_the_package_list_covers_every_folder():
    """The explicit package list (needed for the mapping) names every folder, so nothing is left
    out of the wheel when a subpackage is added."""
    roots = {"motesim": ROOT / "motesim", "tossim_compat": ROOT / "tossim_compat", "motesim.firmware": ROOT / "firmware",
             "motesim.rules": ROOT / "rules"}
    folders = {}
    for name, top in roots.items():  # the mapped folders' subfolders (rules/protocols) are packages too
        for folder in [top, *top.rglob("*")]:
            if folder.is_dir() and "__pycache__" not in folder.parts and any(folder.iterdir()):
                folders[".".join((name, *folder.relative_to(top).parts))] = folder
    assert sorted(SETUPTOOLS["packages"]) == sorted(folders)


def test_the_installed_distribution_provides_only_motesim_and_tossim_compat():
    """The installed distribution's top-level import names are motesim and tossim_compat."""
    provided = {name for name, dists in importlib.metadata.packages_distributions().items() if "motesim" in dists}
    assert provided == {"motesim", "tossim_compat"}


def test_motesim_rules_and_firmware_import_outside_the_checkout(tmp_path):
    """From a folder outside the checkout, motesim.firmware and motesim.rules import (the rule files found through
    motesim.rules), and neither ``firmware`` nor ``rules`` comes from motesim."""
    code = """
import importlib.util, sys
from importlib import resources
from pathlib import Path
import motesim.firmware.wavefront, motesim.firmware.rule_sensor, motesim.rules
from motesim.lang import paper_rules
assert all(p.is_file() for p in paper_rules("wavefront", "pull", "robot", "escape"))
assert (resources.files("motesim.rules") / "wavefront.rules").is_file()
for name in ("rules", "firmware"):
    spec = importlib.util.find_spec(name)
    assert spec is None or not Path(str(spec.origin)).resolve().is_relative_to(sys.argv[1]), spec
print("ok")
"""
    done = subprocess.run([sys.executable, "-c", code, str(ROOT)], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr

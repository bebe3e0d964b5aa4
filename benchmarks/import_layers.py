"""Import layers: the contract in pyproject.toml, checked with import-linter, and the arrows and cycles counted.

    python benchmarks/import_layers.py            # upward arrows and import cycles, by the contract's layers
    python benchmarks/import_layers.py --lint     # run import-linter's contracts (what tests/test_layers.py does)

The code is checked as it installs: ``firmware/`` and ``rules/`` become ``motesim.firmware`` and ``motesim.rules``
through ``[tool.setuptools] package-dir``, which import-linter (through grimp) cannot follow in the source tree. So
the packages' ``.py`` files are copied into a temporary directory in their installed layout and the graph is built
there, in a child process whose ``sys.path`` starts with that directory.

An *upward arrow* is a direct import from a module in one layer of the contract to a module in a higher one, or
between two siblings of an independent (``|``) layer; each importing and imported module pair counts once. Imports
under ``if TYPE_CHECKING:`` are counted apart (``type-only``): the contract leaves them out, since annotations do not
run. A *cycle* is a strongly connected component of the module graph with more than one module (and a *package
cycle* one of the graph of the contract's layer members).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent


def _config() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def assemble(dest: Path) -> None:
    """Copy every package's ``.py`` files into ``dest`` in their installed layout (``package-dir`` applied)."""
    setuptools = _config()["tool"]["setuptools"]
    package_dir: dict[str, str] = setuptools.get("package-dir", {})
    for package in setuptools["packages"]:
        source = None
        for prefix in sorted((p for p in package_dir if p), key=len, reverse=True):
            if package == prefix or package.startswith(prefix + "."):
                source = Path(package_dir[prefix], *package[len(prefix) + 1:].split(".") if package != prefix else ())
                break
        if source is None:
            source = Path(package_dir.get("", "."), *package.split("."))
        target = dest.joinpath(*package.split("."))
        target.mkdir(parents=True, exist_ok=True)
        for file in (ROOT / source).glob("*.py"):
            shutil.copyfile(file, target / file.name)


def _child(directory: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(directory))
    return subprocess.run([sys.executable, *args], cwd=directory, env=env, capture_output=True, text=True,
                          timeout=300)


def lint(edit: Callable[[Path], None] | None = None) -> subprocess.CompletedProcess[str]:
    """Run import-linter's contracts from pyproject.toml over the assembled tree (``edit`` may change the copy
    first); the report is in ``stdout``, the return code 0 when every contract is kept."""
    with tempfile.TemporaryDirectory(prefix="motesim-layers-") as tmp:
        directory = Path(tmp)
        assemble(directory)
        if edit is not None:
            edit(directory)
        shutil.copyfile(ROOT / "pyproject.toml", directory / "pyproject.toml")
        return _child(directory, "-c", "import sys; from importlinter.cli import lint_imports_command; "
                      "sys.exit(lint_imports_command(['pyproject.toml', '--no-cache']))")


def layers() -> list[tuple[list[str], bool]]:
    """The contract's layers from the bottom up: (members, independent)."""
    contract = next(c for c in _config()["tool"]["importlinter"]["contracts"] if c["type"] == "layers")
    result = []
    for layer in reversed(contract["layers"]):
        independent = ":" not in layer
        result.append(([m.strip().strip("()") for m in layer.replace(":", "|").split("|")], independent))
    return result


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def measure_inside(verbose: bool) -> None:
    """In the child: build the graph and print arrows and cycles."""
    import grimp

    roots = _config()["tool"]["importlinter"]["root_packages"]
    place: dict[str, tuple[int, str, bool]] = {}
    for level, (members, independent) in enumerate(layers()):
        for member in members:
            place[member] = (level, member, independent)

    def where(module: str) -> tuple[int, str, bool] | None:
        parts = module.split(".")
        for n in range(len(parts), 0, -1):
            if ".".join(parts[:n]) in place:
                return place[".".join(parts[:n])]
        return None

    def edges(graph: grimp.ImportGraph) -> dict[str, set[str]]:
        return {m: set(graph.find_modules_directly_imported_by(m)) for m in graph.modules}

    every = edges(grimp.build_graph(*roots, cache_dir=None))
    runtime = edges(grimp.build_graph(*roots, cache_dir=None, exclude_type_checking_imports=True))
    unplaced = sorted(m for m in every if where(m) is None)

    def upward(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
        found = []
        for a, targets in graph.items():
            for b in targets:
                pa, pb = where(a), where(b)
                if pa is None or pb is None:
                    continue
                if pa[0] < pb[0] or (pa[0] == pb[0] and pa[2] and pa[1] != pb[1]):
                    found.append((a, b))
        return sorted(found)

    def members(graph: dict[str, set[str]]) -> dict[str, set[str]]:
        result: dict[str, set[str]] = {}
        for a, targets in graph.items():
            pa = where(a)
            for b in targets:
                pb = where(b)
                if pa and pb and pa[1] != pb[1]:
                    result.setdefault(pa[1], set()).add(pb[1])
        return result

    up_runtime = upward(runtime)
    type_only = sorted(set(upward(every)) - set(up_runtime))
    cycles = _strongly_connected(runtime)
    typed_cycles = _strongly_connected(every)
    package_cycles = _strongly_connected(members(runtime))
    print(f"modules {len(every)}, not in a layer: {', '.join(unplaced) or 'none'}")
    print(f"upward arrows {len(up_runtime)} (and {len(type_only)} type-only)")
    print(f"import cycles {len(cycles)} (largest {max(map(len, cycles), default=0)} modules), "
          f"package cycles {len(package_cycles)}; with type-only imports {len(typed_cycles)} "
          f"(largest {max(map(len, typed_cycles), default=0)})")
    if verbose:
        for a, b in up_runtime:
            print(f"  up: {a} -> {b}")
        for a, b in type_only:
            print(f"  type-only up: {a} -> {b}")
        for c in cycles:
            print(f"  cycle: {' '.join(c)}")
        for c in typed_cycles:
            if c not in cycles:
                print(f"  cycle with type-only imports: {' '.join(c)}")
        for c in package_cycles:
            print(f"  package cycle: {' '.join(c)}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lint", action="store_true", help="run import-linter's contracts")
    parser.add_argument("-v", "--verbose", action="store_true", help="list every arrow and cycle")
    parser.add_argument("--inside", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.inside:
        measure_inside(args.verbose)
        return 0
    if args.lint:
        done = lint()
        print(done.stdout + done.stderr, end="")
        return done.returncode
    with tempfile.TemporaryDirectory(prefix="motesim-layers-") as tmp:
        directory = Path(tmp)
        assemble(directory)
        done = _child(directory, str(Path(__file__).resolve()), "--inside", tmp, *(["-v"] if args.verbose else []))
    print(done.stdout + done.stderr, end="")
    return done.returncode


if __name__ == "__main__":
    sys.exit(main())

"""The README's examples hold: its commands parse, its files exist, its snippets compile, and it stays short."""

from __future__ import annotations

import functools
import re
import shlex
from pathlib import Path
from typing import Any

import pytest

from motesim.cli.main import build_parser
from motesim.lang import load_program
from motesim.scenarios import packaged

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()
BLOCKS = re.findall(r"```(\w*)\n(.*?)```", README, re.S)
MAX_LINES = 160


@functools.cache
def _parser() -> Any:
    return build_parser()


def _section(title: str) -> str:
    return README.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def _commands() -> list[list[str]]:
    """Every ``motesim ...`` command line of the README: shell blocks' lines and inline code, without comments."""
    lines = [line for lang, body in BLOCKS if lang == "sh" for line in body.splitlines()]
    lines += re.findall(r"`(motesim [^`]+)`", README)
    commands = []
    for line in lines:
        words = shlex.split(line, comments=True)
        if words and words[0] == "motesim" and not (len(words) > 1 and words[1].isupper()):  # not `motesim COMMAND`
            commands.append(words)
    return commands


def test_the_readme_is_short() -> None:
    """The README stays a front page: at most 160 lines."""
    assert len(README.splitlines()) <= MAX_LINES


def test_the_setup_commands_are_what_ci_runs() -> None:
    """The test command's install and test steps are those of .ci/run, and the main job installs and runs
    ``motesim run`` in a fresh virtual environment."""
    main_job, tests = (body.strip() for lang, body in BLOCKS[:2])
    assert main_job == "python3 -m venv .venv && . .venv/bin/activate && pip install -e . && motesim run"
    steps = [shlex.split(step) for step in tests.split("&&")]
    assert steps[0] == ["python3", "-m", "venv", ".venv"] and steps[1] == [".", ".venv/bin/activate"]
    ci = [shlex.split(line, comments=True) for line in (REPO / ".ci" / "run").read_text().splitlines()]
    ci_install = [[w for w in line[2:] if w != "--quiet"] for line in ci if line[:4] == ["python", "-m", "pip", "install"]]
    assert steps[2] in ci_install
    assert ci[-1] == steps[3] == ["python", "-m", "pytest"]


@pytest.mark.parametrize("words", _commands(), ids=lambda words: " ".join(words)[:60])
def test_each_motesim_command_parses(words: list[str]) -> None:
    """Every ``motesim`` command the README shows is accepted by the command line's parser, values checked, and
    names a shipped scenario where it names one."""
    args = _parser().parse_args(words[1:])
    scenario = getattr(args, "scenario", None)
    if isinstance(scenario, str) and not scenario.endswith(".toml"):
        assert scenario in packaged()


def test_the_readme_names_only_files_that_exist() -> None:
    """Every repository path the README names in code (docs pages, shipped files, folders) exists."""
    paths = set(re.findall(r"`((?:docs|rules|motesim|tests|benchmarks|firmware|tossim_compat)/[\w./-]*)`", README))
    assert {"docs/architecture.md", "docs/performance.md", "docs/robustness.md"} <= paths
    assert sorted(p for p in paths if "*" not in p and not (REPO / p).exists()) == []


def test_the_python_snippets_compile() -> None:
    """Each Python block of the README is valid Python."""
    snippets = [body for lang, body in BLOCKS if lang == "python"]
    assert len(snippets) >= 4
    for snippet in snippets:
        compile(snippet, "README.md", "exec")


def test_the_rule_file_example_checks_clean(tmp_path: Path) -> None:
    """The README's rule file, saved as lazy.rules, loads and checks with its imports of the shipped files."""
    text = _section("A rule file").split("```\n", 1)[1].split("```", 1)[0]
    (tmp_path / "lazy.rules").write_text(text)
    program = load_program([tmp_path / "lazy.rules"])
    assert {"LazyPull", "Push", "Propagate"} <= set(program.rule_names)


def test_the_pytest_example_passes(rule_mote: Any) -> None:
    """The README's rule test, run with the plugin's own fixture, passes."""
    snippet = _section("A pytest test of a rule file").split("```python\n", 1)[1].split("```", 1)[0]
    namespace: dict[str, Any] = {}
    exec(compile(snippet, "README.md", "exec"), namespace)
    tests = [value for name, value in namespace.items() if name.startswith("test_")]
    assert len(tests) == 1
    tests[0](rule_mote)


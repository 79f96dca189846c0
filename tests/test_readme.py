"""The README's Python examples run as written, and its Quick start is what CI runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_examples_run(index, capsys):
    exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})
    capsys.readouterr()


def test_quick_start_is_two_commands_and_ci_runs_them():
    text = README.read_text(encoding="utf-8")
    block = re.search(r"## Quick start\n+```\n(.*?)```", text, flags=re.S).group(1)
    commands = [line for line in block.splitlines() if line.strip()]
    assert len(commands) == 2
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    for command in commands:
        assert command in ci


def test_the_avr_packages_are_named_alike_by_the_readme_ci_and_the_code():
    # the README's one line, .ci/run's install and the one-line error a user without them gets
    from pendsim import avr

    text = README.read_text(encoding="utf-8")
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert f"sudo apt-get install -y {avr.PACKAGES}`" in text
    assert f"apt-get update && apt-get install -y {avr.PACKAGES}\n" in ci

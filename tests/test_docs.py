"""The docs stand on their own and say what the code does: every link and path they give
resolves inside the repository, every dotted name imports, and each rig's parameter table in
docs/rigs.md is its Params."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

from pendsim import rigs
from pendsim.assets import model_path

ROOT = Path(__file__).resolve().parent.parent
DOCS = sorted([ROOT / "README.md", ROOT / "models" / "README.md", *(ROOT / "docs").glob("*.md")])
XML = sorted((ROOT / "models").glob("*.xml"))
# Paths a doc may name that are not in the repository: what pendsim writes, and its caller's.
NOT_IN_REPO = ("out/", "DIR/", ".venv/", "rig.csv")
# A path: segments of file names, starting at a folder of the repository (or ``..``), or
# ending in a file of a kind the repository holds; formulas such as K/R or units such as N/V
# are neither.
TOP = r"(?:\.\.|models|pendsim|controllers|scripts|tests|docs|common|\.ci)"
FILE = r"[\w.<>-]+\.(?:py|xml|md|png|csv|toml|json|mp4|txt|c|h)"
PATH = re.compile(
    rf"(?<![\w./-])({TOP}/(?:[\w.<>-]+/)*(?:{FILE}|[\w<>-]+/?)?|(?:[\w.<>-]+/)+{FILE})"
)
DOTTED = re.compile(r"(?<![\w./-])((?:pendsim|controllers)(?:\.\w+)+)")


def _header(path: Path) -> str:
    return re.match(r"\s*<!--(.*?)-->", path.read_text(encoding="utf-8"), flags=re.S).group(1)


def _texts():
    for path in DOCS:
        yield path, path.read_text(encoding="utf-8")
    for path in XML:
        yield path, _header(path)


def _expand(target: str) -> list[str]:
    # `pendsim/rigs/<rig>/params.py` stands for every rig's
    if "<rig>" in target or "<system>" in target:
        return [target.replace("<rig>", r).replace("<system>", r) for r in rigs.RIGS]
    return [target]


def _resolves(target: str, base: Path) -> bool:
    target, _, anchor = target.partition("#")
    for candidate in (base / target, ROOT / target):
        inside = candidate.resolve().is_relative_to(ROOT)
        if inside and candidate.exists():
            if anchor and candidate.suffix == ".md":
                headings = re.findall(r"^#+ (.+)$", candidate.read_text(encoding="utf-8"), re.M)
                return anchor in {h.strip().lower().replace(" ", "-") for h in headings}
            return True
    return False


def _references(text: str) -> set[str]:
    links = set(re.findall(r"\]\(([^)\s]+)\)", text))
    paths = {p.rstrip(".,;:") for p in PATH.findall(text)}
    found = set()
    for target in links | paths:
        if re.match(r"[a-z]+://", target) or target.startswith(("#", "mailto:")):
            continue
        if target.startswith(NOT_IN_REPO) or ("/" not in target and "#" not in target):
            continue
        if re.fullmatch(r"pendsim/[\w<>]+-[\w<>]+-v\d+", target):  # a Gymnasium ID
            continue
        found.add(target)
    return found


@pytest.mark.parametrize("path", [*DOCS, *XML], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_and_path_resolves_inside_the_repository(path):
    text = path.read_text(encoding="utf-8") if path.suffix == ".md" else _header(path)
    assert "../shared" not in text
    assert "shared/spec" not in text
    missing = [
        target
        for reference in sorted(_references(text))
        for target in _expand(reference)
        if not _resolves(target, path.parent)
    ]
    assert not missing, missing


def test_the_link_check_catches_a_broken_link():
    # the check above must be able to fail
    text = "see [the sheet](../shared/spec/systems.md) and `pendsim/rigs/nope.py`"
    assert _references(text) == {"../shared/spec/systems.md", "pendsim/rigs/nope.py"}
    assert not any(_resolves(t, ROOT) for t in _references(text))
    assert _resolves("docs/rigs.md#cartpole", ROOT)
    assert not _resolves("docs/rigs.md#no-such-rig", ROOT)


@pytest.mark.parametrize("path", [*DOCS, *XML], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_dotted_name_the_docs_give_exists(path):
    text = path.read_text(encoding="utf-8") if path.suffix == ".md" else _header(path)
    missing = []
    for name in sorted(set(DOTTED.findall(text))):
        parts = name.split(".")
        for split in range(len(parts), 0, -1):
            try:
                value = importlib.import_module(".".join(parts[:split]))
            except ImportError:
                continue
            try:
                for attribute in parts[split:]:
                    value = getattr(value, attribute)
            except AttributeError:
                missing.append(name)
            break
        else:
            missing.append(name)
    assert not missing, missing


def _parameter_table(system: str) -> list[tuple[str, str, str]]:
    text = (ROOT / "docs" / "rigs.md").read_text(encoding="utf-8")
    section = text.split(f"\n## {system}\n", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| `(\w+)` \| ([^|]*) \| ([^|]*) \|", section, flags=re.M)
    return [(name, value.strip(), unit.strip()) for name, value, unit in rows]


@pytest.mark.parametrize("system", list(rigs.RIGS))
def test_the_parameter_sheet_in_docs_is_the_rigs_params(system):
    params = rigs.get(system).Params()
    expected = [(name, str(value), unit) for name, value, unit, _ in params.table()]
    assert _parameter_table(system) == expected


@pytest.mark.parametrize("system", list(rigs.RIGS))
def test_every_rig_has_its_section_model_and_header(system):
    text = (ROOT / "docs" / "rigs.md").read_text(encoding="utf-8")
    assert f"\n## {system}\n" in text
    header = _header(model_path(f"{system}.xml"))
    for fact in ("State, MuJoCo order", "Actuator", "Sensors", "Inertias", "docs/rigs.md"):
        assert fact in header, fact


def _named_rows(section: str, header: str) -> set[str]:
    # the first column of the two-column tables headed ``| header | what |``
    names = set()
    for table in section.split(f"| {header} | what |\n|---|---|\n")[1:]:
        for line in table.splitlines():
            match = re.match(r"^\| `(\w+)` \| [^|]+ \|$", line)
            if not match:
                break
            names.add(match.group(1))
    return names


@pytest.mark.parametrize("system", list(rigs.RIGS))
def test_the_design_and_scenario_tables_are_the_rigs_own(system):
    from pendsim.designs import designs_for

    text = (ROOT / "docs" / "rigs.md").read_text(encoding="utf-8")
    section = text.split(f"\n## {system}\n", 1)[1].split("\n## ", 1)[0]
    assert _named_rows(section, "name") == set(designs_for(system))
    assert _named_rows(section, "scenario") == {s.name for s in rigs.get(system).scenarios}


def test_the_swingup_table_names_every_shipped_plan():

    text = (ROOT / "docs" / "swingups.md").read_text(encoding="utf-8")
    for system in rigs.RIGS:
        row = re.search(rf"^\| `{system}` \| (.*?) \| (.*?) \|", text, flags=re.M)
        assert row is not None, system
        named = set(re.findall(r"`([\w-]+)`", row.group(1)))
        assert named == {s.name for s in rigs.get(system).plans}
        # each horizon once, in the order the rig declares its plans
        horizons = dict.fromkeys(f"{s.horizon:g} s" for s in rigs.get(system).plans)
        assert row.group(2) == ", ".join(horizons)

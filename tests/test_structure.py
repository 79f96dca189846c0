"""The layout holds: no import cycles, leaf helpers import nothing of pendsim, controllers/
never sees MuJoCo, every rig is one folder with the same parts, and the CLI starts light."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

from pendsim import systems

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("pendsim", "controllers")
# Small modules anything may import: they import nothing else of pendsim.
LEAVES = ("pendsim.files", "pendsim.mjstate", "pendsim.encoders", "controllers.angles")
RIG_MODULES = ("params", "model", "analytic", "designs", "scenarios", "task")
HEAVY = ("mujoco", "control", "dm_control", "sympy", "scipy", "matplotlib", "shimmy")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {
        _module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))
    }


def _imports(path: Path, known: set[str]) -> set[str]:
    """Every module of ``known`` that ``path`` imports, at any depth of the file (a cycle
    dodged by an import inside a function is still a cycle)."""
    package = _module_name(path) if path.name == "__init__.py" else _module_name(path.parent)
    return _imports_in(path.read_text(encoding="utf-8"), package, known)


def _imports_in(text: str, package: str, known: set[str]) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1])
                base = f"{base}.{node.module}" if node.module else base
            names = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for name in names:
            # the deepest known module the name refers to (pendsim.systems.cartpole.RIG ->
            # pendsim.systems.cartpole)
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name:
                found.add(name)
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    graph = {}
    for name, path in modules.items():
        edges = _imports(path, known) - {name}
        # `from pendsim import systems` names pendsim.systems, not the package's __init__
        if any(e.startswith("pendsim.") for e in edges):
            edges.discard("pendsim")
        if any(e.startswith("controllers.") for e in edges):
            edges.discard("controllers")
        graph[name] = edges
    return graph


def _find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append([*path[path.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return cycles


def test_the_import_graph_has_no_cycle():
    cycles = _find_cycles(_graph())
    assert not cycles, " ; ".join(" -> ".join(c) for c in cycles)


def test_the_cycle_check_finds_a_cycle():
    # the check above must be able to fail: a function-level import back into its importer
    # (the output → plots → output circle this layout removed) is a cycle
    source = "def f():\n    from pendsim import output\n"
    edges = _imports_in(source, "pendsim", set(_modules()))
    assert "pendsim.output" in edges
    graph = _graph()
    graph["pendsim.files"] = graph["pendsim.files"] | {"pendsim.output"}
    assert _find_cycles(graph)


@pytest.mark.parametrize("leaf", LEAVES)
def test_leaf_helpers_import_nothing_else_of_pendsim(leaf):
    edges = _graph()[leaf]
    assert not {e for e in edges if e.startswith("pendsim")}, edges
    assert edges <= {"controllers.exceptions"}, edges


def test_controllers_never_imports_mujoco_or_pendsim():
    for path in (ROOT / "controllers").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            for name in names:
                root = name.split(".")[0]
                assert root not in {"mujoco", "dm_control", "pendsim"}, f"{path.name}: {name}"


def test_every_rig_is_one_folder_with_the_same_parts():
    folders = sorted(
        p.name
        for p in (ROOT / "pendsim" / "systems").iterdir()
        if p.is_dir() and not p.name.startswith("_") and (p / "__init__.py").is_file()
    )
    assert folders == sorted(systems.SYSTEMS)
    # beside the rig folders only shared, private modules: no rig lives outside its folder
    loose = [
        p.name
        for p in (ROOT / "pendsim" / "systems").glob("*.py")
        if p.name != "__init__.py" and not p.name.startswith("_")
    ]
    assert not loose, loose
    for name, module in systems.SYSTEMS.items():
        for part in RIG_MODULES:
            assert (ROOT / "pendsim" / "systems" / name / f"{part}.py").is_file(), (name, part)
        assert module.RIG.name == module.NAME == name
        assert (ROOT / "models" / f"{name}.xml").is_file()


def _loaded_after(code: str) -> list[str]:
    loaded = f"sorted(m for m in {HEAVY!r} if m in sys.modules)"
    probe = f"import sys, json\n{code}\nprint(json.dumps({loaded}))"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "code",
    [
        "import pendsim",
        "import pendsim.cli",
        "from pendsim.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass",
        "from pendsim.cli import main\nmain(['params', 'cartpole'])",
        "import controllers.laws",
    ],
    ids=["import", "import-cli", "help", "params", "laws"],
)
def test_the_light_paths_load_no_heavy_library(code):
    # What keeps `pendsim --help` and `pendsim params` quick (their whole-process times are
    # measured outside the test suite, never by a timed test): none of MuJoCo,
    # python-control, dm_control, sympy, scipy or matplotlib is imported on the way.
    assert _loaded_after(code) == []

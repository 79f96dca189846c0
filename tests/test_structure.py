"""The layout holds: no import cycles (and none hidden behind importlib), leaf helpers import
nothing of pendsim, controllers/ never sees MuJoCo, a rig folder declares and is never imported
by what runs it, every rig is one folder with the same parts, no module grows past 500 lines,
one name for the rig, the CLI starts light, and the lint and the type checker (pinned in the
test extra, configured in pyproject.toml) find nothing."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

from pendsim import rigs

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("pendsim", "controllers")
# Small modules anything may import: they import nothing else of pendsim.
LEAVES = ("pendsim.files", "pendsim.mjstate", "pendsim.encoders", "controllers.angles")
RIG_MODULES = ("params", "model", "analytic", "designs", "scenarios")
# What a rig folder may import of pendsim: the low modules that declare and build a rig, never
# the machinery that runs it (so the machinery can take the rig without a circle).
RIG_MAY_IMPORT = {
    "pendsim.rig",
    "pendsim.declarations",
    "pendsim.tasks",
    "pendsim.params",
    "pendsim.mjcf",
    "pendsim.lagrange",
    "pendsim.errors",
}
# Where importlib may load a module by name: the registry finding its rig folders, and the two
# packages' lazy top-level names (each of its own submodules).
IMPORTLIB_ALLOWED = ("pendsim/rigs/__init__.py", "pendsim/__init__.py", "controllers/__init__.py")
MAX_LINES = 500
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
            # the deepest known module the name refers to (pendsim.rigs.get("cartpole").RIG ->
            # pendsim.rigs.get("cartpole"))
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
        # `from pendsim import rigs` names pendsim.rigs, not the package's __init__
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
        for p in (ROOT / "pendsim" / "rigs").iterdir()
        if p.is_dir() and not p.name.startswith("_") and (p / "__init__.py").is_file()
    )
    assert folders == sorted(rigs.RIGS)
    # beside the rig folders only the registry: no rig lives outside its folder
    assert [p.name for p in (ROOT / "pendsim" / "rigs").glob("*.py")] == ["__init__.py"]
    for name, rig in rigs.RIGS.items():
        for part in RIG_MODULES:
            assert (ROOT / "pendsim" / "rigs" / name / f"{part}.py").is_file(), (name, part)
        assert rig.name == name
        assert rig.folder == ROOT / "pendsim" / "rigs" / name
        assert (ROOT / "models" / f"{name}.xml").is_file()


def test_a_rig_folder_imports_only_what_declares_and_builds_a_rig():
    # The declarations sit below the machinery that runs them: a rig folder imports the rig
    # type, the declaration types, the parameter machinery and the MJCF and Lagrangian
    # writers, and its own modules; nothing of pendsim imports a rig folder but the registry.
    graph = _graph()
    for module, edges in graph.items():
        if module.startswith("pendsim.rigs."):
            folder = ".".join(module.split(".")[:3])
            outside = {
                e
                for e in edges
                if e.startswith("pendsim") and not e.startswith(folder) and e not in RIG_MAY_IMPORT
            }
            assert not outside, (module, outside)
        elif module != "pendsim.rigs":
            assert not {e for e in edges if e.startswith("pendsim.rigs.")}, module


def test_the_rig_declarations_are_a_low_layer():
    # rig, declarations and params import nothing of the machinery
    low = {
        "pendsim.rig",
        "pendsim.declarations",
        "pendsim.tasks",
        "pendsim.params",
        "pendsim.errors",
    }
    allowed = low | {"pendsim.files", "controllers.laws", "controllers.exceptions"}
    allowed |= {"pendsim.assets", "pendsim.lagrange"}  # compiling MJCF text; a type
    graph = _graph()
    for module in low:
        assert graph[module] <= allowed, (module, graph[module] - allowed)


def test_no_module_is_loaded_by_name_but_where_allowed():
    # A cycle dodged by importlib is still a cycle: only the registry (finding its folders)
    # and the two lazy package faces load modules by name.
    for path in sorted((ROOT / "pendsim").rglob("*.py")) + sorted(
        (ROOT / "controllers").rglob("*.py")
    ):
        relative = str(path.relative_to(ROOT))
        text = path.read_text(encoding="utf-8")
        if relative in IMPORTLIB_ALLOWED:
            continue
        assert "import_module(" not in text, relative
        assert "__import__(" not in text, relative


def test_no_module_grows_past_500_lines():
    sizes = {
        str(p.relative_to(ROOT)): len(p.read_text(encoding="utf-8").splitlines())
        for package in PACKAGES
        for p in (ROOT / package).rglob("*.py")
    }
    assert {p: n for p, n in sizes.items() if n > MAX_LINES} == {}


def test_one_name_for_the_rig():
    # a rig is passed as ``rig`` (a Rig, or its name where the function resolves it), never
    # as a "system" or a "module"
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    names = {a.arg for a in (*node.args.args, *node.args.kwonlyargs)}
                    assert not names & {"system", "module"}, (path.name, node.name)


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


def _tool(module: str, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", module, *args], cwd=cwd, capture_output=True, text=True
    )


def test_the_type_checker_finds_nothing():
    # mypy over pendsim/, controllers/ and scripts/ ([tool.mypy] in pyproject.toml)
    found = _tool("mypy")
    assert found.returncode == 0, found.stdout + found.stderr


def test_the_type_checker_as_configured_catches_a_wrong_type(tmp_path):
    # the command above is not vacuous: the same configuration, on a module that passes a
    # string where the rig's parameter replacement returns a Params, reports it
    wrong = tmp_path / "wrong.py"
    wrong.write_text(
        "from pendsim.rigs.cartpole.params import Params\n"
        "p: Params = Params().replace(m=0.1)\n"
        "q: int = p.u_max\n"
    )
    found = _tool("mypy", "--config-file", str(ROOT / "pyproject.toml"), str(wrong))
    assert found.returncode == 1, found.stdout
    assert "wrong.py:3: error" in found.stdout, found.stdout


def test_the_lint_and_the_format_find_nothing():
    for args in (("check", "."), ("format", "--check", ".")):
        found = _tool("ruff", *args)
        assert found.returncode == 0, found.stdout + found.stderr

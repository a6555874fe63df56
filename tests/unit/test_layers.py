"""The imports stay layered (docs/architecture.md): the physics core uses numpy and scipy only, the env does not
import the agents, the rooms of agents/ import only the rooms before them, no import cycle exists, and the
architecture page names every module."""

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENTRY_POINTS = {"aalc_gym.__main__"}  # an entry point like train.py: it may import the agents
PACKAGE_INIT = "aalc_gym"  # registers the env ids on import, so it imports the env layer by design


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_imports(path: Path) -> set[str]:
    """Absolute names imported at module level (not inside functions or ``if TYPE_CHECKING:``)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
                out.update(f"{prefix}.{a.name}" if not node.module else prefix for a in node.names)
            else:
                out.add(node.module)
    return out


MODULES = {module_name(p): p for p in sorted(ROOT.glob("aalc_gym/**/*.py")) + sorted(ROOT.glob("agents/**/*.py"))}
CORE = [m for m in MODULES
        if not m.startswith(("aalc_gym.envs", "agents")) and m not in ENTRY_POINTS | {PACKAGE_INIT}]


@pytest.mark.parametrize("name", CORE)
def test_physics_core_uses_numpy_and_scipy_only(name):
    allowed_third_party = {"numpy", "scipy"} | ({"matplotlib"} if name == "aalc_gym.plots" else set())
    for imported in module_imports(MODULES[name]):
        top = imported.split(".")[0]
        if top == "aalc_gym":
            assert not imported.startswith("aalc_gym.envs"), f"{name} imports the env layer: {imported}"
        else:
            assert top not in {"gymnasium", "agents", "torch", "stable_baselines3"}, f"{name} imports {imported}"
            assert top in allowed_third_party or top in _stdlib(), f"{name} imports {imported}"


@pytest.mark.parametrize("name", [m for m in MODULES if m.startswith("aalc_gym.envs")])
def test_env_does_not_import_the_agents(name):
    assert not any(i.split(".")[0] == "agents" for i in module_imports(MODULES[name]))


def all_imports(path: Path, siblings: set[str] = frozenset()) -> set[str]:
    """Every name ``path`` imports, at any depth (in functions and ``if TYPE_CHECKING:`` too), made absolute:
    relative imports resolved against its package, ``from pkg import name`` as ``pkg.name`` (the module
    ``pkg.name`` if there is one, else a name of ``pkg``), and a top-level name in ``siblings`` (a script's
    neighbour, imported through ``sys.path``) as ``benchmarks.name``."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            bases = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            bases = [f"{base}.{a.name}" if base else a.name for a in node.names]
        else:
            continue
        for b in bases:
            top = b.split(".")[0]
            out.add(f"benchmarks.{b}" if top in siblings else b)
    return out


def import_graph(modules: dict[str, Path], siblings: set[str] = frozenset()) -> dict[str, set[str]]:
    """module -> the modules among ``modules`` it imports (a name imported from a module counts as that module)."""
    graph = {}
    for m, path in modules.items():
        deps = set()
        for i in all_imports(path, siblings):
            while i and i not in modules:
                i = i.rpartition(".")[0]
            if i and i != m:
                deps.add(i)
        graph[m] = deps
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as ``[a, b, ..., a]``, or None if it has none (depth-first search)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return path[path.index(d):] + [d]
            if d not in state and (cycle := visit(d)):
                return cycle
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (cycle := visit(m)):
            return cycle
    return None


BENCHMARKS = {module_name(p): p for p in sorted(ROOT.glob("benchmarks/*.py"))}


SIBLINGS = {name.split(".")[-1] for name in BENCHMARKS}


def test_no_import_cycles():
    """No cycle among the modules of aalc_gym/, agents/ and benchmarks/, counting every import (also those in
    functions: a cycle there is still a tangle, and a reordering away from a failing import)."""
    graph = import_graph({**MODULES, **BENCHMARKS}, SIBLINGS)
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_cycle_check_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a", "c"}}) is None
    assert find_cycle({"a": {"a"}}) == ["a", "a"]


def test_the_import_graph_resolves_relative_lazy_and_sibling_imports(tmp_path, monkeypatch):
    """A tiny tree with a cycle through a relative import, one through a function's import and one between two
    scripts that import each other by ``sys.path``: each is found."""
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    files = {"pkg/__init__.py": "", "pkg/a.py": "from .sub import b\n", "pkg/sub/__init__.py": "",
             "pkg/sub/b.py": "def f():\n    from ..a import x\n", "bench/one.py": "from two import g\n",
             "bench/two.py": "import one\n", "pkg/c.py": "from . import a\n"}
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    modules = {module_name(p): p for p in sorted(tmp_path.glob("pkg/**/*.py"))}
    graph = import_graph(modules)
    assert graph["pkg.a"] == {"pkg.sub.b"} and graph["pkg.sub.b"] == {"pkg.a"} and graph["pkg.c"] == {"pkg.a"}
    assert find_cycle(graph) == ["pkg.a", "pkg.sub.b", "pkg.a"]
    scripts = {f"benchmarks.{p.stem}": p for p in sorted(tmp_path.glob("bench/*.py"))}
    assert find_cycle(import_graph(scripts, {"one", "two"})) == ["benchmarks.one", "benchmarks.two", "benchmarks.one"]


ROOMS = ("common", "runs", "controllers", "evaluation", "training", "cli", "demo", "compare", "policy", "run_folder")
"""The rooms of agents/ in the order they may import each other (a room imports only those before it); the last
three are the earlier import paths, re-exporting."""


def test_the_rooms_of_the_agents_import_only_the_rooms_before_them():
    graph = import_graph(MODULES)
    for m, deps in graph.items():
        if m.startswith("agents."):
            room = m.split(".")[1]
            assert room in ROOMS, f"{m} is in no room of ROOMS"
            for d in deps:
                if d.startswith("agents.") and d.split(".")[1] != room:
                    assert ROOMS.index(d.split(".")[1]) < ROOMS.index(room), f"{m} imports {d}, a later room"


def test_the_earlier_import_paths_name_the_same_objects():
    from agents.compare import Comparison, compare, compare_to_files, run_episodes, table2_conditions
    from agents.controllers.policy import SB3Policy as Policy
    from agents.evaluation import comparison, reports, rollouts
    from agents.policy import SB3Policy
    from agents.run_folder import Normalization, load_run
    from agents.runs import normalization, run_folder

    assert (compare, Comparison) == (comparison.compare, comparison.Comparison) and SB3Policy is Policy
    assert (table2_conditions, run_episodes, compare_to_files) == (rollouts.table2_conditions, rollouts.run_episodes,
                                                                   reports.compare_to_files)
    assert (load_run, Normalization) == (run_folder.load_run, normalization.Normalization)


SECTIONS = {"aalc_gym": "aalc_gym", "aalc_gym/envs": "aalc_gym/envs", "agents": "agents"}
"""Each section of docs/architecture.md with a module table, by the folder its heading names."""


def documented(root: str) -> tuple[set[Path], set[Path]]:
    """The files and folders the module table of ``root``'s section names, as paths: those of each row's first
    cell, and a bare module name of its other cells that is a file of a folder the first cell names."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    section = re.search(rf"^## .*\(`{re.escape(root)}/`\)\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert section, f"docs/architecture.md has no section on {root}/"
    files, folders = set(), set()
    for first, rest in re.findall(r"^\|(.*?)\|(.*)\|$", section.group(1), re.M):
        names = re.findall(r"`([\w./]+)`", first)
        row_folders = {ROOT / root / n for n in names if n.endswith("/")}
        folders |= row_folders
        files |= {ROOT / root / n for n in names if n.endswith(".py")}
        files |= {f / n for n in re.findall(r"`(\w+\.py)`", rest) for f in row_folders if (f / n).is_file()}
    return files, folders


@pytest.mark.parametrize("root", list(SECTIONS))
def test_the_architecture_page_names_every_module_and_only_modules_that_exist(root):
    files, folders = documented(root)
    missing = sorted(str(f.relative_to(ROOT)) for f in files | folders if not f.exists())
    assert not missing, f"docs/architecture.md names what does not exist: {missing}"
    others = [ROOT / s for s in SECTIONS.values() if s != root and s.startswith(root + "/")]
    modules = [p for p in (ROOT / root).rglob("*.py") if not any(p.is_relative_to(o) for o in others)
               and p.name not in ("__init__.py", "__main__.py")]
    unnamed = sorted(str(p.relative_to(ROOT)) for p in modules if p not in files)
    assert not unnamed, f"docs/architecture.md does not name {unnamed}"


def test_the_architecture_check_finds_a_missing_and_an_unnamed_module(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "architecture.md").write_text(
        "## The core (`pkg/`)\n\n| module | holds |\n|---|---|\n| `a.py`, `gone.py`, `sub/` | `b.py`, `other.py` |\n")
    for name in ("a.py", "sub/b.py", "sub/c.py"):
        (tmp_path / "pkg" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "pkg" / name).write_text("")
    files, folders = documented("pkg")
    assert files == {tmp_path / "pkg" / n for n in ("a.py", "gone.py", "sub/b.py")}
    assert folders == {tmp_path / "pkg" / "sub"}
    monkeypatch.setattr(sys.modules[__name__], "SECTIONS", {"pkg": "pkg"})
    with pytest.raises(AssertionError, match="gone.py"):
        test_the_architecture_page_names_every_module_and_only_modules_that_exist("pkg")
    (tmp_path / "pkg" / "gone.py").write_text("")
    with pytest.raises(AssertionError, match="sub/c.py"):
        test_the_architecture_page_names_every_module_and_only_modules_that_exist("pkg")


def _stdlib() -> set[str]:
    import sys

    return set(sys.stdlib_module_names) | {"__future__"}

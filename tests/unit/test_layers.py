"""The imports stay layered (docs/architecture.md): the physics core uses numpy and scipy only, the env does not
import the agents, and no module-level import cycle exists."""

import ast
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


def test_no_import_cycles():
    graph = {m: {i for i in module_imports(p) if i in MODULES or i.rpartition(".")[0] in MODULES}
             for m, p in MODULES.items()}
    graph = {m: {i if i in MODULES else i.rpartition(".")[0] for i in deps} - {m} for m, deps in graph.items()}
    state: dict[str, int] = {}

    def visit(m, path):
        if state.get(m) == 1:
            raise AssertionError("import cycle: " + " -> ".join(path + [m]))
        if state.get(m) == 2:
            return
        state[m] = 1
        for d in graph.get(m, ()):
            visit(d, path + [m])
        state[m] = 2

    for m in graph:
        visit(m, [])


def _stdlib() -> set[str]:
    import sys

    return set(sys.stdlib_module_names) | {"__future__"}

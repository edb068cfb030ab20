"""The import graph (issue 29): no cycle, and no package imports one above it or beside it.

Every import statement of every module counts, lazy ones inside functions too: a lazy import
up a layer is still a lower layer that knows a higher one.
"""

from __future__ import annotations

from pathlib import Path

import semsafe
from semsafe.compiled import imported_names

ROOT = Path(semsafe.__file__).parent
LAYERS = [
    {"semsafe", "exceptions", "compiled", "schema", "yaml_text", "worker_pool"},
    {"extras"},
    {"geometry"},
    {"robots"},
    {"world"},
    {"control", "perception", "reasoning"},
    {"pipeline"},
    {"sim"},
    {"gym", "viz"},
    {"experiments"},
    {"cli"},
    {"__main__"},
]
"""semsafe's packages from the bottom up; a package imports only those below it (design.md)."""


def modules() -> dict[str, Path]:
    found = {}
    for path in ROOT.rglob("*.py"):
        name = ".".join(("semsafe", *path.relative_to(ROOT).with_suffix("").parts))
        found[name.removesuffix(".__init__")] = path
    return found


def import_graph() -> dict[str, set[str]]:
    """Module -> the semsafe modules it imports (a name resolved to its module or package)."""
    mods = modules()

    def resolve(name: str) -> str | None:
        while name not in mods and "." in name:
            name = name.rsplit(".", 1)[0]
        return name if name in mods else None

    graph = {}
    for module, path in mods.items():
        targets = {resolve(name) for name in imported_names(path)}
        graph[module] = {t for t in targets if t and t != module}
    return graph


def package(module: str) -> str:
    return module.split(".")[1] if "." in module else "semsafe"


def layer(module: str) -> int:
    return next(i for i, names in enumerate(LAYERS) if package(module) in names)


def test_every_package_has_a_layer():
    assert {package(m) for m in modules()} <= set().union(*LAYERS)


def test_no_module_imports_a_package_above_or_beside_its_own():
    wrong = [
        f"{a} -> {b}"
        for a, targets in import_graph().items()
        for b in targets
        if package(a) != package(b) and layer(b) >= layer(a)
    ]
    assert wrong == []


def test_the_import_graph_has_no_cycle():
    graph, state, cycles = import_graph(), {}, []

    def visit(module: str, trail: list[str]) -> None:
        state[module] = "open"
        for target in sorted(graph[module]):
            if state.get(target) == "open":
                cycles.append(" -> ".join([*trail[trail.index(target) :], target]))
            elif target not in state:
                visit(target, [*trail, target])
        state[module] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert cycles == []

"""The package's layers import downward only (docs/architecture.md, "The layers").

Every module of ``gnosys_drake/`` (and ``benchmarks/``, installed as ``gnosys_drake.benchmarks``) is
parsed with ``ast``; its imports of the package's own modules — at the top, under ``TYPE_CHECKING``
and inside functions — are checked against :data:`MAY_IMPORT`. Imports inside functions hide the
graph, so each one of the package's own modules needs a ``# deferred: why`` comment (on the import
or on the line above its group); and the imports that run at import time form no cycle.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

ROOT = Path(os.environ.get("GNOSYS_LAYERS_ROOT", Path(__file__).resolve().parents[1]))
PACKAGE = "gnosys_drake"

# Which layer a module is in: the first component after ``gnosys_drake`` (a folder, or a module at
# the top of the package).
BASE = {"_jit", "_workers", "_files", "models"}  # utilities that import nothing above themselves
BELOW_MIND = {"world", "pmp", "sms", "skills", "provenance", "robot", "diagram", "learning"}

# layer → the layers it may import (besides itself). ``world`` knows nothing of the mind; ``pmp`` and
# ``sms`` know nothing of the playground; ``robot`` (memory store, perception, the Mind diagram) sits
# below both ``learning`` and ``mind``; ``generate`` (the experimenter) above learning; nothing
# imports ``cli``.
MAY_IMPORT = {
    "base": {"base"},
    "world": {"base"},
    "pmp": {"base"},
    "sms": {"base"},
    "skills": {"base", "world", "pmp", "sms"},
    "provenance": {"base", "world"},
    "robot": {"base", "world", "pmp", "sms", "skills", "provenance"},
    "diagram": {"base", "world", "robot", "viz.meshcat"},
    "learning": {"base", "world", "pmp", "sms", "skills", "provenance", "robot", "diagram"},
    "mind": {"base", *BELOW_MIND},
    "generate": {"base", *BELOW_MIND},
    "batch": {"base", *BELOW_MIND, "mind"},
    "benchmarks": {"base", *BELOW_MIND, "mind", "generate", "batch"},
    "viz": {"base", *BELOW_MIND, "mind", "generate", "batch", "benchmarks"},
    "cli": {"base", *BELOW_MIND, "mind", "generate", "batch", "benchmarks", "viz"},
}
# A module of a higher layer that a lower one may import, because it imports nothing of the package.
LEAVES = {"viz.meshcat"}


def _modules() -> dict[str, Path]:
    """Dotted name → file, for the package and its benchmarks."""
    found = {}
    for base, prefix in ((ROOT / PACKAGE, PACKAGE), (ROOT / "benchmarks", f"{PACKAGE}.benchmarks")):
        for path in sorted(base.rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            parts = list(path.relative_to(base).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join([prefix, *parts])] = path
    return found


MODULES = _modules()


def layer(module: str) -> str:
    rest = module.split(".")[1:]
    if not rest:
        return "package"
    return "base" if rest[0] in BASE else rest[0]


class Import:
    def __init__(self, source: str, target: str, line: int, where: str, marked: bool):
        self.source, self.target, self.line, self.where, self.marked = source, target, line, where, marked

    def __repr__(self):
        return f"{MODULES[self.source].relative_to(ROOT)}:{self.line} {self.source} -> {self.target} ({self.where})"


def _targets(node, module: str, is_package: bool) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == PACKAGE]
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
    if mod.split(".")[0] != PACKAGE:
        return []
    subs = [f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in MODULES]
    return subs or [mod]


def _is_type_checking(node) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports_of(module: str) -> list[Import]:
    path = MODULES[module]
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    found: list[tuple] = []

    def visit(node, where):
        for child in ast.iter_child_nodes(node):
            inner = where
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                inner = "function"
            elif where == "top" and _is_type_checking(child):
                inner = "type_checking"
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                found.append((child, where))
            visit(child, inner)

    visit(ast.parse(text), "top")
    import_lines = {i for node, _ in found for i in range(node.lineno, node.end_lineno + 1)}
    out = []
    for node, where in found:
        own = range(node.lineno, node.end_lineno + 1)
        marked = any("# deferred:" in lines[i - 1] for i in own)
        above = node.lineno - 1
        while above in import_lines:  # the group of imports this one belongs to
            above -= 1
        marked = marked or (above >= 1 and "# deferred:" in lines[above - 1])
        for target in _targets(node, module, path.name == "__init__.py"):
            out.append(Import(module, target, node.lineno, where, marked))
    return out


ALL = [imp for module in MODULES for imp in imports_of(module)]


def _allowed(imp: Import) -> bool:
    src, dst = layer(imp.source), layer(imp.target)
    if src == "package" or dst == "package" or src == dst:  # the lazy facade; within a layer
        return True
    dotted = ".".join(imp.target.split(".")[1:])
    return dst in MAY_IMPORT[src] or (dotted in LEAVES and dotted in MAY_IMPORT[src])


def test_every_module_has_a_layer():
    assert {layer(m) for m in MODULES} - {"package"} <= set(MAY_IMPORT), sorted(
        {layer(m) for m in MODULES} - set(MAY_IMPORT)
    )


def test_the_leaves_import_nothing_of_the_package():
    for leaf in LEAVES:
        assert not imports_of(f"{PACKAGE}.{leaf}"), imports_of(f"{PACKAGE}.{leaf}")


def test_layers_import_downward_only():
    wrong = [imp for imp in ALL if not _allowed(imp)]
    assert not wrong, "imports against the layers:\n" + "\n".join(map(repr, wrong))


def test_the_named_rules_hold():
    """The rules as docs/architecture.md states them (the table above is their whole form)."""

    def bad(src_layers, dst_layers):
        return [imp for imp in ALL if layer(imp.source) in src_layers and layer(imp.target) in dst_layers]

    assert not bad({"world", "pmp", "sms"}, {"robot", "mind", "skills", "learning", "cli"})
    assert not bad({"pmp", "sms"}, {"world"}), "pmp/ and sms/ know nothing of the playground"
    assert not bad({"learning"}, {"mind", "cli"}), "learning/ builds on robot/, not on mind/"
    assert not [imp for imp in ALL if imp.target == f"{PACKAGE}.cli"], "nothing imports cli.py"


def test_no_script_imports_the_command_line():
    """Scripts (diagrams/, docs/) use the package's modules, never cli.py's internals."""
    for folder in ("diagrams", "docs"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            names = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
            names += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
            assert f"{PACKAGE}.cli" not in names, path


def test_imports_inside_functions_say_why():
    hidden = [imp for imp in ALL if imp.where == "function" and not imp.marked and layer(imp.source) not in {"package"}]
    assert not hidden, "imports of the package inside functions without '# deferred: why':\n" + "\n".join(
        map(repr, hidden)
    )


def test_the_imports_at_import_time_form_no_cycle():
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for imp in ALL:
        if imp.where == "top" and imp.target in MODULES and imp.target != imp.source:
            graph[imp.source].add(imp.target)
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle.extend(path[path.index(nxt) :] + [nxt] if nxt in path else [node, nxt])
                return True
            if state.get(nxt) is None and visit(nxt, path + [nxt]):
                return True
        state[node] = 2
        return False

    for m in sorted(graph):
        if state.get(m) is None and visit(m, [m]):
            break
    assert not cycle, " -> ".join(cycle)


def test_the_parser_sees_the_imports():
    """Not vacuous: known imports of each kind are found and resolved to modules."""
    diagram = {(i.target, i.where) for i in imports_of(f"{PACKAGE}.diagram")}
    assert (f"{PACKAGE}.robot.command_source", "top") in diagram
    gallery = [i for i in imports_of(f"{PACKAGE}.viz.gallery") if i.target == f"{PACKAGE}.viz.run_figures"]
    assert gallery and all(i.where == "function" and i.marked for i in gallery)
    geometry = {(i.target, i.where) for i in imports_of(f"{PACKAGE}.world.scenario_geometry")}
    assert (f"{PACKAGE}.world.scenario_schema", "type_checking") in geometry
    assert len(MODULES) > 70 and len(ALL) > 200

"""The package's shape, as the README's "Layout" section states it, checked from the source.

* no import cycles between vibtool's modules, counting imports inside functions,
  except a result's ``plot`` method importing the module that draws it;
* no module imports another module's private (``_``-prefixed) names;
* every function of the public API (what a package exports in its ``__all__``) has a
  numpydoc ``Parameters`` and ``Returns`` section; the modules behind it are read by
  the people who change them, and say what they need to.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "vibtool"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str) -> list[tuple[str, list[str], bool]]:
    """(imported module, names, whether inside a ``plot`` method) for each vibtool import."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: list[tuple[str, list[str], bool]] = []

    def visit(node: ast.AST, in_plot: bool) -> None:
        for child in ast.iter_child_nodes(node):
            plot = in_plot or (
                isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef) and child.name == "plot"
            )
            if isinstance(child, ast.ImportFrom):
                target = _resolve(module, child, path.name == "__init__.py")
                names = [a.name for a in child.names]
                if target.startswith("vibtool"):
                    found.append((target, names, plot))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.startswith("vibtool"):
                        found.append((alias.name, [], plot))
            elif isinstance(child, ast.If) and _is_type_checking(child.test):
                continue  # imports for annotations only are not run
            visit(child, plot)

    visit(tree, False)
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return isinstance(test, ast.Name) and test.id == "TYPE_CHECKING"


def _edges() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for module in MODULES:
        for target, names, in_plot in _imports(module):
            if in_plot:
                continue
            targets = {f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES}
            if not targets and target in MODULES:
                targets = {target}
            graph[module] |= {t for t in targets if t != module}
    return graph


def test_no_import_cycles() -> None:
    graph = _edges()
    # a package's __init__ re-exporting its own modules is not a cycle of concerns
    for module in graph:
        graph[module] = {t for t in graph[module] if not module.startswith(t + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def walk(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt) :] + [nxt])
            elif nxt not in state:
                walk(nxt)
        stack.pop()
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            walk(module)
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


def test_no_private_names_across_modules() -> None:
    offences = []
    for module in MODULES:
        for target, names, _ in _imports(module):
            private = [n for n in names if n.startswith("_") and n != "__version__"]
            private_module = any(p.startswith("_") for p in target.split(".")[1:])
            # a package's private module serves that package and everything under it
            inside = (module + ".").startswith(target.rsplit(".", 1)[0] + ".")
            if private or (private_module and not inside):
                offences.append(f"{module} imports {private or ''} from {target}")
    assert not offences, "\n".join(offences)


def _exported_functions() -> list[tuple[str, str]]:
    """(package, name) for each function a package exports, once (the first package)."""
    out, seen = [], set()
    for module, path in sorted(MODULES.items()):
        if path.name != "__init__.py":
            continue
        mod = importlib.import_module(module)
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if inspect.isfunction(obj) and obj not in seen:
                seen.add(obj)
                out.append((module, name))
    return out


@pytest.mark.parametrize(("module", "name"), _exported_functions())
def test_exported_functions_have_numpydoc(module: str, name: str) -> None:
    func = getattr(importlib.import_module(module), name)
    doc = inspect.getdoc(func) or ""
    params = [p for p in inspect.signature(func).parameters if p not in ("self", "cls")]
    if params:
        assert "Parameters\n----------" in doc, f"{module}.{name} has no Parameters section"
    returns_none = inspect.signature(func).return_annotation in (None, "None")
    assert returns_none or "Returns\n-------" in doc or "Yields\n------" in doc, (
        f"{module}.{name} has no Returns section"
    )


def test_lazy_exports_match_what_type_checkers_see() -> None:
    """What ``vibtool``'s ``TYPE_CHECKING`` imports show mypy is what it gives at run time,
    each name loaded on first use: a bare ``import vibtool`` loads none of their modules."""
    import vibtool

    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    static: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for imp in node.body:
                assert isinstance(imp, ast.ImportFrom)
                for alias in imp.names:
                    static[alias.name] = f"vibtool.{imp.module}"
    assert len(static) > 30  # the block was read
    code = "import sys, vibtool; print(sorted(m for m in sys.modules if m.startswith('vibtool')))"
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert ast.literal_eval(loaded) == ["vibtool", "vibtool._version"]
    assert vibtool.__all__ == sorted(static)
    namespace: dict[str, object] = {}
    exec("from vibtool import *", namespace)
    for name, module in static.items():
        assert getattr(vibtool, name) is getattr(importlib.import_module(module), name), name
        assert namespace[name] is getattr(vibtool, name), name
    with pytest.raises(AttributeError, match="no attribute 'simulate_run'"):
        vibtool.simulate_run  # noqa: B018  (only the listed names)

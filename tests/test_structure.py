"""The import graph of the package and of training/ has no cycle, lazy (function-level) imports
included: every module can be read knowing only the ones it imports."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("softarm_env", "training")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules():
    return {
        _module_name(p): p
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("*.py")
        if "models" not in p.relative_to(ROOT / pkg).parts[:1] or pkg != "training"
    }


def _resolve(name, modules):
    """The longest prefix of the dotted ``name`` that is one of ``modules`` (a package's own module)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph():
    """{module: {modules of this project it imports anywhere in its body}}."""
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [f"{base}.{a.name}" for a in node.names] + [base]
            for target in targets:
                resolved = _resolve(target, modules)
                # a package's __init__ importing its own submodules is how packages expose them
                if resolved and resolved != name and not resolved.startswith(name + "."):
                    edges.add(resolved)
        graph[name] = edges
    return graph


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_checker_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_package_never_imports_upwards():
    """The package never imports training/, and nothing inside it imports its command line."""
    graph = import_graph()
    for module, imports in graph.items():
        if module.startswith("softarm_env"):
            assert not {i for i in imports if i.startswith("training")}, module
            if module not in ("softarm_env.cli", "softarm_env.__main__"):
                assert "softarm_env.cli" not in imports, module


def test_no_import_cycle_in_the_package_or_training():
    graph = import_graph()
    assert "training.train" in graph and "softarm_env.envs.catapult" in graph
    assert cycles(graph) == []


LEGACY = "softarm_env.envs.legacy_v0"


def test_nothing_current_imports_the_legacy_module():
    """The frozen -v0 classes live in one module; the registration names it by an entry-point
    string, and no current module (nor training/) imports it."""
    graph = import_graph()
    assert LEGACY in graph
    importers = sorted(name for name, edges in graph.items() if LEGACY in edges)
    assert importers == []

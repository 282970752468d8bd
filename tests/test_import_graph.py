"""The package is a layered DAG (docs/architecture.md, "Around one render"): no import cycle
among raytracer's modules, counting the imports inside functions too; `cli` is the top
(only `__main__` imports it); and an import inside a function says why it is deferred."""
from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "raytracer"


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = ["raytracer", *path.relative_to(PKG).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _targets(name: str, node: ast.Import | ast.ImportFrom) -> list[str]:
    """The raytracer modules an import statement in module `name` runs: the module named and
    its packages (importing raytracer.a.b runs raytracer/a/__init__.py first), and for
    `from P import X` the submodule P.X when X is one. The packages `name` is in are left
    out: Python runs them before `name` in any case, and their __init__ may import `name`."""
    if isinstance(node, ast.Import):
        named = [a.name for a in node.names]
    else:
        base = node.module or ""
        if node.level:
            here = name.split(".") if _is_package(name) else name.split(".")[:-1]
            here = here[:len(here) - node.level + 1]
            base = ".".join(here + ([base] if base else []))
        named = [base] + [f"{base}.{a.name}" for a in node.names]
    out = []
    for full in named:
        parts = full.split(".")
        for i in range(2, len(parts) + 1):   # the root package is left out: see test_the_root
            m = ".".join(parts[:i])
            if m in MODULES and m != name and not name.startswith(m + "."):
                out.append(m)
    return out


def _function_level(tree: ast.Module):
    """The import statements inside a def (at any depth)."""
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    yield node


def _graph() -> dict[str, set[str]]:
    graph = {}
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        graph[name] = {t for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                       for t in _targets(name, node)}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph, or None (depth-first search, colouring the nodes)."""
    state: dict[str, int] = {}   # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_import_graph_has_no_cycle():
    cycle = _cycle(_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_nothing_below_the_cli_imports_it():
    importers = sorted(n for n, deps in _graph().items() if "raytracer.cli" in deps)
    assert importers == ["raytracer.__main__"]


def _below(graph: dict[str, set[str]], n: str) -> set[str]:
    """Every module `n` imports, directly or not."""
    seen: set[str] = set()
    todo = [n]
    while todo:
        for m in graph[todo.pop()] - seen:
            seen.add(m)
            todo.append(m)
    return seen


def test_the_layers():
    """The commands (cli, batch.command, regress.command) sit on the API; the API on the
    Dask code and the batch units; those on the loader and the shared option parsers."""
    graph = _graph()
    commands = {"raytracer.cli", "raytracer.batch.command", "raytracer.regress.command"}
    assert not _below(graph, "raytracer.api") & commands
    for low in ("raytracer.loading", "raytracer.options", "raytracer.batch.units", "raytracer.distributed"):
        assert not _below(graph, low) & (commands | {"raytracer.api"}), low
    assert not _below(graph, "raytracer.options") & {"raytracer.driver", "raytracer.loading"}


def test_the_root():
    """raytracer/__init__.py is imported by every module, so it may import nothing of the
    package but the compiled core (the API it offers, raytracer.render and friends, is
    imported by name on first use)."""
    tree = ast.parse(MODULES["raytracer"].read_text(encoding="utf-8"))
    imported = [t for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                for t in _targets("raytracer", node)]
    assert imported == []


def test_a_deferred_import_says_why():
    """An import inside a function has a comment on its line, or on a line of the block of
    comments and imports just above it."""
    silent = []
    for path in MODULES.values():
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in _function_level(ast.parse("\n".join(lines))):
            i = node.lineno - 1
            said = any("#" in lines[j] for j in range(i, node.end_lineno))
            j = i - 1
            while not said and j >= 0 and lines[j].strip().startswith(("#", "from ", "import ")):
                said = lines[j].strip().startswith("#") or "#" in lines[j]
                j -= 1
            if not said:
                silent.append(f"{path.relative_to(PKG.parent)}:{node.lineno}: {lines[i].strip()}")
    assert not silent, "deferred imports without a reason:\n" + "\n".join(silent)


def test_raytracer_render_is_the_function():
    import raytracer
    import raytracer.api
    import raytracer.driver  # noqa: F401  (a submodule named render would shadow the function)

    assert raytracer.render is raytracer.api.render
    assert raytracer.API == tuple(raytracer.api.__all__)
    assert raytracer.load is raytracer.api.load
    assert not (PKG / "render.py").exists()


def test_rt_starts_light():
    """`rt info` and `rt diff` start in cli.py: importing it (and options.py, which it
    imports) loads neither numpy nor the Lua runtime nor the API."""
    import subprocess
    import sys
    code = ("import sys, raytracer.cli; "
            "print(sorted(m for m in ('numpy', 'lupa', 'raytracer.api', 'raytracer.driver') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"

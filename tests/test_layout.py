"""The package layout: every module imports, no import cycle, the ADS scheme registry imports the
schemes and never the reverse, modules stay short, and compiled kernels call only kernels of their
own file (numba's cache checks that file only)."""

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import granseg

PACKAGE = Path(granseg.__file__).resolve().parent
#: the packages whose layout is checked here (the others are laid out elsewhere)
CHECKED = ("granseg.ads", "granseg.hopper_ads")


def module_files() -> dict[str, Path]:
    """``{dotted name: file}`` of every module of granseg (a package as its ``__init__.py``)."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """granseg modules that module ``name`` imports by an import statement anywhere in it
    (relative imports resolved; ``from a import b`` counts ``a.b`` if it is a module, else
    ``a``). The packages above an imported module are not counted: their ``__init__`` runs
    first, but it is not an import of this module's code."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if sub in known else base)
    return {m for m in found if m in known and m != name}


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    files = module_files()
    return {name: imports_of(name, path, set(files)) for name, path in files.items()}


def test_every_module_imports():
    names = [m.name for m in pkgutil.walk_packages(granseg.__path__, "granseg.")]
    assert {"granseg.ads.problem", "granseg.ads.schemes", "granseg.hopper_ads.order"} <= set(names)
    for name in names:
        importlib.import_module(name)


def cycles(graph: dict[str, set[str]], within: tuple[str, ...]) -> list[list[str]]:
    """Import cycles among the modules of the packages ``within`` (depth-first search)."""
    inside = {n for n in graph if n.startswith(within) and n not in within}
    found, state = [], {}

    def visit(n, stack):
        state[n] = "open"
        stack.append(n)
        for m in sorted(graph[n] & inside):
            if state.get(m) == "open":
                found.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m, stack)
        stack.pop()
        state[n] = "done"

    for n in sorted(inside):
        if n not in state:
            visit(n, [])
    return found


def test_no_import_cycle(graph):
    assert cycles(graph, ("granseg",)) == []
    # the check finds a cycle where there is one
    assert cycles({"p.a": {"p.b"}, "p.b": {"p.a"}, "p": set()}, ("p",)) == [["p.a", "p.b", "p.a"]]


def reach(graph, start):
    seen, todo = set(), [start]
    while todo:
        for m in graph[todo.pop()] - seen:
            seen.add(m)
            todo.append(m)
    return seen


def test_the_registry_imports_the_schemes_and_never_the_reverse(graph):
    assert {"granseg.ads.finite_volume", "granseg.ads.lax_wendroff"} <= graph["granseg.ads.schemes"]
    for scheme in ("granseg.ads.finite_volume", "granseg.ads.lax_wendroff"):
        assert "granseg.ads.schemes" not in reach(graph, scheme), scheme
        assert "granseg.ads.problem" in graph[scheme]
    # the discrete problem, the kernels and the cut-cell corrections know no scheme
    for module in ("granseg.ads.problem", "granseg.ads.fv_kernels", "granseg.ads.moving_kernels",
                   "granseg.ads.lw_kernels", "granseg.ads.cut_cell", "granseg.ads.stepping"):
        assert not reach(graph, module) & {"granseg.ads.schemes", "granseg.ads.finite_volume",
                                           "granseg.ads.lax_wendroff"}, module


def test_modules_stay_under_500_lines():
    long = {name: n for name, path in module_files().items() if name.startswith(CHECKED)
            and (n := len(path.read_text().splitlines())) >= 500}
    assert long == {}


@pytest.mark.parametrize("module", ["fv_kernels", "moving_kernels", "lw_kernels"])
def test_compiled_kernels_call_only_kernels_of_their_own_file(module):
    """numba's cache (``cache=True``) is invalidated by the source file of the compiled function
    only: a kernel that called or inlined a kernel of another file would keep a stale build."""
    from numba.core.registry import CPUDispatcher

    mod = importlib.import_module(f"granseg.ads.{module}")
    kernels = {n: v for n, v in vars(mod).items() if isinstance(v, CPUDispatcher)}
    assert kernels
    for name, k in kernels.items():
        assert k.py_func.__module__ == mod.__name__, name
        for ref in k.py_func.__code__.co_names:
            target = k.py_func.__globals__.get(ref)
            if isinstance(target, CPUDispatcher):
                assert target.py_func.__module__ == mod.__name__, (name, ref)

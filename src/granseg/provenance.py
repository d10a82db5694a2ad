"""The code a workflow job runs: the granseg modules its script imports, and a hash of them.

A job's result depends on its script and on every granseg module that script imports, directly
or through other modules. :func:`code_modules` finds those modules by static analysis of the
``import`` and ``from ... import`` statements (:mod:`ast`; nothing is imported or run), and
:func:`code_hash` hashes them. A rule passes the hash as ``params: code=...``, and Snakemake's
``params`` rerun trigger reruns the job when it changes, so no rule keeps a hand-made list of
the modules it depends on (such lists go stale, and a stale cached result is a wrong result).

What counts as imported, erring on the side of a rerun:

- ``import granseg.a.b`` and ``from granseg.a import b`` import ``granseg.a.b`` *and* the
  packages above it, ``granseg`` and ``granseg.a``, whose ``__init__.py`` Python runs first;
- ``from granseg.a import name`` counts ``granseg.a.name`` when that is a module (else ``name``
  is defined in ``granseg.a``, which counts anyway); ``from granseg.a import *`` counts every
  module directly in package ``granseg.a``;
- relative imports (``from . import x``, ``from ..io import y``) resolve against the importing
  module's package;
- an import anywhere in a module counts, also inside a function or an ``if`` block.

Not seen: modules imported by a name computed at run time (``importlib.import_module``) and
data files a module reads; granseg has neither (tests/test_provenance.py checks).

Normalisation: each module is hashed as :func:`ast.unparse` of its syntax tree with docstrings
and other bare string statements removed. Comments, docstrings, blank lines, line breaks and
quoting are then not part of the hash, so documenting the code never reruns the paper's
40-minute pipeline, while any change to what the code does (a statement, an expression, a
constant, a default, a name) changes the hash. A module that reads ``__doc__`` keeps its
docstrings, since they are data there. The normal form is that of the running Python's ``ast``
module, so a new Python version may change every hash once: a rerun, never a stale result.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

#: The granseg package directory (the one this module belongs to).
PACKAGE_DIR = Path(__file__).resolve().parent


def code_hash(script: str | Path, package: str | Path = PACKAGE_DIR) -> str:
    """SHA-256 of the code a workflow script runs: the script and every package module it imports.

    Parameters
    ----------
    script : path-like
        The workflow script (``workflow/scripts/*.py``).
    package : path-like
        Directory of the package whose modules are tracked (default: granseg's own).

    Returns
    -------
    str
        Hex digest over the sorted (name, normal form) pairs of the script, named by its file
        name (so the hash does not depend on where the checkout lives), and of the modules of
        :func:`code_modules`, named by their dotted module names.
    """
    script = Path(script)
    sources = {f"script {script.name}": _read(script)}
    sources.update((name, source) for name, (_, source) in _closure(script, package).items())
    h = hashlib.sha256()
    for name in sorted(sources):
        h.update(f"{name}\0{_parse(sources[name])[0]}\0".encode())
    return h.hexdigest()


def code_modules(script: str | Path, package: str | Path = PACKAGE_DIR) -> dict[str, Path]:
    """Package modules a script imports, directly or through other modules.

    Parameters
    ----------
    script : path-like
        A Python file outside the package (a workflow script).
    package : path-like
        The package directory; its name is the top-level module name (``granseg``).

    Returns
    -------
    dict
        ``{dotted module name: source file}``, sorted by name; a package appears as its
        ``__init__.py``.
    """
    return {name: path for name, (path, _) in sorted(_closure(script, package).items())}


def _closure(script: str | Path, package: str | Path) -> dict[str, tuple[Path, str]]:
    """``{module name: (file, source)}`` of the package modules ``script`` imports, transitively."""
    package = Path(package).resolve()
    files: dict[str, Path | None] = {}

    def file_of(name):
        if name not in files:
            files[name] = _module_file(name, package)
        return files[name]

    found: dict[str, tuple[Path, str]] = {}
    todo = [(None, Path(script), _read(script))]
    while todo:
        module, path, source = todo.pop()
        for candidate in _imported_names(source, module, path.name == "__init__.py"):
            for name in _run_by(candidate, package.name, file_of):
                if name not in found:
                    found[name] = (file_of(name), _read(file_of(name)))
                    todo.append((name, *found[name]))
    return found


def _read(path: str | Path) -> str:
    return Path(path).read_text(encoding="utf-8")


def _module_file(name: str, package: Path) -> Path | None:
    """Source file of module ``name`` of ``package`` (None: not one of its modules)."""
    top, *parts = name.split(".")
    if top != package.name:
        return None
    base = package.joinpath(*parts)
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    if parts and base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    return None


def _run_by(candidate: str | tuple[str, str], top: str, file_of) -> list[str]:
    """The package modules an import of ``candidate`` runs: it and the packages above it.

    ``candidate`` is a dotted name, or ``(package name, "*")`` for a star import; ``top`` is
    the package's name and ``file_of`` maps a module name to its file (None: no such module).
    """
    if isinstance(candidate, tuple):
        base = candidate[0]
        init = file_of(base)
        subs = [] if init is None or init.name != "__init__.py" else [
            f"{base}.{p.stem}" for p in sorted(init.parent.glob("*.py")) if p.name != "__init__.py"]
        return _run_by(base, top, file_of) + subs
    parts = candidate.split(".")
    if parts[0] != top:
        return []
    names = [".".join(parts[: i + 1]) for i in range(len(parts))]
    return [n for n in names if file_of(n) is not None]


def _imported_names(source: str, module: str | None, is_package: bool) -> list:
    """Dotted names that the import statements of a module's ``source`` may import."""
    names = []
    for level, base, imported in _parse(source)[1]:
        if level:
            if module is None:  # a relative import outside a package imports nothing
                continue
            parts = module.split(".") if is_package else module.split(".")[:-1]
            parts = parts[: len(parts) - (level - 1)]
            base = ".".join(parts + ([base] if base else []))
        names.append(base)
        names += [(base, "*") if n == "*" else f"{base}.{n}" for n in imported]
    return names


@functools.cache
def _parse(source: str) -> tuple[str, tuple]:
    """SHA-256 of the normal form, and the import statements ``(level, module, names)``, of a
    module's source.

    Cached on the source text itself, so each module is parsed once per process (one Snakemake
    run) however many rules import it, and an edited file is parsed again. Imports and
    docstrings are statements, so only the statement lists of the tree are visited.
    """
    tree = ast.parse(source)
    strip = "__doc__" not in source
    imports = []
    todo = [tree]
    while todo:
        node = todo.pop()
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            stmts = getattr(node, field, None)
            if not isinstance(stmts, list) or not stmts:
                continue
            if strip and field != "handlers" and field != "cases":
                stmts[:] = [s for s in stmts if not _is_string_statement(s)] or [ast.Pass()]
            for s in stmts:
                if isinstance(s, ast.Import):
                    imports += [(0, alias.name, ()) for alias in s.names]
                elif isinstance(s, ast.ImportFrom):
                    imports.append((s.level, s.module, tuple(a.name for a in s.names)))
                else:
                    todo.append(s)
    return hashlib.sha256(ast.unparse(tree).encode()).hexdigest(), tuple(imports)


def _is_string_statement(node: ast.stmt) -> bool:
    """A bare string (a docstring): it does nothing when the code runs."""
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str))

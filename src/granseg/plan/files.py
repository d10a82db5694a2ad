"""Paths shared by the plans: figures and configured reference data files."""

from collections.abc import Mapping
from pathlib import Path

from granseg.errors import ParameterError

FIGURE_FORMATS = ["png", "pdf"]


def figure(results: str, name: str) -> list[str]:
    """The PNG and PDF of a figure under ``results``/figures."""
    return [f"{results}/figures/{name}.{ext}" for ext in FIGURE_FORMATS]


def reference_file(path) -> list[str]:
    """``[path]`` when a reference data file is configured, ``[]`` when none is (null)."""
    if not path:
        return []
    if not Path(path).is_file():
        raise ValueError(f"config: reference data file {path!r} does not exist")
    return [path]


def lookup(config: dict, path: str):
    """``config[a][b]...`` for the dotted ``path`` ``"a.b..."``, or a one-line error naming the
    first missing key."""
    d, done = config, []
    for key in path.split("."):
        if not isinstance(d, Mapping) or key not in d:
            where = ".".join(done) or "the top level"
            raise ParameterError(f"config: {where} has no key {key!r} (needed: {path})")
        d = d[key]
        done.append(key)
    return d

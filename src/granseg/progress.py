"""Progress of long runs: fraction done, elapsed time and an estimated time to finish.

One formatter for every long computation (FEM discharges, drum solves, ADS runs, studies), in
the pipeline's logs and on the command line alike. A :class:`Progress` is called with the
fraction of the work done (0..1) and an optional detail; it emits a line when the fraction has
advanced by ``every`` since the last line, when ``interval`` seconds have passed, or when told
to, so a job's log holds a few dozen lines whatever its length::

    progress: 35.0 % done, 1 min 02 s elapsed, ETA 1 min 55 s (stage 97, W = 0.512 kg/s)

A part of a larger job reports through ``parent.part(k, n)`` (the k-th of n equal parts),
``parent.span(a, b)`` (the fraction a..b of the parent's work) or ``parent.parts(weights)``
(members of stated relative cost), so a study of several runs reports the whole study's
fraction; :func:`members` does the same where the progress may be ``None``. The estimate
assumes the remaining work proceeds at the mean rate so far.

:func:`check_log` reads such lines back: the log's length and the largest step in the reported
fraction, for the check that every long job reports at least every 10 % of its work.
"""

from __future__ import annotations

import math
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

LINE = re.compile(r"progress: +(?P<pct>[0-9.]+) % done")


def duration(seconds: float) -> str:
    """``seconds`` as ``"42 s"``, ``"3 min 07 s"`` or ``"1 h 05 min"`` (``"?"`` if unknown)."""
    if seconds is None or not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


def format_line(fraction: float, elapsed: float, detail: str = "") -> str:
    """One progress line: percentage done, elapsed time, ETA and an optional detail."""
    f = min(max(float(fraction), 0.0), 1.0)
    eta = elapsed * (1.0 - f) / f if f > 0 else float("inf")
    line = f"progress: {100.0 * f:5.1f} % done, {duration(elapsed)} elapsed, ETA {duration(eta)}"
    return line + (f" ({detail})" if detail else "")


def to_stderr(line: str) -> None:
    """Emit a progress line on standard error (the command line's default)."""
    print(line, file=sys.stderr, flush=True)


class Progress:
    """Throttled progress reports of one job.

    Parameters
    ----------
    emit : callable
        ``emit(str)`` receives each line (e.g. a logger's ``info``; default: standard error).
    every : float
        Emit when the fraction has advanced by at least this much since the last line. Before a
        line that advances it by more than 1.5 times this, the last line held back goes out.
    interval : float
        Emit when this many seconds (wall time) have passed since the last line.
    label : str
        Text put before each line's detail (e.g. the job or run name).
    """

    def __init__(self, emit: Callable[[str], None] | None = None, *, every: float = 0.05,
                 interval: float = 60.0, label: str = "", clock=time.perf_counter):
        self.emit = emit or to_stderr
        self.every, self.interval, self.clock = every, interval, clock
        self.start = self.last_time = clock()
        self.last_fraction = -math.inf
        self.fraction = 0.0
        self._root, self._span, self._label = self, (0.0, 1.0), label
        self._pending = None  # (fraction, time, detail) of the last line held back

    def __call__(self, fraction: float, detail: str = "", force: bool = False) -> None:
        a, b = self._span
        f = a + (b - a) * min(max(float(fraction), 0.0), 1.0)
        self._root._report(f, _join(self._label, detail), force)

    def _report(self, fraction: float, detail: str, force: bool) -> None:
        now = self.clock()
        self.fraction = max(self.fraction, fraction)
        due = (self.fraction - self.last_fraction >= self.every - 1e-9
               or now - self.last_time >= self.interval)
        if not (due or force):
            self._pending = (self.fraction, now, detail)  # held back by the throttle
            return
        held = self._pending
        if (held is not None and held[0] > self.last_fraction
                and self.fraction - self.last_fraction > 1.5 * self.every):
            # a jump: the line held back before it goes out first, so the printed steps are
            # no larger than the throttle's or the jump itself
            self.emit(format_line(held[0], held[1] - self.start, held[2]))
        self._pending = None
        self.last_fraction, self.last_time = self.fraction, now
        self.emit(format_line(self.fraction, now - self.start, detail))

    def span(self, a: float, b: float, label: str = "") -> Progress:
        """A reporter for the fraction ``a..b`` of this one's work (its fractions map there)."""
        p0, p1 = self._span
        child = Progress.__new__(Progress)
        child._root = self._root
        child._span = (p0 + (p1 - p0) * a, p0 + (p1 - p0) * b)
        child._label = _join(self._label, label)
        return child

    def part(self, k: int, n: int, label: str = "") -> Progress:
        """A reporter for the ``k``-th (0-based) of ``n`` equal parts of this one's work."""
        return self.span(k / n, (k + 1) / n, label)

    def parts(self, weights, labels=None) -> list[Progress]:
        """Reporters for consecutive members of this one's work with relative costs
        ``weights`` (e.g. cell count times step count of each run of a study)."""
        w = [float(x) for x in weights]
        total = sum(w) or 1.0
        ends = [sum(w[: i + 1]) / total for i in range(len(w))]
        labels = labels or [""] * len(w)
        return [self.span(ends[i - 1] if i else 0.0, ends[i], labels[i]) for i in range(len(w))]

    def done(self, detail: str = "") -> None:
        """Report the end of this reporter's work (always emits)."""
        self(1.0, detail, force=True)


def _join(*parts: str) -> str:
    return ": ".join(p for p in parts if p)


def members(progress, weights, labels=None) -> list:
    """``progress.parts(weights, labels)``, or ``None`` for each member without a progress."""
    if progress is None:
        return [None] * len(list(weights))
    return progress.parts(weights, labels)


def report(progress, fraction: float, detail: str = "", force: bool = False) -> None:
    """Call ``progress`` if there is one (``None`` reports nothing)."""
    if progress is not None:
        progress(fraction, detail, force)


@dataclass
class LogCheck:
    """What :func:`check_log` reads from one log."""

    path: str
    lines: int
    progress_lines: int
    largest_step: float  # largest gap in reported fraction, including 0 -> first and last -> 1


def check_log(path: str | Path) -> LogCheck:
    """Length of a log and the largest step of the fraction its progress lines report.

    The step counts from 0 to the first line and from the last line to 1 (a job that never
    reports has a step of 1).
    """
    text = Path(path).read_text(errors="replace").splitlines()
    fr = [float(m.group("pct")) / 100.0 for m in map(LINE.search, text) if m]
    steps = [b - a for a, b in zip([0.0] + fr, fr + [1.0], strict=True)]
    return LogCheck(str(path), len(text), len(fr), max(steps))


def wall_time(benchmark: str | Path) -> float:
    """Wall time (s) of a Snakemake benchmark file (its last row), NaN if there is none."""
    try:
        rows = Path(benchmark).read_text().splitlines()
        return float(rows[-1].split("\t")[0])
    except (OSError, IndexError, ValueError):
        return float("nan")


def check_logs(root: str | Path, *, max_lines: int = 2000, long_job_s: float = 60.0,
               max_step: float = 0.10) -> list[dict]:
    """Every job log under ``root`` (``.../logs/NAME.log``) with its benchmark's wall time
    (``.../benchmarks/NAME.tsv``): rows ``log, lines, wall_time_s, progress_lines,
    largest_step, problem`` (``problem`` empty when the log is under ``max_lines`` and, for a
    job longer than ``long_job_s``, reports at least every ``max_step`` of its work), longest
    job first."""
    rows = []
    for path in sorted(Path(root).rglob("*.log")):
        if "logs" not in path.parts:
            continue
        parts = list(path.parts)
        i = len(parts) - 1 - parts[::-1].index("logs")
        parts[i] = "benchmarks"
        wall = wall_time(Path(*parts).with_suffix(".tsv"))
        c = check_log(path)
        problems = []
        if c.lines > max_lines:
            problems.append(f"{c.lines} lines > {max_lines}")
        if wall > long_job_s and c.largest_step > max_step + 1e-9:
            problems.append(f"{wall:.0f} s job reports progress in steps up to "
                            f"{100 * c.largest_step:.0f} % > {100 * max_step:.0f} %")
        rows.append({"log": str(path), "lines": c.lines, "wall_time_s": wall,
                     "progress_lines": c.progress_lines, "largest_step": c.largest_step,
                     "problem": "; ".join(problems)})
    rows.sort(key=lambda r: -r["wall_time_s"] if math.isfinite(r["wall_time_s"]) else 0.0)
    return rows

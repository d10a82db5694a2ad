"""The ``granseg`` command line: a small registry of subcommands.

Each subcommand registers itself with :func:`command`, giving a function that adds its arguments
to an :mod:`argparse` parser and a function that runs it. Every :class:`~granseg.errors.
GransegError` and every argument error ends as one line ``error: ...`` on stderr and a non-zero
exit status; writers are atomic, so a failed run leaves no output file behind.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from .errors import GransegError

#: name -> (help, add_arguments, run)
COMMANDS: dict[str, tuple[str, Callable, Callable]] = {}


def command(name: str, help: str):
    """Register ``add_arguments(parser)`` as subcommand ``name``; decorate ``run(args) -> int``."""

    def register(add_arguments):
        def with_run(run):
            COMMANDS[name] = (help, add_arguments, run)
            return run

        return with_run

    return register


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message, exit status 2
        raise _UsageError(message)


def _ads_arguments(p: argparse.ArgumentParser) -> None:
    from .ads import DEFAULT_SCHEME, SCHEMES

    p.add_argument("flow", help="flow-field NetCDF file (contract)")
    p.add_argument("--diffusivity", type=float, required=True, metavar="D",
                   help="diffusion coefficient D, m2 s-1")
    p.add_argument("--percolation-length", type=float, required=True, metavar="S",
                   help="percolation length scale S, m")
    p.add_argument("--initial-fines", required=True, metavar="C0",
                   help="initial fines concentration in [0, 1], or a concentration file")
    p.add_argument("--t-end", type=float, required=True, metavar="T", help="end time, s")
    p.add_argument("--output", required=True, metavar="OUT.nc", help="concentration file")
    p.add_argument("--scheme", default=DEFAULT_SCHEME,
                   help=f"one of {', '.join(SCHEMES)} (default {DEFAULT_SCHEME})")
    p.add_argument("--output-every", type=float, metavar="DT", help="output interval, s")
    p.add_argument("--dt", type=float, help="fixed time step, s (default: from stability)")
    p.add_argument("--shear", default="dvx_dy", choices=("dvx_dy", "magnitude"),
                   help="shear rate: |dvx/dy| (paper eq. 3) or sqrt(2 D:D)")
    p.add_argument("--direction", default="gravity", choices=("gravity", "shear_normal"),
                   help="percolation along gravity (paper eq. 5) or along the gravity component "
                   "normal to the local shear plane (Gray-Thornton; finite-volume schemes)")
    p.add_argument("--steady-tol", type=float, metavar="TOL",
                   help="stop once max|dc/dt| <= TOL (1/s)")
    p.add_argument("--steady-solver", default="explicit", choices=("explicit", "implicit"),
                   help="with --steady-tol: march in time (explicit, default) or find the steady "
                   "state by implicit pseudo-time iterations")
    p.add_argument("--material-threshold", type=float, default=0.5,
                   help="material cells: material_fraction >= this (default 0.5)")
    p.add_argument("--threads", type=int, metavar="N",
                   help="threads of the finite-volume step (row tiles, the same bits as one "
                   "thread; default: numba's thread count, NUMBA_NUM_THREADS or all cores)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


@command("ads", "solve the advection-diffusion-segregation equation in a flow field")(
    _ads_arguments
)
def _ads_run(args) -> int:
    from .ads import run

    if args.threads is not None:
        import numba

        top = numba.config.NUMBA_NUM_THREADS
        if not 1 <= args.threads <= top:
            raise _UsageError(f"--threads must lie in [1, {top}] (NUMBA_NUM_THREADS), got "
                              f"{args.threads}")
        numba.set_num_threads(args.threads)
    try:
        c0 = float(args.initial_fines)
    except ValueError:
        c0 = args.initial_fines
    path = run(
        args.flow, args.output, diffusivity=args.diffusivity,
        percolation_length=args.percolation_length, initial_fines=c0, t_end=args.t_end,
        output_every=args.output_every, scheme=args.scheme, dt=args.dt, shear=args.shear,
        direction=args.direction, steady_tol=args.steady_tol, progress=not args.quiet,
        material_threshold=args.material_threshold, steady_solver=args.steady_solver,
    )
    if not args.quiet:
        from .io import read_attrs

        a = read_attrs(path)
        print(
            f"ads: wrote {path}: scheme {a['scheme']}, {a['steps']} steps of dt = "
            f"{a['dt_s']:.4g} s (limit {a['dt_limit_s']:.4g} s), t = {a['t_reached_s']:.6g} s"
            f", steady: {a['steady_time_s']}; flow divergence before projection "
            f"{a['flow_divergence_before_projection_rel_l1']:.3g} (relative L1), "
            f"{a['flow_divergence_before_projection_max_per_s']:.3g} 1/s (max); "
            f"wall {a['wall_time_s']} s",
            file=sys.stderr,
        )
    return 0


def _logs_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("results", nargs="?", default="results",
                   help="results directory of a run (default: results)")
    p.add_argument("--max-lines", type=int, default=2000, help="longest log allowed")
    p.add_argument("--long-job", type=float, default=60.0, metavar="SECONDS",
                   help="jobs longer than this must report progress (default 60 s)")
    p.add_argument("--max-step", type=float, default=0.10,
                   help="largest step of reported progress of a long job (default 0.10)")


@command("logs", "check a run's job logs: length, and progress of every long job")(
    _logs_arguments
)
def _logs(args) -> int:
    from pathlib import Path

    from .progress import check_logs, duration

    if not Path(args.results).is_dir():
        raise GransegError(f"results directory {args.results!r} does not exist")
    rows = check_logs(args.results, max_lines=args.max_lines, long_job_s=args.long_job,
                      max_step=args.max_step)
    if not rows:
        raise GransegError(f"no job logs under {args.results!r}")
    print(f"{'wall':>10} {'lines':>6} {'progress':>8} {'step':>5}  log")
    for r in rows:
        step = f"{100 * r['largest_step']:.0f} %" if r["progress_lines"] else "-"
        print(f"{duration(r['wall_time_s']):>10} {r['lines']:>6} {r['progress_lines']:>8} "
              f"{step:>5}  {r['log']}" + (f"  <- {r['problem']}" if r["problem"] else ""))
    bad = [r for r in rows if r["problem"]]
    print(f"{len(rows)} logs, longest {max(r['lines'] for r in rows)} lines; "
          f"{len(bad)} with a problem")
    return 1 if bad else 0


def _headline_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("old", help="headline table of one run (results/tables/headline.csv)")
    p.add_argument("new", help="headline table of another run")
    p.add_argument("--rtol", type=float, default=1e-9,
                   help="relative change reported (default 1e-9)")
    p.add_argument("--timings", action="store_true",
                   help="compare run times too (they differ between any two runs)")


@command("headline", "list the headline numbers that differ between two runs")(
    _headline_arguments
)
def _headline(args) -> int:
    from . import headline

    old, new = headline.read(args.old), headline.read(args.new)
    diff = headline.compare(old, new, rtol=args.rtol, timings=args.timings)
    for d in diff:
        print(f"{d['quantity']} [{d['scene']}]: {d['old']:.10g} -> {d['new']:.10g} "
              f"(relative {d['relative']:.3g})")
    print(f"{len(diff)} of {len({(r['quantity'], r['scene']) for r in old + new})} numbers "
          f"differ by more than {args.rtol:g} (relative)")
    return 1 if diff else 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="granseg", description="granular size segregation from a flow field")
    parser.add_argument("--version", action="version", version=f"granseg {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (help_, add, _run) in COMMANDS.items():
        add(sub.add_parser(name, help=help_, description=help_))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``granseg``; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise _UsageError(f"a command is required: {', '.join(COMMANDS)}")
        return COMMANDS[args.command][2](args)
    except _UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (GransegError, OSError) as exc:
        msg = " ".join(str(exc).split())
        print(f"error: {msg}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

"""Progress lines (fraction done, elapsed, ETA), their throttling and nesting, the log check
behind ``granseg logs``, and job logs without the libraries' INFO chatter."""

import logging

import numpy as np
import pytest

from granseg import cli, config
from granseg.progress import LINE, Progress, check_log, check_logs, duration, format_line


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def fractions(lines):
    return [float(LINE.search(ln).group("pct")) / 100 for ln in lines]


def test_duration_and_line():
    assert [duration(s) for s in (0, 42.4, 187, 3900, float("inf"), -1)] == [
        "0 s", "42 s", "3 min 07 s", "1 h 05 min", "?", "?"]
    # a quarter done after 30 s: 90 s to go at the same rate
    assert format_line(0.25, 30.0, "stage 3") == (
        "progress:  25.0 % done, 30 s elapsed, ETA 1 min 30 s (stage 3)")
    assert "ETA ?" in format_line(0.0, 5.0)


def test_throttled_by_fraction_and_by_time():
    clock, out = Clock(), []
    p = Progress(out.append, every=0.05, interval=60.0, clock=clock)
    for f in np.linspace(0, 1, 101):
        clock.t += 0.1
        p(f)
    assert len(out) == 21  # 0, 5, 10, ..., 100 %
    assert np.diff(fractions(out)).max() <= 0.05 + 1e-9
    out.clear()
    p = Progress(out.append, every=0.5, interval=10.0, clock=clock)
    for _ in range(100):  # no progress, but a line every 10 s
        clock.t += 1.0
        p(0.01)
    assert len(out) == 10


def test_a_jump_first_releases_the_line_held_back():
    """Steps of the printed fraction stay within 1.5 x ``every`` or the jump itself: before a
    line that jumps, the last line the throttle held back goes out (with its own time)."""
    lines, clock = [], iter(range(100)).__next__
    p = Progress(lines.append, every=0.05, interval=1e9, clock=lambda: float(clock()))
    for f in (0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.19):  # smooth, then a jump of 0.09
        p(f)
    done = [float(ln.split(" % done")[0].split()[-1]) for ln in lines]
    # 0.06 is due and no jump (nothing released); 0.19 jumps 0.13 over 0.06, so the held-back
    # 0.10 goes out first
    assert done == [0.0, 6.0, 10.0, 19.0]
    lines.clear()
    p(0.22)  # held back
    p(0.40)  # a jump of 0.18 over the last printed 0.19: 0.22 goes out first
    done = [float(ln.split(" % done")[0].split()[-1]) for ln in lines]
    assert done == [22.0, 40.0]


def test_fraction_never_goes_back_and_done_always_reports():
    out = []
    p = Progress(out.append, every=0.0)
    p(0.6)
    p(0.4)  # a member that restarts its own count does not move the job back
    p.done("end")
    assert fractions(out) == [0.6, 0.6, 1.0] and out[-1].endswith("(end)")


def test_parts_map_onto_the_parent_with_labels():
    out = []
    job = Progress(out.append, every=0.0, label="study")
    a, b = job.parts([1, 3], ["first", "second"])
    a(0.5, "half")
    b.part(1, 2, "inner")(0.6)
    assert fractions(out) == pytest.approx([0.125, 0.25 + 0.75 * (0.5 + 0.5 * 0.6)])
    assert out[0].endswith("(study: first: half)")
    assert out[1].endswith("(study: second: inner)")


def test_ads_solver_reports_to_a_progress(tmp_path):
    from granseg import ads
    from granseg.flows import analytic

    flow = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=24, ny=24)
    out = []
    ads.solve(flow, diffusivity=1e-5, percolation_length=3e-4, initial_fines=0.5, t_end=0.2,
              progress=Progress(out.append, every=0.0))
    assert out and fractions(out)[-1] == 1.0 and "t = 0.2 of 0.2 s" in out[-1]


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def test_a_time_stepped_steady_run_reports_its_residual_reduction():
    """A run that stops once steady, long before t_end, reports at least the share of the
    residual's reduction on a log scale (never less than t / t_end, never back)."""
    from granseg.ads.solver import _Progress

    lines = []
    rep = _Progress(Progress(lines.append, every=0.0), t_end=40.0, interval=0.0)
    for k, r in enumerate([1.0, 1e-2, 1e-4, 1e-3, 1e-6]):
        rep(0.1 * k, k, rate=r, tol=1e-9)
    pct = [float(LINE.search(x).group("pct")) for x in lines]
    assert pct == pytest.approx([0.0, 22.2, 44.4, 44.4, 66.7], abs=0.05)
    rep(30.0, 9, rate=1e-6, tol=1e-9)  # the time share once it is the larger
    assert float(LINE.search(lines[-1]).group("pct")) == pytest.approx(75.0, abs=0.05)
    rep(31.0, 10, rate=5e-10, tol=1e-9, force=True, steady=True)
    assert float(LINE.search(lines[-1]).group("pct")) == 100.0


def test_check_log_and_logs(tmp_path):
    good = "".join(f"x progress: {p:5.1f} % done, 1 s elapsed, ETA 1 s\n"
                   for p in range(0, 101, 10))
    write(tmp_path / "a" / "logs" / "long.log", good)
    write(tmp_path / "a" / "benchmarks" / "long.tsv", "s\th:m:s\n120.5\t0:02:00\n")
    gappy = "progress:  10.0 % done\nprogress:  50.0 % done\n"
    write(tmp_path / "a" / "logs" / "gappy.log", gappy)
    write(tmp_path / "a" / "benchmarks" / "gappy.tsv", "s\th:m:s\n90\t0:01:30\n")
    write(tmp_path / "logs" / "short.log", "one line\n")  # short job: no progress needed
    write(tmp_path / "benchmarks" / "short.tsv", "s\th:m:s\n5\t0:00:05\n")
    write(tmp_path / "logs" / "chatty.log", "x\n" * 30)
    c = check_log(tmp_path / "a" / "logs" / "gappy.log")
    assert (c.lines, c.progress_lines) == (2, 2) and c.largest_step == pytest.approx(0.5)
    rows = {r["log"].split("/")[-1]: r for r in check_logs(tmp_path, max_lines=20)}
    assert rows["long.log"]["problem"] == "" and rows["long.log"]["wall_time_s"] == 120.5
    assert "steps up to 50 %" in rows["gappy.log"]["problem"]
    assert rows["short.log"]["problem"] == ""
    assert rows["chatty.log"]["problem"] == "30 lines > 20"
    assert cli.main(["logs", str(tmp_path / "a" / "logs" / "..")]) == 1
    (tmp_path / "a" / "logs" / "gappy.log").unlink()
    assert cli.main(["logs", str(tmp_path / "a")]) == 0
    assert cli.main(["logs", str(tmp_path / "missing")]) == 1


@pytest.mark.parametrize("verbose", [False, True])
def test_job_log_holds_granseg_lines_and_library_info_only_when_verbose(tmp_path, verbose):
    path = tmp_path / "job.log"
    log = config.log_to(path, verbose=verbose)
    log.info("ours")
    logging.getLogger("skfem.assembly").info("Assembling 'residual_u'")
    logging.getLogger("skfem").warning("a library warning")
    logging.getLogger("granseg.fem.hopper").info("a module line")
    text = path.read_text()
    assert "ours" in text and "a library warning" in text and "a module line" in text
    assert ("Assembling" in text) == verbose
    logging.basicConfig(force=True)  # leave the root logger as pytest expects it

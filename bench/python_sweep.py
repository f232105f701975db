"""What a sweep of a Python component costs beyond its stepping, beside the same sweep of the
shipped FMU controller. Writes docs/generated/bench/PYTHON_SWEEP.md.

    .venv/bin/python bench/python_sweep.py [--seconds 2] [--runs 40]

`flight-commands` with examples/pd_controller.py's PDController as its controller (a Python
component, whose source the sweep sends to its workers) and, beside it, the shipped system (its
controller an FMU): --runs runs of --seconds each over a grid of a controller parameter (the
attitude derivative gain of the class, the wriggle frequency of the FMU), measured by one
metric. Per engine (serial; the pool of 2 workers): each run's stepping (the compiled
loop's calls, the Python controller's steps among them) timed inside its worker; the engine's
start-up the wall of a sweep of one step per worker; the overhead of a run what the sweep's wall,
less the start-up, costs per run and worker beyond its stepping.
"""
import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))  # timed_task, for this process and the workers
os.environ["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).resolve().parent)]
                                           + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])

from timed_task import TimedRow, timed_sweep  # noqa: E402 (after the path)
from wriggle import sweep_rows  # noqa: E402
from wriggle.analysis import has_wriggle  # noqa: E402
from wriggle.orchestrator.metrics import parse_all  # noqa: E402
from wriggle.systems import shipped  # noqa: E402

WORKERS = 2
METRIC = "roll_rms=rms:rigid_body.roll"


def system(python):
    s = shipped("flight-commands")
    if python:
        s.swap("controller", f"{ROOT / 'examples' / 'pd_controller.py'}:PDController")
    s.set("rigid_body.roll0", 0.1)
    return s


def sweep(s, n, seconds, python):
    key, lo, hi = ("controller.kd_attitude", 1e-7, 4e-7) if python else ("controller.wriggle_frequency", 5.0, 15.0)
    grid = [(key, [lo + (hi - lo) * k / max(1, n - 1) for k in range(n)])]
    out = sweep_rows.sweep(s, grids=grid, stop_time=seconds, metrics=[METRIC])
    out.task = TimedRow(metrics=parse_all([METRIC], s), wriggle=has_wriggle(s))
    return out


def timed(sweep, engine):
    return timed_sweep(sweep, engine, WORKERS)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "bench" / "PYTHON_SWEEP.md"))
    args = ap.parse_args(argv)
    n = args.runs
    load = os.getloadavg()[0]
    lines = ["# A sweep of a Python component", "",
             f"`python bench/python_sweep.py --seconds {args.seconds:g} --runs {n}` on {platform.machine()}, "
             f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')} (load average {load:.2f} when it started).", "",
             f"{n} `flight-commands` runs of {args.seconds:g} s, each measured by `{METRIC}`. Stepping: the compiled "
             "loop's time per run (the Python controller's steps included), measured in its worker. Start-up: the "
             "wall of a sweep of one step per worker. Overhead of a run: (the sweep's wall - start-up) x workers / "
             "runs - the stepping.", "",
             "| controller | engine | wall (s) | start-up (s) | stepping per run (ms) | overhead per run (ms) "
             "| overhead / stepping |", "|---|---|---|---|---|---|---|"]
    same = True
    for python in (True, False):
        label = "Python component (PDController)" if python else "FMU (the shipped FlightController)"
        s = system(python)
        reference = None
        for engine in ("serial", "pool"):
            workers = 1 if engine == "serial" else WORKERS
            start_system = system(python)
            start_system.set("rigid_body.roll0", 0.2)  # (other bytes: the workers set the measured system up afresh)
            startup, _ = timed(sweep(start_system, workers, 1e-4, python), engine)
            wall, rows = timed(sweep(s, n, args.seconds, python), engine)
            stepping = sum(r["stepping_s"] for r in rows) / n
            overhead = (wall - startup) * workers / n - stepping
            numbers = repr([r["roll_rms"] for r in rows])
            reference = reference or numbers
            same &= numbers == reference
            lines.append(f"| {label} | {engine} | {wall:.2f} | {startup:.2f} | {stepping * 1e3:.0f} | "
                         f"{overhead * 1e3:.1f} | {overhead / stepping * 100:.1f} % |")
            print(lines[-1], flush=True)
    lines += ["", f"Rows identical on both engines: {'yes' if same else 'NO'}."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

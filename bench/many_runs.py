"""Many runs: what a sweep costs beyond its simulations, and the tether Monte Carlo's wall time.
Writes docs/generated/bench/MANY_RUNS.md.

    .venv/bin/python bench/many_runs.py [--seconds 4.5] [--runs 40] [--monte-carlo 1000] [--mc-seconds 10]

1. Per engine (serial, the pool of 2 workers, Dask on a LocalCluster of 2 workers): a sweep of
   --runs `flight` runs of --seconds each. Each run's stepping (the compiled loop's calls) is
   timed inside its worker; the engine's start-up is the wall of a sweep of one step per worker
   (processes, the system sent, the FMUs set up). The overhead of a run is what the sweep's
   wall, less the start-up, costs per run and worker beyond the run's stepping. With the FMUs
   set up once per worker (the default) and, for comparison, with a set-up per run.
2. The Monte Carlo of the heading study: --monte-carlo runs of the shipped `heading` system
   with realistic sensing and the tether disturbance (2e-8 N m, one seed per run), --mc-seconds
   each, on the pool of 2 workers and on Dask's 2 workers; the rows must be identical.
"""
import argparse
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # timed_task, for this process and the workers
os.environ["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).resolve().parent)]
                                           + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])

from timed_task import TimedRow, timed_sweep  # noqa: E402 (after the path)
from wriggle import sweep_rows  # noqa: E402
from wriggle.orchestrator import sweep as sw
from wriggle import catalogue
from wriggle.systems import shipped

WORKERS = 2


def sweep_of(system, n, seconds, task=None):
    values = [5.0 + 10.0 * k / max(1, n - 1) for k in range(n)]
    s = sweep_rows.sweep(system, grids=[("controller.wriggle_frequency", values)], stop_time=seconds)
    if task is not None:
        s.task = task
    return s


def timed(sweep, engine, setup_once=True, dask="local"):
    return timed_sweep(sweep, engine, WORKERS, setup_once, dask)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=4.5)
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--monte-carlo", type=int, default=1000)
    ap.add_argument("--mc-seconds", type=float, default=10.0)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "docs" / "generated" / "bench"
                                         / "MANY_RUNS.md"))
    args = ap.parse_args(argv)
    n = args.runs
    load = os.getloadavg()[0]
    flight = shipped("flight")
    # the start-up sweep's system differs by a setting (so its bytes differ): a worker kept from it
    # (Dask's) sets up the measured sweep's system again, as a fresh worker does
    other = shipped("flight")
    other.set("controller.wriggle_stop_time", 1e6)
    lines = ["# Many runs", "",
             f"`python bench/many_runs.py --seconds {args.seconds:g} --runs {n} --monte-carlo {args.monte_carlo} "
             f"--mc-seconds {args.mc_seconds:g}` on {platform.machine()}, {os.cpu_count()} cores, "
             f"{time.strftime('%Y-%m-%d %H:%M')} (load average {load:.2f} when it started).", "",
             f"{n} `flight` runs of {args.seconds:g} s (the summary's variables recorded every 1 ms). Stepping: "
             "the compiled loop's time per run, measured in its worker. Start-up: the wall of a sweep of one step "
             "per worker. Overhead of a run: (the sweep's wall - start-up) x workers / runs - the stepping.", "",
             "| engine | FMUs set up | wall (s) | start-up (s) | stepping per run (ms) | overhead per run (ms) "
             "| overhead / stepping |", "|---|---|---|---|---|---|---|"]
    same = True
    reference = None
    cluster, cluster_start = None, None
    for engine in ("serial", "pool", "dask"):
        address = "local"
        if engine == "dask":  # one cluster for both sweeps of a set-up; its own start-up beside
            t = time.perf_counter()
            cluster = sw.local_cluster(WORKERS)  # (the cluster the sweep makes for dask="local")
            cluster_start = time.perf_counter() - t
            address = cluster.scheduler_address
        for once in (True, False):
            workers = 1 if engine == "serial" else WORKERS
            task = TimedRow()
            startup, _ = timed(sweep_of(other, workers, 1e-4, task), engine, once, address)
            wall, rows = timed(sweep_of(flight, n, args.seconds, task), engine, once, address)
            stepping = sum(r["stepping_s"] for r in rows) / n
            overhead = (wall - startup) * workers / n - stepping
            numbers = repr([r["mean_yaw_rate_deg_s"] for r in rows])  # (exact; NaNs compare as text)
            reference = reference or numbers
            same &= numbers == reference
            label = "once per worker" if once else "per run"
            lines.append(f"| {engine} | {label} | {wall:.2f} | {startup:.2f} | {stepping * 1e3:.0f} | "
                         f"{overhead * 1e3:.1f} | {overhead / stepping * 100:.1f} % |")
            print(f"  {engine:6s} {label:16s} wall {wall:6.2f} s, start-up {startup:5.2f} s, stepping "
                  f"{stepping * 1e3:5.0f} ms, overhead {overhead * 1e3:6.1f} ms ({overhead / stepping * 100:5.1f} %)",
                  flush=True)
    cluster.close()
    lines += ["", f"Dask's start-up is that of its sweeps on a LocalCluster already running; starting the cluster "
              f"took {cluster_start:.2f} s more.", "",
              f"Rows identical on every engine and either set-up: {'yes' if same else 'NO'}.", ""]

    heading = shipped("heading")
    for key, value in catalogue.preset("sensing", "realistic"):
        heading.set(key, value)
    heading.set("rigid_body.disturbance_torque_std", 2e-8)
    mc = sweep_rows.sweep(heading, seeds=args.monte_carlo, stop_time=args.mc_seconds)
    walls, results = {}, {}
    for engine in ("pool", "dask"):
        walls[engine], rows = timed(mc, engine)
        results[engine] = repr([(r["max_heading_error_deg"], r["rms_heading_error_deg"]) for r in rows])
        print(f"  Monte Carlo on {engine}: {walls[engine]:.1f} s", flush=True)
    steps = args.monte_carlo * round(args.mc_seconds / 1e-4)
    lines += ["## The tether Monte Carlo", "",
              f"{args.monte_carlo} runs of the `heading` system (realistic sensing, tether disturbance 2e-8 N m, a "
              f"seed per run), {args.mc_seconds:g} s each: {steps:.3g} steps of 0.1 ms on {WORKERS} workers.", "",
              "| engine | wall (s) | us per step and worker | ratio to the pool |", "|---|---|---|---|"]
    for engine, wall in walls.items():
        lines.append(f"| {engine} | {wall:.1f} | {wall * WORKERS / steps * 1e6:.2f} | {wall / walls['pool']:.2f} |")
    lines += ["", f"Rows identical on both engines: {'yes' if results['pool'] == results['dask'] else 'NO'}."]
    same &= results["pool"] == results["dask"]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

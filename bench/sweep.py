"""Sweep scaling: the same sweep on 1 and 2 worker processes (and on a Dask LocalCluster with
2 workers), same runs, same numbers; writes docs/generated/bench/SWEEP.md.

    .venv/bin/python bench/sweep.py [--runs 8] [--seconds 3.0]
"""
import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from wriggle import sweep_rows
from wriggle.orchestrator import sweep as sw
from wriggle.systems import shipped


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "docs" / "generated" / "bench" / "SWEEP.md"))
    args = ap.parse_args(argv)

    s = shipped("flight-quasi-steady")  # the quasi-steady wings and the piezo drive: runs worth distributing
    s.set("rigid_body.disturbance_torque_std", 5e-8)
    s.set("controller.wriggle_start_time", 0.25 * args.seconds)
    sweep = sweep_rows.sweep(s, grids=[("controller.wriggle_phase", list(np.linspace(-1.57, 1.57, args.runs)))],
                         stop_time=args.seconds)
    times, results = {}, {}
    for label, kw in (("pool, 1 worker", dict(engine="pool", workers=1)),
                      ("pool, 2 workers", dict(engine="pool", workers=2)),
                      ("dask LocalCluster, 2 workers", dict(engine="dask", dask="local", workers=2))):
        t = time.perf_counter()
        rows = sw.execute(sweep, progress=False, **kw)
        times[label] = time.perf_counter() - t
        results[label] = [r["mean_yaw_rate_deg_s"] for r in rows]
        print(f"  {label:30s} {times[label]:6.2f} s", flush=True)
    same = all(np.array_equal(results[k], results["pool, 1 worker"], equal_nan=True) for k in results)
    base = times["pool, 1 worker"]
    lines = ["# Sweep scaling", "",
             f"`python bench/sweep.py --runs {args.runs} --seconds {args.seconds:g}` on {platform.machine()}, "
             f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d')}: {args.runs} runs of the flight system "
             f"({args.seconds:g} s each, quasi-steady wings, disturbance on), wall time of the whole sweep including "
             "process and cluster start-up.", "",
             "| engine | wall (s) | ratio to 1 worker |", "|---|---|---|"]
    for label, t in times.items():
        lines.append(f"| {label} | {t:.2f} | {t / base:.2f} |")
    lines += ["", f"Per-run numbers identical on every engine: {'yes' if same else 'NO'}."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

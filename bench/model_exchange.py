"""What a Model Exchange component costs per communication step, beside FMPy's simulate_fmu on
the same FMU, grid and tolerance. Writes docs/generated/bench/MODEL_EXCHANGE.md.

    .venv/bin/python bench/model_exchange.py [--repeats 5]

Each case is one Reference FMU's Model Exchange build (FMI 2.0) on a grid of communication
points: this master (the FMU a component of a system of one, its solver in the compiled loop)
against fmpy.simulate_fmu(fmi_type="ModelExchange") with the matching solver (CVode for the
adaptive ones, at the same relative tolerance; FMPy's Euler at the same fixed step). A run's
wall covers everything from the FMU file to the result in memory (extraction and instantiation
included), the median of --repeats, the two tools' runs interleaved. The error is the largest
difference from SciPy's DOP853 at rtol 1e-13 over the grid (VanDerPol), so that a speed is read
beside the accuracy it buys.
"""
import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = Path(os.environ.get("WRIGGLE_REFERENCE_FMUS", ROOT / "build" / "reference-fmus"))


def ours(fmu, solver, step, stop):
    from wriggle.orchestrator import run
    from wriggle.orchestrator.system import System

    s = System(name=fmu.stem)
    s.add("m", fmu, implementation="ModelExchange", solver=solver)
    r = run(s, step=step, stop_time=stop, progress=False)
    assert r.completed, r.error
    return r.time, np.column_stack([r["m.x0"], r["m.x1"]]) if "m.x0" in r.columns else None


def fmpy_run(fmu, solver, step, stop):
    from fmpy import simulate_fmu

    kw = dict(fmi_type="ModelExchange", stop_time=stop, output_interval=step, output=["x0", "x1"])
    if solver.name == "euler":
        kw.update(solver="Euler", step_size=solver.step)
    else:
        kw.update(solver="CVode", relative_tolerance=solver.rtol)
    res = simulate_fmu(str(fmu), **kw)
    return res["time"], np.column_stack([res["x0"], res["x1"]])


def error(t, x):
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda _, y: [y[1], (1 - y[0] ** 2) * y[1] - y[0]], (0, t[-1]), [2.0, 0.0], t_eval=t,
                    method="DOP853", rtol=1e-13, atol=1e-13)
    return float(np.max(np.abs(x - sol.y.T)))


def main(argv=None):
    from wriggle.orchestrator.model_exchange import Solver

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "bench" / "MODEL_EXCHANGE.md"))
    args = ap.parse_args(argv)
    fmu = REFERENCE / "2.0" / "VanDerPol.fmu"
    if not fmu.is_file():
        sys.exit(f"{fmu} not found: build the Reference FMUs (../shared/tools/reference-fmus/build.sh)")
    cases = [("VanDerPol, adaptive, rtol 1e-6", Solver("dopri5", rtol=1e-6, atol=1e-6), 0.01, 100.0),
             ("VanDerPol, adaptive, rtol 1e-6, coarse grid", Solver("dopri5", rtol=1e-6, atol=1e-6), 0.5, 100.0),
             ("VanDerPol, Euler at 1 ms", Solver("euler", step=1e-3), 0.01, 100.0)]
    load = os.getloadavg()[0]
    lines = ["# A Model Exchange component against FMPy's simulate_fmu", "",
             f"`python bench/model_exchange.py --repeats {args.repeats}` on {platform.machine()}, {os.cpu_count()} "
             f"cores, {time.strftime('%Y-%m-%d %H:%M')} (load average {load:.2f} when it started).", "",
             "The Reference FMU VanDerPol (FMI 2.0, Model Exchange, mu = 1) over 100 s. This master: the FMU a "
             "component of a system of one, integrated by the compiled loop's dopri5 (or Euler); FMPy: "
             "simulate_fmu(fmi_type='ModelExchange') with CVode at the same relative tolerance (or its Euler at the "
             "same step). Wall: from the FMU file to the result in memory, the median of the repeats, the tools' "
             "runs interleaved. Error: the largest difference from SciPy's DOP853 at rtol 1e-13 on the grid.", "",
             "| case | grid (s) | this master: wall (ms) | per step (us) | error | FMPy: wall (ms) | per step (us) "
             "| error | FMPy / this master |", "|---|---|---|---|---|---|---|---|---|"]
    for label, solver, step, stop in cases:
        n = int(round(stop / step))
        walls = {"ours": [], "fmpy": []}
        errs = {}
        for _ in range(args.repeats):
            for tool, fn in (("ours", ours), ("fmpy", fmpy_run)):
                t0 = time.perf_counter()
                t, x = fn(fmu, solver, step, stop)
                walls[tool].append(time.perf_counter() - t0)
                errs[tool] = error(t, x)
        w = {k: statistics.median(v) for k, v in walls.items()}
        lines.append(f"| {label} | {step:g} | {w['ours'] * 1e3:.1f} | {w['ours'] / n * 1e6:.2f} | {errs['ours']:.1e} | "
                     f"{w['fmpy'] * 1e3:.1f} | {w['fmpy'] / n * 1e6:.2f} | {errs['fmpy']:.1e} | "
                     f"{w['fmpy'] / w['ours']:.1f} |")
        print(lines[-1], flush=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

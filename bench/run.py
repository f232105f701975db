"""Benchmark: the shipped systems on every engine, same SSP, same step, same simulated time.

    .venv/bin/python bench/run.py [--seconds 1.0] [--repeats 3] [--out docs/generated/bench/RESULTS.md]

Engines (each run in its own process, so that peak memory is its own):
  wriggle-kernel   this project's master and its one step loop (native/schedule.hpp)
  wriggle-python   the same master stepped by the tests' Python loop (tests/oracles.py)
  fmpy-ssp         fmpy's own SSP runner (fmpy.ssp.simulation.simulate_ssp) on the exported SSP, the
                   system's parameters passed as its parameter set; its time includes loading the
                   FMUs, which its API does not separate
  fmpy-loop        the plain fmpy loop of fmpy's documentation: getReal/setReal/doStep per call
  libcosim         libcosimpy on the exported SSP (fixed-step Jacobi)
  ecos             ecospy on the exported SSP, where it loads
  monolithic       the same C++ model classes in one C++ loop, no FMI, wired by the master's plan
                   (tests/oracles.py: the floor)

Prints a table and writes it to --out with the machine and versions. Wall time excludes
process start-up and FMU loading: it is the time of the step loop (median of the repeats).
Ratios are to wriggle-kernel, measured in the same run. Peak memory is the process's maximum
resident set size. The memory check runs flight for 5 s and for 60 s on wriggle-kernel."""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the oracles: the Python loop, the monolithic loop

# flight-quasi-steady: the shipped flight system with the blade-element wings and the piezo drive
# swapped in (the heaviest configuration: 20 strips summed one by one since the wings feel the
# body, passive hinge, actuator ODE); flight-quasi-steady-still-air: the same with the wings
# not fed the body's motion (the planform-moment sums)
SYSTEMS = ("kinematics", "stroke-averaged", "flight", "flight-quasi-steady", "flight-quasi-steady-still-air")


def build(name):
    from wriggle.systems import shipped

    if name.startswith("flight-quasi-steady"):
        s = shipped("flight-quasi-steady")
        if name.endswith("still-air"):
            s.connections = [k for k in s.connections if not (k.src == "rigid_body" and k.dst == "wing_aero")]
            s.set("rigid_body.b_w", 2e-4)
        return s
    return shipped(name)
ENGINES = ("wriggle-kernel", "wriggle-python", "fmpy-ssp", "fmpy-loop", "libcosim", "ecos", "monolithic")
STEP = 1e-4


def timed_run(m):
    """The wall time of a Master's run (its step loop), initialized first and closed after."""
    m.initialize()
    try:
        t = time.perf_counter()
        r = m.run(keep=False, progress=False)
        wall = time.perf_counter() - t
    finally:
        m.close()
    assert r.completed, r.error
    return wall


def one(engine, system_name, seconds):
    """Runs in a child process; returns {"wall": s, "steps": n}."""
    s = build(system_name)
    n = int(round(seconds / STEP))
    if engine in ("wriggle-kernel", "wriggle-python"):
        from oracles import master

        wall = timed_run(master(engine.split("-")[1], s, stop_time=seconds, variables=["rigid_body.yaw"],
                                output_interval=1e-3))
    elif engine == "fmpy-ssp":
        from fmpy.ssp.ssd import Parameter, ParameterSet
        from fmpy.ssp.simulation import simulate_ssp

        from wriggle.orchestrator import write_ssp

        # fmpy's runner ignores the components' ParameterBindings; it takes one parameter set
        # whose names are <instance>.<variable>
        pset = ParameterSet(name="default")
        for inst, params in s.parameters.items():
            for name, value in params.items():
                var = s.components[inst].variable(name)
                p = Parameter(name=f"{inst}.{name}")
                p.type = "Real" if var.type == "Real" else ("Boolean" if var.type == "Boolean" else "Integer")
                p.value = repr(float(value)) if p.type == "Real" else (
                    ("true" if value else "false") if p.type == "Boolean" else str(int(value)))
                pset.parameters.append(p)
        with tempfile.TemporaryDirectory() as tmp:
            ssp = write_ssp(s, Path(tmp) / "s.ssp")
            t = time.perf_counter()
            simulate_ssp(str(ssp), stop_time=seconds, step_size=STEP, parameter_set=pset)
            wall = time.perf_counter() - t
    elif engine == "fmpy-loop":
        wall = fmpy_loop(s, n)
    elif engine == "libcosim":
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver

        from wriggle.orchestrator import write_ssp

        log_output_level(CosimLogLevel.ERROR)
        with tempfile.TemporaryDirectory() as tmp:
            ssp = write_ssp(s, Path(tmp) / "s.ssp")
            ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(STEP * 1e9)))
            ex.add_observer(CosimObserver.create_last_value())
            t = time.perf_counter()
            assert ex.simulate_until(target_time=int(round(seconds * 1e9))), "libcosim failed"
            wall = time.perf_counter() - t
    elif engine == "ecos":
        from ecospy import EcosSimulation

        from wriggle.orchestrator import write_ssp
        from wriggle.orchestrator.ssp import PARAMETER_SET

        with tempfile.TemporaryDirectory() as tmp:
            ssp = write_ssp(s, Path(tmp) / "s.ssp")
            with EcosSimulation(ssp_path=str(ssp), step_size=STEP) as sim:
                sim.init(parameter_set=PARAMETER_SET)
                t = time.perf_counter()
                sim.step(n)
                wall = time.perf_counter() - t
    elif engine == "monolithic":
        from oracles import run_monolithic

        t = time.perf_counter()
        run_monolithic(s, seconds, ["rigid_body.yaw"])
        wall = time.perf_counter() - t
    else:
        raise ValueError(engine)
    return {"wall": wall, "steps": n}


def fmpy_loop(s, n):
    """fmpy's documented co-simulation loop, generalised to connections: per step and per
    connected pair one getReal and one setReal (fmpy's list-based wrappers), then doStep."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    from wriggle.orchestrator.plan import execution_order

    order = execution_order(s)
    fmus, dirs = {}, []
    for name in order:
        c = s.components[name]
        d = extract(str(c.fmu))
        dirs.append(d)
        f = FMU2Slave(guid=c.md.guid, unzipDirectory=d, modelIdentifier=c.md.coSimulation.modelIdentifier,
                      instanceName=name)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        for k, v in s.parameters[name].items():
            var = c.variable(k)
            if var.type == "Real":
                f.setReal([var.valueReference], [float(v)])
            elif var.type == "Boolean":
                f.setBoolean([var.valueReference], [bool(v)])
            else:
                f.setInteger([var.valueReference], [int(v)])
        f.enterInitializationMode()
        f.exitInitializationMode()
        fmus[name] = f
    groups = {}
    for k in s.connections:
        g = groups.setdefault((k.src, k.dst), ([], []))
        g[0].append(s.components[k.src].variable(k.src_var).valueReference)
        g[1].append(s.components[k.dst].variable(k.dst_var).valueReference)
    rank = {n: i for i, n in enumerate(order)}
    links = sorted(groups.items(), key=lambda kv: rank[kv[0][1]])
    t0 = time.perf_counter()
    for i in range(n):
        t = i * STEP
        for (a, b), (va, vb) in links:
            fmus[b].setReal(vb, fmus[a].getReal(va))
        for name in order:
            fmus[name].doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
    wall = time.perf_counter() - t0
    for f in fmus.values():
        f.terminate()
        f.freeInstance()
    return wall


def child(engine, system, seconds):
    """Runs one measurement in a fresh process; returns wall, steps and peak RSS (MiB)."""
    p = subprocess.run([sys.executable, __file__, "--child", engine, system, str(seconds)], capture_output=True,
                       text=True, timeout=900)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["failed"])[-1][:160]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def versions():
    out = {"python": platform.python_version()}
    for mod in ("fmpy", "numpy", "libcosimpy", "ecospy"):
        try:
            from importlib.metadata import version

            out[mod] = version(mod)
        except Exception:
            out[mod] = "not installed"
    return out


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, {cpu}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=1.0, help="simulated seconds per run (default 1.0)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "bench" / "RESULTS.md"))
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--child", nargs=3, metavar=("ENGINE", "SYSTEM", "SECONDS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        engine, system, seconds = args.child
        res = one(engine, system, float(seconds))
        res["rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(json.dumps(res))
        return 0

    t_start = time.perf_counter()
    engines = [e for e in args.engines.split(",") if e]
    results = {}
    for system in SYSTEMS:
        for engine in engines:
            runs = [child(engine, system, args.seconds) for _ in range(args.repeats)]
            ok = [r for r in runs if "error" not in r and r.get("wall") is not None]
            if not ok:
                note = next((r.get("error") or r.get("note") for r in runs), "no result")
                results[(system, engine)] = {"note": note}
            else:
                results[(system, engine)] = {"wall": statistics.median(r["wall"] for r in ok),
                                             "steps": ok[0]["steps"], "rss": max(r["rss_mib"] for r in ok)}
            r = results[(system, engine)]
            shown = f"{r['wall']:.3f} s" if "wall" in r else r["note"]
            print(f"  {system:16s} {engine:15s} {shown}", flush=True)
    memory = {sec: child("wriggle-kernel", "flight-quasi-steady", sec) for sec in (5.0, 60.0)}

    lines = ["# Benchmark", "",
             f"`{Path(sys.executable).name} bench/run.py --seconds {args.seconds:g} --repeats {args.repeats}`, "
             f"{time.strftime('%Y-%m-%d')}; the whole benchmark took {time.perf_counter() - t_start:.0f} s.", "",
             f"Machine: {machine()}. Versions: " + ", ".join(f"{k} {v}" for k, v in versions().items()) + ".", "",
             f"{args.seconds:g} s of simulated time at 0.1 ms communication steps ({int(round(args.seconds / STEP))} "
             "macro steps), median of the repeats, each in its own process. Wall time is the step loop only "
             "(no start-up or FMU loading). Ratio: the engine's time over wriggle-kernel's.", "",
             "| system | engine | wall (s) | real-time factor | us per macro step | peak memory (MiB) | ratio to wriggle-kernel |",
             "|---|---|---|---|---|---|---|"]
    for system in SYSTEMS:
        base = results.get((system, "wriggle-kernel"), {}).get("wall")
        for engine in engines:
            r = results[(system, engine)]
            if "wall" not in r:
                lines.append(f"| {system} | {engine} | - | - | - | - | {r['note']} |")
                continue
            rtf = args.seconds / r["wall"]
            us = 1e6 * r["wall"] / r["steps"]
            ratio = f"{r['wall'] / base:.2f}" if base else "-"
            lines.append(f"| {system} | {engine} | {r['wall']:.3f} | {rtf:.2f} | {us:.1f} | {r['rss']:.0f} | {ratio} |")
    lines += ["", "The quasi-steady wings that feel the body against the same wings in still air (the strip-by-strip "
              "sums against the planform moments), per macro step in this run; the goal is at most 1.5x:", "",
              "| engine | feel the body (us) | still air (us) | ratio |", "|---|---|---|---|"]
    for engine in engines:
        coupled = results.get(("flight-quasi-steady", engine), {})
        still = results.get(("flight-quasi-steady-still-air", engine), {})
        if "wall" in coupled and "wall" in still:
            lines.append(f"| {engine} | {1e6 * coupled['wall'] / coupled['steps']:.2f} | "
                         f"{1e6 * still['wall'] / still['steps']:.2f} | {coupled['wall'] / still['wall']:.2f} |")
    lines += ["", "Peak memory against simulated time (flight-quasi-steady, wriggle-kernel, results streamed to nowhere):", "",
              "| simulated time | wall (s) | peak memory (MiB) |", "|---|---|---|"]
    for sec, r in memory.items():
        if "error" in r:
            lines.append(f"| {sec:g} s | - | {r['error']} |")
        else:
            lines.append(f"| {sec:g} s | {r['wall']:.2f} | {r['rss_mib']:.0f} |")
    text = "\n".join(lines) + "\n"
    Path(args.out).write_text(text)
    print()
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

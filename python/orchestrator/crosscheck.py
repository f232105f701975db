"""Cross-tool validation of a system:

1. libcosim (the Open Simulation Platform's engine) runs the SSP this project exports, with
   the same step; this master runs it with the Jacobi scheme, which is libcosim's. Every
   connected output is compared at every step. Ecos (ecospy), where it loads, likewise; it
   reads values after the exchange, so this master records them there for the comparison.
2. Each component alone under ``fmpy.simulate_fmu``, driven by the inputs recorded in this
   master's Jacobi run, must reproduce its recorded outputs. (Jacobi records the outputs after
   each step, before the new inputs reach them, which is when simulate_fmu samples too; for a
   component with direct feedthrough the two conventions differ by one step.)

Both give max absolute and relative differences per component."""
from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from .master import run
from .ssp import write_ssp


def connected_outputs(system):
    seen, out = set(), []
    for k in system.connections:
        key = f"{k.src}.{k.src_var}"
        if key not in seen and system.components[k.src].variable(k.src_var).type == "Real":
            seen.add(key)
            out.append(key)
    return out


def run_libcosim(system, stop_time, step, variables):
    """Rows at t = step, 2 step, ..., of the variables, as libcosim's last-value observer sees
    them after each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(system, Path(tmp) / f"{system.name}.ssp")
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * 1e9)))
        obs = CosimObserver.create_last_value()
        ex.add_observer(obs)
        index = {i.name.decode(): i.index for i in ex.slave_infos()}
        refs = {name: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for name, i in index.items()}
        groups = {}
        for j, key in enumerate(variables):
            inst, _, var = key.partition(".")
            groups.setdefault(inst, ([], []))
            groups[inst][0].append(j)
            groups[inst][1].append(refs[inst][var])
        n = int(round(stop_time / step))
        out = np.empty((n, len(variables)))
        for k in range(n):
            ex.step()
            for inst, (cols, vrs) in groups.items():
                out[k, cols] = obs.last_real_values(index[inst], vrs)
        return out


NOISE = 1e-15  # absolute: differences this small are rounding of quantities that are zero exactly


def compare(a, b, columns):
    """(signal, max abs diff, max abs diff / max |signal|) per column."""
    rows = []
    for j, name in enumerate(columns):
        d = float(np.max(np.abs(a[:, j] - b[:, j]))) if len(a) else 0.0
        scale = float(np.max(np.abs(b[:, j]))) if len(b) else 0.0
        rows.append((name, d, d / scale if scale > 0 else 0.0))
    return rows


def agrees(row, rtol):
    """A compared signal agrees if its difference is within rtol of its size, or is noise."""
    name, d, rel = row
    return d <= NOISE or rel <= rtol


def against_libcosim(system, stop_time=0.5, step=None):
    step = step or system.step
    cols = connected_outputs(system)
    ours = run(system, stop_time=system.start_time + stop_time, step=step, algorithm="jacobi", variables=cols,
               progress=False, summary=False)
    theirs = run_libcosim(system, stop_time, step, cols)
    return compare(ours.data[1:], theirs, cols)


def run_ecos(system, stop_time, step, variables):
    """Rows at t = step, 2 step, ... of the variables in Ecos (ecospy), which reads values after
    it has exchanged them."""
    from ecospy import EcosSimulation

    from .ssp import PARAMETER_SET

    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(system, Path(tmp) / f"{system.name}.ssp")
        n = int(round(stop_time / step))
        out = np.empty((n, len(variables)))
        ids = [v.replace(".", "::", 1) for v in variables]
        with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
            sim.init(parameter_set=PARAMETER_SET)
            for k in range(n):
                sim.step()
                out[k] = [sim.get_real(i) for i in ids]
        return out


def against_ecos(system, stop_time=0.5, step=None):
    step = step or system.step
    cols = connected_outputs(system)
    ours = run(system, stop_time=system.start_time + stop_time, step=step, algorithm="jacobi", variables=cols,
               progress=False, summary=False, record="after-exchange")
    return compare(ours.data[1:], run_ecos(system, stop_time, step, cols), cols)


def ecos_available():
    try:
        import ecospy  # noqa: F401
        return True
    except Exception:  # not installed, or its shared library (needs Debian's libtbb12) does not load
        return False


def replay(system, stop_time=0.5, step=None):
    """Each component under fmpy.simulate_fmu with its recorded inputs; (component.output,
    max abs diff, max rel diff) rows."""
    from fmpy import simulate_fmu

    step = step or system.step
    everything = [f"{c.name}.{v.name}" for c in system.components.values() for v in c.md.modelVariables
                  if v.causality == "output" and v.type == "Real"]
    res = run(system, stop_time=system.start_time + stop_time, step=step, variables=everything, progress=False,
              summary=False, algorithm="jacobi")
    rows = []
    for comp in system.components.values():
        ins = [k for k in system.connections if k.dst == comp.name]
        names = [k.dst_var for k in ins]
        dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
        signal = np.zeros(len(res.time), dtype=dtype)
        signal["time"] = res.time
        for k in ins:
            signal[k.dst_var] = res[f"{k.src}.{k.src_var}"]
        outs = [v.name for v in comp.md.modelVariables if v.causality == "output" and v.type == "Real"]
        sim = simulate_fmu(str(comp.fmu), start_time=system.start_time, stop_time=system.start_time + stop_time,
                           step_size=step, output_interval=step, input=signal if names else None,
                           start_values=dict(system.parameters.get(comp.name, {})), output=outs,
                           apply_default_start_values=False)
        mine = np.column_stack([res[f"{comp.name}.{o}"] for o in outs])
        theirs = np.column_stack([sim[o] for o in outs])
        n = min(len(mine), len(theirs))
        rows += compare(mine[:n], theirs[:n], [f"{comp.name}.{o}" for o in outs])
    return rows


def report(rows, title):
    """A table; the largest relative difference ignores signals whose differences are noise."""
    lines = [title, f"{'signal':34s} {'max abs diff':>14s} {'max rel diff':>14s}"]
    for name, a, r in rows:
        lines.append(f"{name:34s} {a:14.3e} {r:14.3e}" + ("   (noise)" if a <= NOISE and r > 0 else ""))
    worst = max((r for _, a, r in rows if a > NOISE), default=0.0)
    lines.append(f"{'largest relative difference':34s} {'':14s} {worst:14.3e}  (absolute differences <= "
                 f"{NOISE:g} count as rounding noise)")
    return "\n".join(lines), worst

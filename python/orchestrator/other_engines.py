"""One driver per external co-simulation engine: libcosim (the Open Simulation Platform's, through
libcosimpy) and Ecos (through ecospy), each running a System written as an SSP with the same
fixed step. Both the whole-experiment cross-check (crosscheck.py) and the FMI Cross-Check's
form (fmi_cross_check.py) run them through here.

Each returns the rows at t0 + step, t0 + 2 step, ... (one per step, none at the start) of the
given Real variables (``<instance>.<variable>``), with ``inputs`` ({variable: one value per
step}) set before each step: libcosim's rows are its last-value observer's after each step,
Ecos's what it reads after its own exchange."""
from __future__ import annotations

import copy
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .errors import CosimError
from .ssp import PARAMETER_SET, write_ssp


def _steps(system, stop_time, step):
    return int(round((stop_time - system.start_time) / step))


def libcosim_rows(system, stop_time, step, variables, inputs=None):
    """libcosim on ``system`` from its start to ``stop_time``: the rows of ``variables``."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    n = _steps(system, stop_time, step)
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(system, Path(tmp) / "system.ssp")
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * 1e9)))
        obs = CosimObserver.create_last_value()
        ex.add_observer(obs)
        index = {i.name.decode(): i.index for i in ex.slave_infos()}
        refs = {name: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for name, i in index.items()}

        def grouped(keys):
            groups = {}
            for j, key in enumerate(keys):
                inst, _, var = key.partition(".")
                cols, vrs = groups.setdefault(inst, ([], []))
                cols.append(j)
                vrs.append(refs[inst][var])
            return groups

        outs = grouped(variables)
        ins = grouped(list(inputs or {}))
        values = np.column_stack([np.asarray(v, dtype=float) for v in (inputs or {}).values()]) if inputs else None
        man = None
        if ins:
            man = CosimManipulator.create_override()
            ex.add_manipulator(man)
        rows = np.empty((n, len(variables)))
        for k in range(n):
            for inst, (cols, vrs) in ins.items():
                man.slave_real_values(index[inst], vrs, [float(x) for x in values[k, cols]])
            if not ex.step():
                raise CosimError(f"libcosim failed at step {k + 1}")
            for inst, (cols, vrs) in outs.items():
                rows[k, cols] = obs.last_real_values(index[inst], vrs)
        return rows


def own_fmu_files(system, folder):
    """The system with each component on an FMU file of its own: Ecos gives every component of
    one FMU file the parameters of one of them (two instances of one FMU, set apart by a
    parameter, both take the last one's value), so a second component of a file gets a copy of
    it, under its own name, in ``folder``."""
    seen, out = set(), None
    for name, comp in system.components.items():
        path = Path(comp.fmu).resolve()
        if path in seen:
            out = out or copy.deepcopy(system)
            out.swap(name, Path(shutil.copy(path, Path(folder) / f"{name}-{path.name}")))
        seen.add(path)
    return out or system


def ecos_rows(system, stop_time, step, variables, inputs=None):
    """Ecos on ``system`` (each component on a file of its own) from its start to
    ``stop_time``: the rows of ``variables``."""
    from ecospy import EcosSimulation

    n = _steps(system, stop_time, step)
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(own_fmu_files(system, Path(tmp)), Path(tmp) / "system.ssp")
        ids = [v.replace(".", "::", 1) for v in variables]
        in_ids = [(v.replace(".", "::", 1), np.asarray(values, dtype=float)) for v, values in (inputs or {}).items()]
        rows = np.empty((n, len(variables)))
        with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
            sim.init(start_time=system.start_time, parameter_set=PARAMETER_SET)
            for k in range(n):
                for i, values in in_ids:
                    sim.set_real(i, float(values[k]))
                sim.step()
                rows[k] = [sim.get_real(i) for i in ids]
        return rows


def ecos_available():
    """Whether ecospy imports here (its shared library needs Debian's libtbb12)."""
    try:
        import ecospy  # noqa: F401
        return True
    except Exception:  # not installed, or its shared library does not load
        return False

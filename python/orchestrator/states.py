"""FMU states of a running system: every component's serialized state, saved for rollback or to
continue in another process, and restored only into the configuration it was saved from."""
from __future__ import annotations

import math

from .errors import CosimError
from .python_components import refuse


def save(master):
    """{instance: bytes}: the serialized FMU state of every component (fmi2SerializeFMUstate)."""
    refuse(master.system, "saving a state")
    out = {}
    for name, inst in master.instances.items():
        state = inst.call("fmi2GetFMUstate", inst.fmu.getFMUstate)
        try:
            out[name] = bytes(inst.call("fmi2SerializeFMUstate", inst.fmu.serializeFMUstate, state))
        finally:
            inst.fmu.freeFMUstate(state)
    return out


def restore(master, blobs):
    """Sets every component of ``master`` to a state from save(); refused (the FMUs left as they
    were) for a state lacking a component or of another configuration."""
    refuse(master.system, "restoring a state")
    missing = set(master.instances) - set(blobs)
    if missing:
        raise CosimError(f"saved state lacks the component(s) {', '.join(sorted(missing))}")
    before = {name: inst.call("fmi2GetFMUstate", inst.fmu.getFMUstate) for name, inst in master.instances.items()}
    try:
        for name, inst in master.instances.items():
            state = inst.call("fmi2DeSerializeFMUstate", inst.fmu.deSerializeFMUstate, blobs[name])
            try:
                inst.call("fmi2SetFMUstate", inst.fmu.setFMUstate, state)
            finally:
                inst.fmu.freeFMUstate(state)
        differ = differences(master)
        if differ:
            raise CosimError(f"the saved state is of another configuration: {'; '.join(differ[:3])}"
                             + (f" (and {len(differ) - 3} more)" if len(differ) > 3 else "")
                             + "; restore it into a Master of the system it was saved from")
    except BaseException:
        for name, inst in master.instances.items():  # best effort: the error raised is the first one
            try:
                inst.fmu.setFMUstate(before[name])
            except Exception:
                pass
        raise
    finally:
        for name, inst in master.instances.items():
            try:
                inst.fmu.freeFMUstate(before[name])
            except Exception:
                pass


def differences(master):
    """'<key> is A in the state, B in this system' for every parameter where the FMUs and the
    master's system differ (a value the master itself set between steps is its own)."""
    out = []
    system = master.system
    for inst, comp in system.components.items():
        for v in comp.md.modelVariables:
            if v.causality != "parameter" or v.type not in ("Real", "Integer", "Boolean", "Enumeration"):
                continue
            key = f"{inst}.{v.name}"
            want = system.parameters[inst].get(v.name, _start(v))
            got = master.get(key)
            if got in master.set_values.get(key, ()):  # set between steps of this master: its own
                continue
            if want is not None and got != want and not (v.type == "Real" and math.isnan(got) and math.isnan(want)):
                out.append(f"{key} is {got:g} in the state, {want:g} in this system")
    return out


def _start(v):
    """A variable's start value as the FMU holds it before any setting (None without one)."""
    if v.start is None:
        return None
    if v.type == "Real":
        return float(v.start)
    if v.type == "Boolean":
        return str(v.start).lower() in ("true", "1")
    return int(float(v.start))

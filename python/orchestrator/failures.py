"""What a run says when it fails: the message of a call the compiled loop saw fail, or of an
exception raised in the loop, each naming the component with its own words (its last logged
error, on one line) and the time."""
from __future__ import annotations

from .errors import MasterError

# the calls of the compiled loop's Failure (schedule.hpp's Call), by number
CALLS = {1: "fmi2DoStep", 2: "fmi2GetReal", 3: "fmi2SetReal"}
STATUS = "fmi2 status"
FATAL = 4  # fmi2Fatal, fmi3Fatal


def failure_message(master, who, call, status, t, signal):
    """The message of call ``call`` of component ``who`` (its index in execution order) failing
    with ``status`` at t; ``signal``: the index of the played input it was setting (call 4)."""
    inst = master.instances[master.order[who]]
    if status == FATAL:
        inst.fatal = True  # no FMI function may be called again, not even to free it
    if getattr(inst, "interrupted", False):  # a KeyboardInterrupt raised in a Python component's own code
        return f"interrupted at t = {t:.6g} s (a KeyboardInterrupt in {inst.name}: {inst.last_error()})"
    if call == 4:  # a played input value
        u = list(master.plan.inputs)[signal]
        return (f"at t = {t:.6g} s, {inst.name}: setting {u.key} = {u.value_at(t)!r} failed: "
                f"{inst.last_error() or f'{STATUS} {status}'}")
    return f"{inst.name} failed at t = {t:.6g} s: {inst.last_error() or f'{STATUS} {status}'}"


def exception_message(master, exc, t):
    """The message of an exception raised in the loop (the progress bar, an observer...):
    blamed on the component that logged an error, if any, else on the master. A call the master
    made between steps names itself."""
    if isinstance(exc, MasterError):  # "<instance>: <what> failed: <the FMU's message>"
        return f"at t = {t:.6g} s, {exc}"
    culprit = next((x for x in master.instances.values() if x.last_error()), None)
    detail = culprit.last_error() if culprit else str(exc)
    who = culprit.name if culprit else "master"
    return f"{who} failed at t = {t:.6g} s: {detail}"

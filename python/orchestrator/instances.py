"""The master's running components: each the one FMU handle (fmu.Fmu) on the master's shared
extracted copy, and the Plan as the compiled loop (native/kernel.cpp) takes it: components by
index in execution order with the addresses of their FMI functions, links, records and input
values with the kind of their values (values.KINDS)."""
from __future__ import annotations

import ctypes

from .errors import MasterError
from .fmu import Fmu
from .values import KINDS, function_names

_STEPPING = {2: ("fmi2DoStep", "fmi2GetReal", "fmi2SetReal"), 3: ("fmi3DoStep", "fmi3GetFloat64", "fmi3SetFloat64")}


class Running:
    """What the master asks of every running component (an FMU's Instance, a Python object's
    PythonInstance): a call whose failure names it with its own message, and start values."""

    python = False  # (a Python object's: made afresh for every run, never kept by reuse.Kept)

    def call(self, what, fn, *args):
        try:
            return fn(*args)
        except Exception as exc:
            self.failed = True
            raise MasterError(f"{self.name}: {what} failed: {self.last_error() or exc}") from None

    def set_start_values(self, values):
        for name, value in values.items():
            self.set_value(self.comp.variable(name), value)


class Instance(Running, Fmu):
    """A component of the running system: the one FMU handle (fmu.Fmu) on the master's shared
    extracted copy."""

    def __init__(self, comp, unzipdir, start, log="error", model_exchange=False):
        super().__init__(comp.fmu, instance_name=comp.name, log=log, unzipdir=unzipdir, md=comp.md, log_limit=20,
                         model_exchange=model_exchange)
        self.comp = comp
        self.failed = False  # a call through call() failed: the instance is not reused (reuse.py)
        # no stop time is declared to the FMUs: a saved state may be continued past this run's end
        self.call("fmi2SetupExperiment", self.slave.setupExperiment, None, start)
        self.fmu = self.slave
        self.c = self.slave.component

    def reset(self):
        """fmi2Reset / fmi3Reset: the instance as just instantiated, for another run."""
        self.call("fmi2Reset", self.slave.reset)
        self.log.clear()

    def again(self, comp, start):
        """The reset instance as a component of another run (of the same FMU, same name)."""
        self.comp = comp
        self.call("fmi2SetupExperiment", self.slave.setupExperiment, None, start)
        return self

    def address(self, name):
        """The address of one of the FMU's FMI functions (for the compiled loop); 0 if it has none."""
        try:
            return ctypes.cast(getattr(self.slave.dll, name), ctypes.c_void_p).value or 0
        except AttributeError:
            return 0

    def free(self):
        self.close(terminate=True)


def algorithms():
    """{name: description} of the co-simulation algorithms of the compiled loop, in the order of
    its one table (native/algorithm.hpp); gauss-seidel is the master's default."""
    from ._kernel import algorithms as table

    return dict(table())


def schedule_arguments(plan, order, instances, algorithm, record_before_exchange, record_before_inputs=False):
    """The arguments of _kernel.Schedule for ``plan`` over the initialized ``instances``."""
    index = {name: k for k, name in enumerate(order)}
    comps = []
    for inst in (instances[n] for n in order):
        typed = function_names(inst.version)
        getters = [inst.address(typed[k][0]) if k in typed else 0 for k in range(len(KINDS))]
        setters = [inst.address(typed[k][1]) if k in typed else 0 for k in range(len(KINDS))]
        # (a Model Exchange component steps through its driver: no DoStep, no co-simulation status)
        me = inst.driver.address if getattr(inst, "model_exchange", False) else 0
        do_step, get_real, set_real = (inst.address(f) for f in _STEPPING[inst.version])
        status = ((inst.address("fmi2GetBooleanStatus"), inst.address("fmi2GetRealStatus"))
                  if inst.version == 2 and not me else (0, 0))
        comps.append((0 if me else do_step, get_real, set_real, inst.c, inst.version, getters, setters, *status, me))
    links = [(index[L.src], index[L.dst], list(L.src_vr), list(L.dst_vr), L.kind, L.n) for L in plan.links]
    records = [(index[r.instance], list(r.vr), list(r.column), r.kind) for r in plan.records]
    inputs = [(u.point, index[u.instance], u.vr, u.kind, _cell(u.value), list(u.ramp or ())) for u in plan.inputs]
    return comps, links, records, inputs, algorithm, record_before_exchange, record_before_inputs


def _cell(value):
    """An input value as the compiled loop takes it: float, int, or bytes for text."""
    if isinstance(value, str):
        return value.encode("utf-8")
    if isinstance(value, bool):
        return int(value)
    return value

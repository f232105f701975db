"""Oracles of the engine's one step loop (python/orchestrator/native/schedule.hpp), for the tests
and the benchmark; neither is a production path.

- ``PythonLoopMaster`` / ``run_python``: the loop written a second time, in Python: a Master
  whose points are processed by this file's loop over the same Plan and the same FMUs,
  through fmpy's checked FMI calls. Tests hold the two to the same bits.
- ``run_monolithic``: the system's models in one C++ loop with no FMI (the benchmark's
  floor), wired by the same Plan.

    from oracles import run_python
    r = run_python(system, stop_time=0.1)        # as wriggle.orchestrator.run
"""
from __future__ import annotations

import ctypes
import dataclasses

import numpy as np

from wriggle.orchestrator.failures import exception_message
from wriggle.orchestrator.master import Master, StopRequest

ENGINES = ("kernel", "python")  # the compiled loop (production) and this file's Python loop


class _Link:
    def __init__(self, src, dst, src_vrs, dst_vrs):
        n = len(src_vrs)
        self.src, self.dst, self.n = src, dst, n
        self.src_vr = (ctypes.c_uint * n)(*src_vrs)
        self.dst_vr = (ctypes.c_uint * n)(*dst_vrs)
        self.buf = (ctypes.c_double * n)()


class PythonLoopMaster(Master):
    """A Master stepped by the Python loop below (fmpy's FMI wrappers raise on a status above
    Warning, which the loop turns into the run's failure, naming the component that logged it).
    ``rounding``: how the time reaches the FMUs, as other importers pass it (the rows keep
    t_0 + k h): None, t_0 + k h and h; "accumulated", a time summed step by step (t += h);
    "difference", t_0 + k h and the step (k + 1) h - k h."""

    rounding = None

    def initialize(self):
        super().initialize()
        self._t_acc = self.origin
        inst = self.instances
        self.links = [_Link(inst[L.src], inst[L.dst], L.src_vr, L.dst_vr) for L in self.plan.links]
        self.rec = []
        for r in self.plan.records:
            n = len(r.vr)
            self.rec.append((inst[r.instance], (ctypes.c_uint * n)(*r.vr), n, (ctypes.c_double * n)(),
                             np.array(r.column) - 1, r))  # (columns of the row after its time)
        self.signals = {}
        for u in self.plan.inputs:
            self.signals.setdefault(u.point, []).append(u)
        # a ramp sets its value at every later point it covers where the value changes, until
        # the next input of its variable
        nxt = {}
        for u in reversed(self.plan.inputs):
            if u.ramp is not None:
                last, end = u.value, min(int(u.ramp[4]), nxt.get(u.key, 2 ** 62) - 1)
                for i in range(u.point + 1, end + 1):
                    x = u.value_at(self.origin + i * self.step)
                    if x != last:
                        self.signals.setdefault(i, []).insert(0, dataclasses.replace(u, point=i, value=x, ramp=None))
                        last = x
            nxt[u.key] = u.point

    def _transfer(self):
        if self.algorithm == "gauss-seidel":
            for L in self.links:
                L.src.slave.fmi2GetReal(L.src.c, L.src_vr, L.n, L.buf)
                L.dst.slave.fmi2SetReal(L.dst.c, L.dst_vr, L.n, L.buf)
        else:
            for L in self.links:
                L.src.slave.fmi2GetReal(L.src.c, L.src_vr, L.n, L.buf)
            for L in self.links:
                L.dst.slave.fmi2SetReal(L.dst.c, L.dst_vr, L.n, L.buf)

    def _record(self, row):
        for inst, vr, n, buf, idx, r in self.rec:
            if r.kind == 0:
                inst.slave.fmi2GetReal(inst.c, vr, n, buf)
                row[idx] = np.frombuffer(buf, dtype=np.float64, count=n)
            else:  # integers and Boolean: int64 in their 8-byte cells (values.py)
                comp = inst.comp
                by_vr = {v.valueReference: v for v in comp.md.modelVariables}
                cells = [int(inst.get_value(by_vr[x])) for x in r.vr]
                row[idx] = np.array(cells, dtype=np.int64).view(np.float64)

    def _advance(self, k, final):
        s = self._session
        h, t0 = self.step, self.origin
        insts = [self.instances[name] for name in self.order]
        # the recorded values at t are the values transferred at t: read after the sweep in
        # Gauss-Seidel (each source's inputs are set first), before the exchange in Jacobi
        if self.record_first:
            raise NotImplementedError("the Python loop records transferred or after-exchange")
        before = self.algorithm == "jacobi" and not self.record_after
        every = 1 if s.feed else self.record_every
        nb, i_first = 0, s.i
        i = s.i
        try:
            while i < k or (final and i == k):
                t = t0 + i * h
                for u in self.signals.get(i, ()):
                    inst = self.instances[u.instance]
                    inst.call(f"setting {u.key} = {u.value:g}", inst.slave.setReal, [u.vr], [u.value])
                if not before:
                    self._transfer()
                last = final and i == k  # the run's last point: a row, on the output grid or not
                if i % every == 0 or last:
                    if nb == 0:
                        i_first = i
                    row = s.buf[nb]
                    row[0] = t
                    self._record(row[1:])
                    nb += 1
                    if nb == len(s.buf):
                        self._deliver(nb, i_first, last=k if last else None)
                        nb = 0
                if before:
                    self._transfer()
                if i == k:  # the final point: recorded, not stepped
                    s.last = k
                    i += 1
                    break
                if StopRequest.reason:
                    self._fail(f"{StopRequest.reason} at t = {t:.6g} s")
                    break
                t_step, h_step = t, h
                if self.rounding == "accumulated":
                    t_step = self._t_acc
                elif self.rounding == "difference":
                    h_step = (i + 1) * h - i * h
                for inst in insts:
                    inst.slave.fmi2DoStep(inst.c, t_step, h_step, 1)
                self._t_acc += h
                i += 1
                if s.bar:
                    s.bar.update(i - self.i0, t0 + i * h)
        except KeyboardInterrupt:
            self._fail(f"interrupted at t = {t0 + i * h:.6g} s")
        except Exception as exc:
            self._fail(exception_message(self, exc, t0 + i * h))
        finally:
            self._deliver(nb, i_first, last=s.last)
            s.i = i


class AccumulatingLoopMaster(PythonLoopMaster):
    """The Python loop passing the FMUs an accumulated time."""

    rounding = "accumulated"


class DifferenceLoopMaster(PythonLoopMaster):
    """The Python loop passing the FMUs the step as a difference of grid points."""

    rounding = "difference"


def master(engine, system, summary=False, observers=(), **kw):
    """A Master of ``system`` stepped by ``engine``'s loop ("kernel": the production one;
    "python": PythonLoopMaster; "python-accumulated", "python-difference": the Python loop with that
    rounding of the time), with the wriggle summary as an observer if ``summary``."""
    from wriggle.analysis import WriggleSummary

    cls = {"kernel": Master, "python": PythonLoopMaster, "python-accumulated": AccumulatingLoopMaster,
           "python-difference": DifferenceLoopMaster}[engine]
    return cls(system, observers=([WriggleSummary()] if summary else []) + list(observers), **kw)


def run(system, engine="kernel", csv=None, keep=True, progress=None, summary=True, observers=(), **kw):
    """wriggle.analysis.run (the engine's run with the wriggle summary), stepped by ``engine``'s loop."""
    m = master(engine, system, summary=summary, observers=observers, **kw)
    try:
        m.initialize()
        return m.run(csv=csv, keep=keep, progress=progress)
    finally:
        m.close()


def run_python(system, **kw):
    """run() on the Python loop."""
    return run(system, engine="python", **kw)




def run_monolithic(system, stop_time, outputs):
    """The system's models in the benchmark's monolithic loop (wriggle._models.run_monolithic:
    no FMI, the models' Runners called directly), wired by the master's Plan: {output: its
    value at stop_time}."""
    from wriggle import _models
    from wriggle.orchestrator.plan import plan

    p = plan(system)
    index = {name: k for k, name in enumerate(p.order)}
    components = [(system.components[n].md.coSimulation.modelIdentifier, dict(system.parameters.get(n, {})))
                  for n in p.order]
    links = [(index[L.src], a, index[L.dst], b) for L in p.links for a, b in zip(L.src_vr, L.dst_vr)]
    wanted = []
    for key in outputs:
        inst, _, var = key.partition(".")
        wanted.append((index[inst], system.components[inst].variable(var).valueReference))
    n = int(round((stop_time - system.start_time) / system.step))
    return dict(zip(outputs, _models.run_monolithic(components, links, system.step, n, wanted)))

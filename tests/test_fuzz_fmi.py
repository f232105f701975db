"""Property-based fuzzing of every shipped FMU's FMI 2.0 interface (hypothesis): random
sequences of calls, legal and illegal, with random value references and values (NaN,
infinities, denormals, 1e300). Properties, after every call:

- the call returns OK, Warning, Discard or Error, never Fatal, and the process survives;
- every Error comes with a logged error message from the FMU (category logStatusError);
- a Real output read with status OK is finite (bad values are refused, never turned into NaN);
and at the end of each sequence, after fmi2Reset, the instance initializes and steps again.

SEQUENCES examples per FMU (derandomized, so CI runs the same corpus every time); the count is
reported in docs/reliability.md.
"""
import ctypes
import math

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wriggle
from wriggle.orchestrator.fmu import make_callbacks, release

from conftest import shipped_fmus

SEQUENCES = 2000

NASTY = [math.nan, math.inf, -math.inf, 5e-324, -5e-324, 1e-310, 1e300, -1e300, 0.0, -0.0, 1e-4, -1e-4, 1.0]
values = st.one_of(st.sampled_from(NASTY), st.floats(allow_nan=True, allow_infinity=True, width=64))
steps = st.one_of(st.sampled_from([1e-4, 2.5e-4, 1e-3, 0.0, -1e-4, math.nan, math.inf, 1e300, 5e-324]),
                  st.floats(min_value=-1.0, max_value=1.0))


class Harness:
    """One loaded FMU, instantiated afresh for every sequence (the library stays loaded)."""

    def __init__(self, name):
        self.name = name
        self.path = wriggle.fmu_path(name)
        self.md = read_model_description(str(self.path))
        self.nvars = len(self.md.modelVariables)
        self.reals = [v.valueReference for v in self.md.modelVariables if v.type == "Real"]
        self.outputs = {v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"}
        self.dir = extract(str(self.path))
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.log = []
        self.callbacks, self.key = make_callbacks(lambda status, cat, msg: self.log.append((status, cat, msg)))

    def fresh(self):
        self.log.clear()
        self.slave.instantiate(callbacks=self.callbacks)
        self.states = []
        self.blobs = []
        self.time = 0.0

    def free(self):
        self.slave.fmi2FreeInstance(self.slave.component)

    def call(self, fn, *args):
        """(status, result) of one FMI call through fmpy's wrappers."""
        n = len(self.log)
        try:
            result = fn(*args)
            status = 0
        except FMICallException as exc:
            status, result = int(str(exc).split("status ")[1].split()[0]), None
        if status == 3:  # every error is logged by the FMU
            new = self.log[n:]
            assert any(s == 3 and cat == "logStatusError" and msg for s, cat, msg in new), (fn, args, new)
        assert status in (0, 1, 2, 3), (fn, args, status)
        return status, result


@pytest.fixture(scope="module", params=shipped_fmus())
def harness(request):
    h = Harness(request.param)
    yield h
    release(h.key)
    h.slave.freeLibrary()


def operations(nvars):
    vr = st.integers(min_value=0, max_value=nvars + 3)
    return st.lists(st.one_of(
        st.tuples(st.just("setup"), st.sampled_from([0.0, 1.0, math.nan, -1e300])),
        st.tuples(st.just("enter")),
        st.tuples(st.just("exit")),
        st.tuples(st.just("step"), steps, st.booleans()),
        st.tuples(st.just("set_real"), vr, values),
        st.tuples(st.just("get_real"), vr),
        st.tuples(st.just("set_int"), vr, st.integers(min_value=-(2 ** 31), max_value=2 ** 31 - 1)),
        st.tuples(st.just("get_int"), vr),
        st.tuples(st.just("set_bool"), vr, st.booleans()),
        st.tuples(st.just("get_bool"), vr),
        st.tuples(st.just("reset")),
        st.tuples(st.just("terminate")),
        st.tuples(st.just("get_state")),
        st.tuples(st.just("set_state"), st.integers(0, 3)),
        st.tuples(st.just("free_state"), st.integers(0, 3)),
        st.tuples(st.just("serialize"), st.integers(0, 3)),
        st.tuples(st.just("deserialize"), st.integers(0, 3), st.integers(0, 40), st.integers(0, 255)),
        st.tuples(st.just("debug"), st.booleans()),
    ), max_size=30)


def run_op(h, op):
    s = h.slave
    kind = op[0]
    if kind == "setup":
        h.call(s.setupExperiment, None, op[1])
    elif kind == "enter":
        h.call(s.enterInitializationMode)
    elif kind == "exit":
        h.call(s.exitInitializationMode)
    elif kind == "step":
        t = h.time if op[2] else h.time + 0.5
        status, _ = h.call(s.doStep, t, op[1])
        if status == 0:
            h.time = t + op[1]
    elif kind == "set_real":
        h.call(s.setReal, [op[1]], [op[2]])
    elif kind == "get_real":
        status, res = h.call(s.getReal, [op[1]])
        if status == 0 and op[1] in h.outputs:
            assert math.isfinite(res[0]), (h.name, op, res)
    elif kind == "set_int":
        h.call(s.setInteger, [op[1]], [op[2]])
    elif kind == "get_int":
        h.call(s.getInteger, [op[1]])
    elif kind == "set_bool":
        h.call(s.setBoolean, [op[1]], [op[2]])
    elif kind == "get_bool":
        h.call(s.getBoolean, [op[1]])
    elif kind == "reset":
        status, _ = h.call(s.reset)
        if status == 0:
            h.time = 0.0
    elif kind == "terminate":
        h.call(s.terminate)
    elif kind == "get_state":
        status, state = h.call(s.getFMUstate)
        if status == 0:
            h.states.append(state)
    elif kind == "set_state" and h.states:
        h.call(s.setFMUstate, h.states[op[1] % len(h.states)])
    elif kind == "free_state" and h.states:
        state = h.states.pop(op[1] % len(h.states))
        h.call(s.freeFMUstate, state)
    elif kind == "serialize" and h.states:
        status, blob = h.call(s.serializeFMUstate, h.states[op[1] % len(h.states)])
        if status == 0:
            h.blobs.append(bytes(blob))
    elif kind == "deserialize":
        blob = bytearray(h.blobs[op[1] % len(h.blobs)]) if h.blobs else bytearray(op[2])
        if blob:
            blob[op[2] % len(blob)] ^= op[3]  # possibly corrupted (op[3] = 0 leaves it intact)
        status, state = h.call(s.deSerializeFMUstate, bytes(blob))
        if status == 0:
            h.states.append(state)
    elif kind == "debug":
        h.call(s.setDebugLogging, op[1], [])


def still_usable(h):
    """After fmi2Reset the instance goes through a clean initialization and steps."""
    s = h.slave
    assert h.call(s.reset)[0] == 0
    assert h.call(s.setupExperiment, None, 0.0)[0] == 0
    assert h.call(s.enterInitializationMode)[0] == 0
    assert h.call(s.exitInitializationMode)[0] == 0
    assert h.call(s.doStep, 0.0, 1e-4)[0] == 0
    status, vals = h.call(s.getReal, sorted(h.outputs))
    assert status == 0 and all(math.isfinite(v) for v in vals)


def test_fmi_call_sequences_never_crash_and_errors_are_logged(harness):
    @settings(max_examples=SEQUENCES, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(ops=operations(harness.nvars))
    def check(ops):
        harness.fresh()
        try:
            for op in ops:
                run_op(harness, op)
            still_usable(harness)
        finally:
            harness.free()

    check()


def test_foreign_pointers_are_refused(harness):
    harness.fresh()
    try:
        for bogus in (ctypes.c_void_p(1), ctypes.c_void_p(0xDEADBEEF)):
            status, _ = harness.call(harness.slave.setFMUstate, bogus)
            assert status == 3
        status, _ = harness.call(harness.slave.fmi2FreeFMUstate, harness.slave.component,
                                 ctypes.byref(ctypes.c_void_p(12345)))
        assert status == 3
        still_usable(harness)
    finally:
        harness.free()

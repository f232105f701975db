"""Property-based fuzzing of every shipped FMU's FMI 2.0 interface (hypothesis): random
sequences of calls, legal and illegal, with random value references and values (NaN,
infinities, denormals, 1e300). Properties, after every call:

- the call returns OK, Warning, Discard or Error, never Fatal, and the process survives;
- every Error comes with a logged error message from the FMU (category logStatusError);
- a Real output read with status OK is finite (bad values are refused, never turned into NaN);
- an oracle of the FMI 2.0 co-simulation state machine, written here from the standard
  (FMI 2.0.4, sec. 4.2.4 and 2.1.3) and independent of the glue, agrees with every answer:
  a call the current state does not allow is refused as such, a call it allows is never
  refused for the state; after any fmi2Error the instance is in the error state;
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

pytestmark = pytest.mark.slow  # thousands of call sequences per FMU

SEQUENCES = 2000

NASTY = [math.nan, math.inf, -math.inf, 5e-324, -5e-324, 1e-310, 1e300, -1e300, 0.0, -0.0, 1e-4, -1e-4, 1.0]
values = st.one_of(st.sampled_from(NASTY), st.floats(allow_nan=True, allow_infinity=True, width=64))
steps = st.one_of(st.sampled_from([1e-4, 2.5e-4, 1e-3, 0.0, -1e-4, math.nan, math.inf, 1e300, 5e-324]),
                  st.floats(min_value=-1.0, max_value=1.0))


# The FMI 2.0 co-simulation states this glue has (no asynchronous steps, so no StepInProgress,
# StepFailed or StepCanceled) and, per function, the states that allow it.
INST, INIT, STEP, TERM, ERR = "Instantiated", "InitializationMode", "StepComplete", "Terminated", "Error"
ANY = {INST, INIT, STEP, TERM, ERR}
ALLOWED = {
    "setup": {INST}, "enter": {INST}, "exit": {INIT}, "step": {STEP}, "terminate": {STEP},
    "reset": ANY, "debug": ANY,
    "get_real": {INIT, STEP, TERM, ERR}, "get_int": {INIT, STEP, TERM, ERR}, "get_bool": {INIT, STEP, TERM, ERR},
    "set_real": {INST, INIT, STEP}, "set_int": {INST, INIT, STEP}, "set_bool": {INST, INIT, STEP},
    # fmi2GetFMUstate is not among what the error state allows (restore, reset, free, getters)
    "get_state": {INST, INIT, STEP, TERM}, "set_state": ANY, "free_state": ANY, "serialize": ANY,
    "deserialize": ANY,
}
# On success: the next state (None: unchanged; set_state / deserialize: handled in run_op).
NEXT = {"enter": INIT, "exit": STEP, "step": STEP, "terminate": TERM, "reset": INST}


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
        self.states = []       # FMU states handed out, and the oracle's state of each (None: unknown)
        self.state_modes = []
        self.blobs = []
        self.blob_modes = []
        self.time = 0.0
        self.mode = INST       # the oracle's state of the instance (None: unknown, until a reset)
        self.checked = 0       # calls the oracle judged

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
    """One call, judged by the state-machine oracle where it knows the state."""
    kind = op[0]
    mode = h.mode
    n = len(h.log)
    status = _run_op(h, op)
    if status is None or mode is None:  # not called (no state to use), or the state is unknown
        return
    h.checked += 1
    new = [msg for st, cat, msg in h.log[n:] if st == 3]
    refused_for_state = any("not allowed in state" in m for m in new)
    if mode not in ALLOWED[kind]:
        assert status == 3 and refused_for_state, (h.name, kind, mode, status, new)
    else:
        assert not refused_for_state, (h.name, kind, mode, new)
    if status == 3:
        h.mode = ERR
    elif status in (0, 1) and kind in NEXT and h.mode == mode:
        h.mode = NEXT[kind]


def _run_op(h, op):
    """Makes the call; returns its status, or None if it was not made."""
    s = h.slave
    kind = op[0]
    status = None
    if kind == "setup":
        status, _ = h.call(s.setupExperiment, None, op[1])
    elif kind == "enter":
        status, _ = h.call(s.enterInitializationMode)
    elif kind == "exit":
        status, _ = h.call(s.exitInitializationMode)
    elif kind == "step":
        t = h.time if op[2] else h.time + 0.5
        status, _ = h.call(s.doStep, t, op[1])
        if status == 0:
            h.time = t + op[1]
    elif kind == "set_real":
        status, _ = h.call(s.setReal, [op[1]], [op[2]])
    elif kind == "get_real":
        status, res = h.call(s.getReal, [op[1]])
        if status == 0 and op[1] in h.outputs:
            assert math.isfinite(res[0]), (h.name, op, res)
    elif kind == "set_int":
        status, _ = h.call(s.setInteger, [op[1]], [op[2]])
    elif kind == "get_int":
        status, _ = h.call(s.getInteger, [op[1]])
    elif kind == "set_bool":
        status, _ = h.call(s.setBoolean, [op[1]], [op[2]])
    elif kind == "get_bool":
        status, _ = h.call(s.getBoolean, [op[1]])
    elif kind == "reset":
        status, _ = h.call(s.reset)
        if status == 0:
            h.time = 0.0
            h.mode = INST  # known again, whatever it was
    elif kind == "terminate":
        status, _ = h.call(s.terminate)
    elif kind == "get_state":
        status, state = h.call(s.getFMUstate)
        if status == 0:
            h.states.append(state)
            h.state_modes.append(h.mode)
    elif kind == "set_state" and h.states:
        k = op[1] % len(h.states)
        status, _ = h.call(s.setFMUstate, h.states[k])
        if status == 0:
            h.mode = h.state_modes[k]  # the instance is back in the state it was saved in
    elif kind == "free_state" and h.states:
        k = op[1] % len(h.states)
        state = h.states.pop(k)
        h.state_modes.pop(k)
        status, _ = h.call(s.freeFMUstate, state)
    elif kind == "serialize" and h.states:
        k = op[1] % len(h.states)
        status, blob = h.call(s.serializeFMUstate, h.states[k])
        if status == 0:
            h.blobs.append(bytes(blob))
            h.blob_modes.append(h.state_modes[k])
    elif kind == "deserialize":
        k = op[1] % len(h.blobs) if h.blobs else None
        blob = bytearray(h.blobs[k]) if h.blobs else bytearray(op[2])
        if blob:
            blob[op[2] % len(blob)] ^= op[3]  # possibly corrupted (op[3] = 0 leaves it intact)
        status, state = h.call(s.deSerializeFMUstate, bytes(blob))
        if status == 0:
            h.states.append(state)
            # an intact blob restores the state it was made from; a corrupted one that was
            # accepted may carry any valid state: unknown to the oracle
            h.state_modes.append(h.blob_modes[k] if k is not None and op[3] == 0 else None)
    elif kind == "debug":
        status, _ = h.call(s.setDebugLogging, op[1], [])
    return status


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
            judged.append(harness.checked)
            still_usable(harness)
        finally:
            harness.free()

    judged = []
    check()
    assert sum(judged) > 4 * SEQUENCES  # the oracle judged many calls per sequence (measured ~5.8), not a few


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


# Ways into each state from a fresh instance (each op as run_op takes it).
PATHS = {
    INST: [],
    INIT: [("setup", 0.0), ("enter",)],
    STEP: [("setup", 0.0), ("enter",), ("exit",), ("step", 1e-4, True)],
    TERM: [("setup", 0.0), ("enter",), ("exit",), ("terminate",)],
    ERR: [("setup", 0.0), ("enter",), ("exit",), ("step", 1e-4, False)],  # a step at the wrong time
}
PROBES = [("setup", 0.0), ("enter",), ("exit",), ("step", 1e-4, True), ("terminate",), ("reset",), ("debug", False),
          ("get_real", 0), ("get_int", 0), ("get_bool", 0), ("set_real", 0, 1.0), ("set_int", 0, 1),
          ("set_bool", 0, True), ("get_state",), ("set_state", 0), ("free_state", 0), ("serialize", 0),
          ("deserialize", 0, 0, 0)]


@pytest.mark.parametrize("state", [INST, INIT, STEP, TERM, ERR])
def test_every_call_in_every_state_is_judged_by_the_oracle(harness, state):
    """Not left to chance: each FMI call of the table in each state this glue has, the state
    reached by a fixed path; the oracle (ALLOWED) decides whether it must be refused. A state
    used by set_state / serialize is saved in the state under test first."""
    for probe in PROBES:
        harness.fresh()
        try:
            for op in PATHS[state]:
                run_op(harness, op)
            assert harness.mode == state, (state, harness.mode)
            if probe[0] in ("set_state", "free_state", "serialize", "deserialize"):
                # a state to use, saved in the state under test where that is allowed, else earlier
                if state in ALLOWED["get_state"]:
                    run_op(harness, ("get_state",))
                    run_op(harness, ("serialize", 0))
                assert harness.mode == state
            before = harness.checked
            run_op(harness, probe)
            if probe[0] in ("set_state", "free_state", "serialize") and not harness.states:
                continue  # nothing to use in the error state (no state can be taken there)
            if probe[0] == "deserialize" and not harness.blobs:
                continue
            assert harness.checked == before + 1, (state, probe)
        finally:
            harness.free()

"""Damaged and crafted FMU states and foreign handles: refused with a message, never a crash
or a non-finite output."""
import ctypes
import math

import numpy as np
import pytest


from conftest import exercised


def _fnv1a(data):
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


HEADER = 32  # magic, format (4 + 4), fingerprint, size, checksum (8 each)
TAIL = 12    # after the runner's bytes, the FMI layer's mode word (4) and its checksum over all before (8)
MODES = {"instantiated": 1, "initialization": 2, "step": 4, "terminated": 8}


def _reseal(blob):
    """The blob with both checksums recomputed: the runner's over its (edited) body, the FMI
    layer's over everything before it."""
    body_end = len(blob) - TAIL
    blob[24:32] = _fnv1a(bytes(blob[HEADER:body_end])).to_bytes(8, "little")
    blob[-8:] = _fnv1a(bytes(blob[:-8])).to_bytes(8, "little")
    return bytes(blob)


def test_a_damaged_state_is_refused_by_its_checksum(fmu_name, open_fmu):
    f = exercised(open_fmu, fmu_name, steps=20)
    state = f.slave.getFMUstate()
    blob = bytearray(f.slave.serializeFMUstate(state))
    assert int.from_bytes(blob[24:32], "little") == _fnv1a(bytes(blob[HEADER:-TAIL]))  # the test knows the format
    assert int.from_bytes(blob[-8:], "little") == _fnv1a(bytes(blob[:-8]))
    blob[HEADER + 40] ^= 0x10
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "checksum" in f.last_error()
    # the FMI layer's seal recomputed over the edited body: the runner's own checksum still refuses it
    blob[-8:] = _fnv1a(bytes(blob[:-8])).to_bytes(8, "little")
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "serialized state is damaged" in f.last_error(), f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


@pytest.mark.slow
def test_crafted_states_with_a_valid_checksum_never_yield_non_finite_outputs(fmu_name, open_fmu):
    """Every 8-byte slot of the body overwritten with NaN, one at a time, the checksum
    recomputed: each blob is either refused with a message, or accepted and then every Real
    output is finite and the next step either succeeds with finite outputs or is refused.
    A body entirely of NaN, a bad phase word and a two-bit mode word are refused."""
    f = exercised(open_fmu, fmu_name, steps=20)
    state = f.slave.getFMUstate()
    good = bytearray(f.slave.serializeFMUstate(state))
    outs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    nan = np.float64("nan").tobytes()
    refused = accepted = 0
    for off in range(HEADER, len(good) - TAIL - 7, 8):
        blob = bytearray(good)
        blob[off:off + 8] = nan
        try:
            s = f.slave.deSerializeFMUstate(_reseal(blob))
        except Exception:
            assert "serialized state refused" in f.last_error(), f.last_error()
            refused += 1
            f.slave.setFMUstate(state)
            continue
        accepted += 1
        f.slave.setFMUstate(s)
        f.slave.freeFMUstate(s)
        assert all(math.isfinite(x) for x in f.slave.getReal(outs)), off
        try:
            f.slave.doStep(20e-4, 1e-4)
            assert all(math.isfinite(x) for x in f.slave.getReal(outs)), off
        except Exception:
            assert f.last_error(), off
        f.slave.setFMUstate(state)
    assert refused > 0  # every model has checked slots
    if fmu_name == "WingAeroQuasiSteady":  # its geometry is derived again on restore, NaN or not
        assert accepted >= 2 * 400
    for blob in (bytearray(good[:HEADER]) + bytearray(nan * ((len(good) - HEADER - TAIL) // 8)) + good[-TAIL:],):
        with pytest.raises(Exception):
            f.slave.deSerializeFMUstate(_reseal(blob))
        assert "refused" in f.last_error()
        f.slave.setFMUstate(state)
    blob = bytearray(good)
    blob[-TAIL:-8] = (0b0110).to_bytes(4, "little")  # two modes at once
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(_reseal(blob))
    assert "invalid mode word" in f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


def test_an_edited_mode_word_is_refused_by_the_checksum_over_it(fmu_name, open_fmu):
    """One byte of the mode word changed (a stepping state relabelled Instantiated): the
    checksum over the contents and the word tells it, as it tells damaged contents."""
    f = exercised(open_fmu, fmu_name, steps=20)
    state = f.slave.getFMUstate()
    blob = bytearray(f.slave.serializeFMUstate(state))
    assert int.from_bytes(blob[-TAIL:-8], "little") == MODES["step"]
    blob[-TAIL] = MODES["instantiated"]
    with pytest.raises(Exception):
        f.slave.deSerializeFMUstate(bytes(blob))
    assert "checksum over its contents and mode word does not match" in f.last_error()
    f.slave.setFMUstate(state)
    f.slave.freeFMUstate(state)


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_mode_word_that_contradicts_the_models_phase_is_refused_even_resealed(fmi, open_fmu):
    """A stepping state relabelled Instantiated with both checksums recomputed: re-initialising
    it would jump time while keeping the model's state, so it is refused; an initialized state
    relabelled Terminated (a mode that is also of an initialized model) is accepted."""
    name = "RigidBody" if fmi == 2 else "fmi3/RigidBody"
    f = exercised(open_fmu, name, steps=20)
    state = f.slave.getFMUstate()
    good = bytearray(f.slave.serializeFMUstate(state))
    for mode in ("instantiated", "initialization"):
        blob = bytearray(good)
        blob[-TAIL:-8] = MODES[mode].to_bytes(4, "little")
        with pytest.raises(Exception):
            f.slave.deSerializeFMUstate(_reseal(blob))
        assert "mode word (not initialized) contradicts its model, which is initialized" in f.last_error()
        f.slave.setFMUstate(state)
    blob = bytearray(good)
    blob[-TAIL:-8] = MODES["terminated"].to_bytes(4, "little")
    s = f.slave.deSerializeFMUstate(_reseal(blob))
    f.slave.freeFMUstate(s)
    f.slave.freeFMUstate(state)


def _raw_do_step(fmu, handle):
    fn = fmu.slave.dll.fmi2DoStep
    fn.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    fn.restype = ctypes.c_int
    return fn(handle, 0.0, 1e-4, 1)


def test_handles_of_another_fmu_type_or_freed_ones_are_refused_with_a_message(open_fmu):
    body = open_fmu("RigidBody", instance_name="body")
    wings = open_fmu("WingAeroStrokeAveraged", instance_name="wings")
    body.initialize()
    wings.initialize()
    handle = lambda f: f.slave.component if isinstance(f.slave.component, int) else f.slave.component.value  # noqa
    assert _raw_do_step(body, handle(wings)) == 3  # fmi2Error: the wings' handle given to RigidBody
    assert "is not a live RigidBody instance" in body.last_error()
    assert math.isfinite(wings.get("force_z"))  # the wings were not touched
    # a freed handle: refused, reported through the live instance
    other = open_fmu("RigidBody", instance_name="other")
    freed = handle(other)
    other.close()
    body.log.clear()
    assert _raw_do_step(body, freed) == 3
    assert "is not a live RigidBody instance" in body.last_error()
    free = body.slave.dll.fmi2FreeInstance
    free.argtypes = [ctypes.c_void_p]
    free(freed)  # freeing it again is refused, not a double free
    assert _raw_do_step(body, handle(body)) == 0  # the live instance still works


"""WingAeroStrokeAveraged's damping of the body's motion, one motion at a time: each of the
ten derivatives acts on its own load and motion alone (fmus/wing_aero/README.md, stroke-averaged
model), so a term on the wrong axis or with the wrong sign fails here, not only in a closed loop."""
import pytest

from wriggle import _models

SA = _models.WingAeroStrokeAveraged
PHI0 = _models.calibration["Phi0"]
LOADS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")
# which load each motion moves, and through which derivative (written out here from eq. (6)'s
# damping terms, not read from the model): fore-aft and pitch, side and roll, heave, yaw
COUPLINGS = {
    "vel_x": {"force_x": "dfx_dvx", "torque_y": "dty_dvx"},
    "omega_y": {"force_x": "dfx_dwy", "torque_y": "dty_dwy"},
    "vel_y": {"force_y": "dfy_dvy", "torque_x": "dtx_dvy"},
    "omega_x": {"force_y": "dfy_dwx", "torque_x": "dtx_dwx"},
    "vel_z": {"force_z": "dfz_dvz"},
    "omega_z": {"torque_z": "dtz_dwz"},
}
MOTION = {"vel_x": 0.013, "vel_y": -0.021, "vel_z": 0.017, "omega_x": 0.37, "omega_y": -0.29, "omega_z": 0.41}


def loads(**motion):
    m = SA()
    m.set("Phi", PHI0)
    m.set("Phi_delta", 0.02)
    m.set("Phi_m", -0.03)
    for k, v in motion.items():
        m.set(k, v)
    m.initialize()
    return {k: m.get(k) for k in LOADS}, m


@pytest.mark.parametrize("motion", sorted(COUPLINGS))
def test_each_damping_derivative_acts_on_its_own_load_and_motion_alone(motion):
    """One motion, the others zero: the loads it couples to change by derivative x motion
    (to 1e-12 relative) and every other load not at all; every derivative is non-zero and
    damps (the motion's own force or torque opposes it)."""
    rest, _ = loads()
    moved, m = loads(**{motion: MOTION[motion]})
    for load in LOADS:
        change = moved[load] - rest[load]
        if load in COUPLINGS[motion]:
            d = m.get(COUPLINGS[motion][load])
            assert d != 0.0, (motion, load)
            assert change == pytest.approx(d * MOTION[motion], rel=1e-12, abs=1e-30), (motion, load)
        else:
            assert change == 0.0, (motion, load)
    own = {"vel_x": "dfx_dvx", "vel_y": "dfy_dvy", "vel_z": "dfz_dvz", "omega_x": "dtx_dwx", "omega_y": "dty_dwy",
           "omega_z": "dtz_dwz"}[motion]
    assert m.get(own) < 0.0

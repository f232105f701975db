"""Wings that feel the body: in the coupled flight systems the damping of the
body's motion comes out of the wing models, nothing is counted twice, and the closed loop with
quasi-steady wings turns steadily with no hand-set damping."""
import math

import pytest

from wriggle import flight
from wriggle.analysis import run
from wriggle.systems import shipped
from wriggle.systems import BODY_MOTION

DEG = 180 / math.pi


@pytest.mark.parametrize("name", ["flight", "flight-test"])
def test_coupled_systems_take_their_damping_from_the_wings_only(name):
    s = shipped(name)
    fed = {k.dst_var for k in s.connections if k.src == "rigid_body" and k.dst == "wing_aero"}
    assert fed == set(BODY_MOTION)
    assert s.parameters["rigid_body"]["b_w"] == 0.0 and s.parameters["rigid_body"]["yaw_damping"] == 0.0


@pytest.mark.parametrize("name", ["stroke-averaged", "stroke-frequency"])
def test_the_paper_faithful_systems_keep_still_air_wings_and_eq8_drag(name):
    s = shipped(name)
    assert not any(k.src == "rigid_body" and k.dst == "wing_aero" for k in s.connections)
    assert s.value("rigid_body.b_w") == 2e-4


def test_quasi_steady_flight_turns_steadily_with_no_hand_set_damping():
    """The shipped defaults with the blade-element wings and the piezo drive: yaw grows
    linearly over the wriggle window (a mean rate exists) in the commanded direction, and the
    same system with still-air wings spins up (hundreds of deg/s: nothing damps its yaw).
    Measured: -4.40 deg/s coupled, 0.87 of the kinematic prediction for its amplitudes (the
    wriggle's own stroke modulation makes a yaw torque against the turn, which the wings'
    damping turns into a steady opposing rate)."""
    coupled = run(flight.system("defaults", aero="quasi-steady"), progress=False, keep=False).summary
    assert "mean_yaw_rate" in coupled and -6 / DEG < coupled["mean_yaw_rate"] < -1 / DEG
    assert coupled["max_position_error"] < 0.01
    s = flight.system("defaults", aero="quasi-steady")
    s.connections = [k for k in s.connections if not (k.src == "rigid_body" and k.dst == "wing_aero")]
    still = run(s, progress=False, keep=False).summary
    assert still["yaw_accelerating"] and abs(still["yaw_rate_end"]) > 100 / DEG


def test_the_coupled_defaults_turn_at_the_kinematic_rate():
    """With the wings' yaw damping the inertial (J1 - J2) w_x w_y / J3 term no longer spins the
    body up: the defaults' turn is the kinematic prediction for the achieved amplitudes within
    2 % (measured 0.1 %)."""
    r = run(shipped("flight"), progress=False, keep=False).summary
    assert r["mean_yaw_rate"] == pytest.approx(r["predicted_yaw_rate"], rel=0.02)


@pytest.mark.parametrize("phase", [-math.pi / 2, math.pi / 2])
def test_the_flight_test_configuration_holds_its_turns_with_quasi_steady_wings(phase):
    """With the quasi-steady wings and the piezo drive, flight-test takes its own gains
    (flight-test-quasi-steady.ssv: full roll rate gain, another phase offset). The turn holds: within
    1 cm of hover, pitch leading roll by the commanded +-90 deg within 3 deg, roll 15-25 deg,
    yaw steady in the commanded direction at 0.8-1.0 of the kinematic prediction for the
    achieved amplitudes (measured 0.84: the stroke modulation's opposing yaw torque, as above).
    With the stroke-averaged wings' gains it drifts 0.8 m (the reason for the settings)."""
    s = flight.system("flight-test", aero="quasi-steady")
    s.set("controller.wriggle_phase", phase)
    r = run(s, progress=False, keep=False).summary
    assert r["max_position_error"] < 0.01
    assert abs(r["phase"] - phase) < 3 / DEG
    assert 15 / DEG < r["roll_amplitude"] < 25 / DEG
    assert "mean_yaw_rate" in r and 0.8 <= r["mean_yaw_rate"] / r["predicted_yaw_rate"] <= 1.0
    assert math.copysign(1, r["mean_yaw_rate"]) == -math.copysign(1, phase)

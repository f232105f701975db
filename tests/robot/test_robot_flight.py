"""The robot configuration (flight-robot, heading-robot): the paper's flights as its robot
flew them, quasi-steady wings with their mass, the piezo drive and motion capture alone.
Its 10 deg setpoints give the paper's 20 deg of roll and 10 of pitch; the resonance comes
from the loop's parts, so taking one away (the drive's dynamics, the cameras' latency, the
rate filter) takes it away; the heading step meets the goals of a flight with this sensing."""
import math

import pytest

from wriggle import flight
from wriggle import heading as hd
from wriggle.analysis import run
from wriggle.orchestrator.units import DEG_PER_RAD

LEFT = -math.pi / 2


def left_turn(**settings):
    s = flight.system("robot", settings=[(k.replace("__", "."), v) for k, v in settings.items()])
    s.set("controller.wriggle_phase", LEFT)
    r = run(s, variables=["rigid_body.yaw"], output_interval=1e-2, progress=False)
    assert r.completed, r.error
    sm = r.summary
    return sm["roll_amplitude"] * DEG_PER_RAD, sm["pitch_amplitude"] * DEG_PER_RAD, sm["phase"] * DEG_PER_RAD, sm


def test_ten_degree_setpoints_give_twenty_of_roll_and_ten_of_pitch():
    """Measured 18.7 / 10.3 deg, pitch leading by -89.3 deg, +85 deg/s: one rate gain for both
    axes, no roll scale."""
    roll, pitch, phase, sm = left_turn()
    assert 18.0 < roll < 22.0 and 9.0 < pitch < 11.5
    assert phase == pytest.approx(-90.0, abs=3.0)
    assert sm["mean_yaw_rate"] * DEG_PER_RAD > 80.0  # a left turn, yaw growing
    s = flight.system("robot")
    assert s.value("controller.roll_rate_gain_scale") == 1.0


@pytest.mark.slow
@pytest.mark.parametrize("setting,value,check", [
    # an ideal drive: the same gains make pitch the larger (measured 10.2 roll, 15.1 pitch)
    ("controller__actuator", 1, lambda roll, pitch: pitch > 1.3 * roll),
    # no camera latency: the resonance weakens (13.0 / 9.5)
    ("sensors__mocap_latency", 0.0, lambda roll, pitch: roll < 15.5),
    # the raw differences, unfiltered: less lag, less resonance (9.5 / 6.8)
    ("sensors__rate_filter_frequency", 0.0, lambda roll, pitch: roll < 13.0),
])
def test_the_resonance_comes_from_the_loops_parts(setting, value, check):
    roll, pitch, _, _ = left_turn(**{setting: value})
    assert check(roll, pitch), (roll, pitch)


def test_the_heading_step_settles_within_two_seconds():
    """+90 deg from hover with the cameras alone: measured 1.32 s to within 5 deg, 1.8 deg of
    overshoot, 3.2 mm from the hover point horizontally and 3.6 mm from its height (the goals:
    2 s, 10 deg, 10 mm)."""
    r, s = hd.step_response(math.pi / 2, aero=None, configuration="robot", stop_time=4.0)
    assert r.completed, r.error
    t_step = s.value("controller.wriggle_start_time")
    m = hd.metrics(r.time, r["rigid_body.yaw"], math.pi / 2, t_step, r["rigid_body.pos_x"], r["rigid_body.pos_y"],
                   pos_z=r["rigid_body.pos_z"], z0=s.value("rigid_body.pos0_z"))
    assert m.step == pytest.approx(math.pi / 2, abs=0.01)  # the yaw the step starts from is the hover's
    assert m.settling_time < 2.0
    assert m.overshoot < 10 / DEG_PER_RAD
    assert m.position_excursion < 10e-3
    assert m.position_excursion > 0.0
    assert m.height_excursion < 10e-3  # measured 3.6 mm


def test_the_robot_configuration_refuses_stroke_averaged_wings():
    with pytest.raises(ValueError, match="quasi-steady"):
        flight.system("robot", aero="stroke-averaged")
    with pytest.raises(ValueError, match="quasi-steady"):
        hd.system("stroke-averaged", configuration="robot")


def test_the_attitude_integrals_learn_the_robots_trim_torques_in_hover():
    """The paper's adaptive controller learnt roll and pitch trim torques in a hover before
    each flight; here the attitude integrals do. A robot built with 0.2 uN m of roll and -0.2
    of pitch offset (rigid_body.disturbance_bias_x/y) hovers 2-3 s after the start within
    about 2 mm of its point (measured 1.9 / 1.1 mm); without the integrals the position loop
    takes the offset up with a lean, 8.6 / 7.4 mm off. The wings' aerodynamic roll torque
    cancels the offset either way (-0.20 uN m; the command for it is -0.27 uN m, the body's
    120 Hz rocking lowering what a command buys)."""
    def offset(ki):
        settings = [("rigid_body.disturbance_bias_x", 2e-7), ("rigid_body.disturbance_bias_y", -2e-7),
                    ("controller.wriggle_start_time", 10.0), ("controller.wriggle_stop_time", 10.0)]
        if ki is not None:
            settings.append(("controller.ki_attitude", ki))
        r = run(flight.system("robot", settings=settings, stop_time=3.0),
                variables=["rigid_body.pos_x", "rigid_body.pos_y", "wing_aero.torque_x", "wing_aero.inertial_torque_x"],
                output_interval=1e-4, progress=False)
        m = r.time >= 2.0
        aero = r["wing_aero.torque_x"][m] - r["wing_aero.inertial_torque_x"][m]  # wing_inertia included
        assert aero.mean() == pytest.approx(-2.0e-7, rel=0.05)
        return math.hypot(r["rigid_body.pos_x"][m].mean(), r["rigid_body.pos_y"][m].mean())
    learnt, without = offset(None), offset(0.0)
    assert without > 5e-3
    assert learnt < without / 3

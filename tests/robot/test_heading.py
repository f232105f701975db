"""Heading regulation by wriggle: the controller's heading mode through the master (steps both
ways, a steady yaw torque rejected by the integral, the short way round, bad settings
refused), the master playing a signal into an input (a mission file), and the figures of
merit against a response whose numbers are known in closed form."""
import math

import numpy as np
import pytest

from wriggle import heading as hd
from wriggle.orchestrator import Master
from oracles import master, run
from wriggle.systems import shipped
from wriggle.orchestrator.system import CosimError

from wriggle.orchestrator.units import RAD_PER_DEG
VARS = ["rigid_body.yaw", "controller.heading_error", "controller.yaw_rate_command", "controller.yaw_setpoint",
        "rigid_body.pos_x", "rigid_body.pos_y"]


def heading_run(target_deg, stop=4.0, name="heading", **settings):
    s = shipped(name)
    s.set("controller.yaw_setpoint", target_deg * RAD_PER_DEG)
    for k, v in settings.items():
        s.set(k.replace("__", "."), v)
    return run(s, stop_time=stop, variables=VARS, output_interval=1e-3, progress=False), s


def test_metrics_of_a_first_order_response_are_its_closed_form_numbers():
    """yaw = A (1 - exp(-(t - t0)/tau)) from t0: 90 % at tau ln 10, 10 % to 90 % in tau ln 9,
    within 5 deg of A for good from tau ln(A / 5 deg), no overshoot, no steady error after 20
    tau. The grid is 0.1 ms, so the times agree to a step."""
    tau, A, t0 = 0.2, 90 * RAD_PER_DEG, 0.5
    t = np.arange(0, 5.0 + 1e-9, 1e-4)
    yaw = np.where(t < t0, 0.0, A * (1 - np.exp(-(t - t0) / tau)))
    m = hd.metrics(t, yaw, A, t0, pos_x=0.001 * np.sin(t), pos_y=0 * t, pos_z=0.1 + 0.002 * np.cos(t), z0=0.1)
    assert m.step == pytest.approx(A)
    assert m.rise_time == pytest.approx(tau * math.log(10), abs=2e-4)
    assert m.rise_10_90 == pytest.approx(tau * math.log(9), abs=2e-4)
    assert m.settling_time == pytest.approx(tau * math.log(90 / 5), abs=2e-4)
    assert m.overshoot == 0.0 and abs(m.steady_error) < 1e-8  # exp(-22) of 90 deg
    assert m.position_excursion == pytest.approx(0.001, rel=1e-3)
    assert m.height_excursion == pytest.approx(0.002, rel=1e-6)  # |cos| is 1 at 2 pi, after the step
    # an overshooting response, and one that never settles
    m2 = hd.metrics(t, yaw * 1.1, A, t0)
    assert m2.overshoot == pytest.approx(0.1 * A, rel=1e-3) and math.isnan(m2.settling_time)
    # the step is taken the short way: 350 deg from 0 is a step of -10 deg
    assert hd.metrics(t, -yaw / 9, 350 * RAD_PER_DEG, t0).step == pytest.approx(-10 * RAD_PER_DEG)
    # a step of 179 deg that the loop takes the other way round is measured as it went, settling
    m4 = hd.metrics(t, -yaw * 181 / 90, 179 * RAD_PER_DEG, t0)
    assert m4.step == pytest.approx(-181 * RAD_PER_DEG) and abs(m4.steady_error) < 1e-8
    assert m4.settling_time == pytest.approx(tau * math.log(181 / 5), abs=2e-4)
    # half a turn either way is the short way: measured the way the yaw went, it settles
    for sign in (1, -1):
        m3 = hd.metrics(t, sign * 2 * yaw, 180 * RAD_PER_DEG, t0)
        assert m3.step == pytest.approx(sign * math.pi) and m3.settling_time == pytest.approx(
            tau * math.log(180 / 5), abs=2e-4) and abs(m3.steady_error) < 1e-8


def test_a_lost_run_has_no_step_figures_whatever_its_yaw_did():
    """The same yaw settling as above, the body sinking 3 m (or drifting 0.3 m sideways) after
    the step: the run is lost and its rise, settling, overshoot and error are nan, its
    excursions kept; just inside the hover limit it is a step with its figures."""
    tau, A, t0 = 0.2, 90 * RAD_PER_DEG, 0.5
    t = np.arange(0, 5.0 + 1e-9, 1e-4)
    yaw = np.where(t < t0, 0.0, A * (1 - np.exp(-(t - t0) / tau)))
    after = np.clip(t - t0, 0.0, None)
    for pos_x, pos_z in ((0 * t, -0.7 * after), (0.07 * after, 0 * t)):
        m = hd.metrics(t, yaw, A, t0, pos_x=pos_x, pos_y=0 * t, pos_z=pos_z, z0=0.0)
        assert m.lost and m.row()["lost"] == 1.0
        for figure in (m.rise_time, m.rise_10_90, m.settling_time, m.overshoot, m.steady_error):
            assert math.isnan(figure)
        assert max(m.position_excursion, m.height_excursion) > 0.3
    kept = hd.metrics(t, yaw, A, t0, pos_x=0 * t, pos_y=0 * t, pos_z=0.9 * hd.LOST * after / after.max(), z0=0.0)
    assert not kept.lost and kept.settling_time == pytest.approx(tau * math.log(90 / 5), abs=2e-4)


@pytest.mark.parametrize("target", [90.0, -30.0])
def test_heading_steps_settle_inside_the_band_in_both_directions(target):
    """Steps from hover at 0.5 s settle within 5 deg and stay there, turning the right way; the
    loop uses the wriggle, not a yaw torque (the controller commands none)."""
    r, s = heading_run(target)
    m = hd.metrics(r.time, r["rigid_body.yaw"], target * RAD_PER_DEG, 0.5, r["rigid_body.pos_x"], r["rigid_body.pos_y"])
    assert math.isfinite(m.settling_time) and m.settling_time < 2.5, m
    assert abs(m.steady_error) < 2.5 * RAD_PER_DEG  # the hold band is 2 deg (measured 1.2 and 1.6 deg)
    assert m.overshoot < 5 * RAD_PER_DEG and m.position_excursion < 0.01
    assert np.sign(r["rigid_body.yaw"][2000]) == np.sign(target)  # already turning, the right way, at 2 s
    before = r.time < 0.5
    assert np.all(r["rigid_body.yaw"][before] == 0.0)  # nothing turns before the loop starts


def test_a_steady_yaw_torque_is_rejected_by_the_integral():
    """A steady yaw torque of 3e-8 N m drifts the hovering robot at about 20 deg/s (the wings'
    yaw damping ~8.4e-8 N m s/rad). The PI loop holds 0 deg within the band; without the
    integral the proportional term alone leaves about r_b / heading_gain = 6.8 deg."""
    bias = {"rigid_body__disturbance_bias_z": 3e-8}
    r, _ = heading_run(0.0, stop=5.0, **bias)
    tail = r.time >= 3.5  # the integral has learnt the torque by then (10 deg of drift at 0.5 s, 3.0 at 3 s)
    assert np.max(np.abs(r["rigid_body.yaw"][tail])) < 3 * RAD_PER_DEG
    # the wriggle is running to cancel it: the command is the drift rate, the other way
    assert np.mean(r["controller.yaw_rate_command"][tail]) < -10 * RAD_PER_DEG
    p_only, _ = heading_run(0.0, stop=5.0, controller__heading_integral_gain=0.0, **bias)
    assert np.mean(np.abs(p_only["rigid_body.yaw"][tail])) > 5 * RAD_PER_DEG
    # and open loop (no heading loop: the flight-test system hovering) it just drifts
    s = shipped("flight-test")
    s.set("controller.wriggle_start_time", 10.0)
    s.set("controller.wriggle_stop_time", 10.0)
    s.set("rigid_body.disturbance_bias_z", 3e-8)
    drift = run(s, stop_time=2.0, variables=["rigid_body.yaw"], progress=False)
    assert drift["rigid_body.yaw"][-1] > 20 * RAD_PER_DEG


def test_a_setpoint_a_whole_turn_away_is_reached_the_short_way():
    """yaw is unwrapped (RigidBody counts turns) and the error wrapped to [-pi, pi]: a setpoint
    of yaw + 2 pi asks for no turn, one of 2 pi + 30 deg for +30 deg, not +390."""
    r, _ = heading_run(360.0, stop=2.0)
    assert np.max(np.abs(r["rigid_body.yaw"])) < 1 * RAD_PER_DEG and np.all(r["controller.yaw_rate_command"] == 0.0)
    r, _ = heading_run(390.0, stop=3.5)
    assert abs(r["rigid_body.yaw"][-1] - 30 * RAD_PER_DEG) < 5 * RAD_PER_DEG


def test_a_setting_outside_its_declared_range_is_refused_when_set():
    from wriggle.orchestrator import CosimError

    with pytest.raises(CosimError, match=r"controller.heading_band = -0.1 rad is outside its range \[0, "):
        shipped("heading").set("controller.heading_band", -0.1)


@pytest.mark.parametrize("key,value,message", [
    ("controller.heading_rate_max", 0.0, "heading_rate_max > 0"),
    ("controller.heading_gain", 0.0, "heading_gain > 0"),
    ("controller.wriggle_pitch_amplitude", 0.0, "wriggle_roll_amplitude and wriggle_pitch_amplitude > 0"),
])
def test_bad_heading_settings_are_refused_with_a_message(key, value, message):
    """Zero limits and gains by the heading mode's checks at initialization: the run does not
    start, and the message says why."""
    from wriggle.orchestrator.master import MasterError

    s = shipped("heading")
    s.set(key, value)
    with pytest.raises(MasterError, match=message):
        run(s, stop_time=0.01, progress=False)
    s.set("controller.mode", 3)  # the same values are harmless outside the heading mode
    assert run(s, stop_time=0.01, progress=False).completed


@pytest.mark.slow
def test_the_master_plays_a_mission_into_the_setpoint_input_the_same_way_in_both_engines():
    """A schedule of four headings, held from each time on: the recorded yaw_setpoint changes
    exactly at the first communication point at or after each time (2.50005 s falls between
    points: it applies from 2.5001 s), the kernel and the Python loop give identical results,
    and every heading is reached within 5 deg before the next."""
    mission = [(0.0, 90 * RAD_PER_DEG), (2.50005, -30 * RAD_PER_DEG), (4.5, 180 * RAD_PER_DEG), (7.0, 0.0)]
    s = shipped("heading")
    out = {}
    for engine in ("kernel", "python"):
        m = master(engine, s, stop_time=9.5, variables=VARS, inputs={"controller.yaw_setpoint": mission}, summary=True)
        m.initialize()
        out[engine] = m.run(progress=False)
        m.close()
    a, b = out["kernel"], out["python"]
    assert np.array_equal(a.data, b.data)
    sp, t = a["controller.yaw_setpoint"], a.time
    assert sp[np.searchsorted(t, 2.5)] == 90 * RAD_PER_DEG and sp[np.searchsorted(t, 2.5001)] == -30 * RAD_PER_DEG
    segments = hd.schedule_metrics(a, mission, s)
    assert len(segments) == 4
    for tk, target, mt in segments:
        assert math.isfinite(mt.settling_time), (tk, mt)
    with pytest.raises(CosimError, match="connected"):
        Master(s, inputs={"controller.yaw": [(0.0, 1.0)]})
    with pytest.raises(CosimError, match="increasing"):
        Master(s, inputs={"controller.yaw_setpoint": [(1.0, 0.0), (0.5, 1.0)]})


def test_schedule_files_are_read_in_degrees_or_radians_and_checked(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("time,heading_deg\n0,90\n2,-30\n")
    assert hd.read_schedule(f) == [(0.0, 90 * RAD_PER_DEG), (2.0, -30 * RAD_PER_DEG)]
    f.write_text("time,yaw_setpoint\n0,1.5\n")
    assert hd.read_schedule(f) == [(0.0, 1.5)]
    for bad, msg in (("heading\n0\n", "header"), ("time,heading_deg\n1,2\n0,3\n", "increase"),
                     ("time,heading_deg\n0,x\n", "two numbers"), ("time,heading_deg\n", "no rows")):
        f.write_text(bad)
        with pytest.raises(ValueError, match=msg):
            hd.read_schedule(f)


@pytest.mark.slow
def test_heading_study_holds_where_the_open_loop_turn_scatters(tmp_path):
    """The study on a small grid (no disturbance and 50 nN m with a 1 s correlation time, three
    seeds): undisturbed, every run holds and the open-loop turns agree exactly; disturbed, the
    heading loop's rms error is several times smaller than the open-loop spread of the heading
    (measured 6.9 against 58 deg with eight seeds)."""
    from wriggle import studies

    res = studies.heading(tmp_path, seeds=3, stds=[0.0, 5e-8], taus=[1.0], progress=False, workers=2,
                          sensing=("ideal",))
    calm, rough = res["table"]
    assert calm["runs"] == rough["runs"] == 3
    assert calm["hold_fraction"] == 1.0 and calm["open_loop_turn_deg_sd"] == 0.0
    assert calm["lost_fraction"] == rough["lost_fraction"] == 0.0
    assert calm["open_loop_turn_deg_mean"] > 400  # about 112 deg/s for 4.5 s, left
    assert rough["open_loop_turn_deg_sd"] > 3 * rough["rms_error_deg_mean"] > 0
    assert res["largest_rejected"][("ideal", 1.0)] == 0.0
    assert (tmp_path / "heading.png").is_file() and (tmp_path / "heading_table.csv").is_file()


@pytest.mark.slow
def test_the_heading_study_counts_the_runs_that_lost_their_hover(tmp_path):
    """With realistic sensing the flight-test configuration's loop falls (the camera's latency;
    README, Sensing): the study says so, every such run lost (its CM metres from the start),
    rather than showing heading errors alone."""
    from wriggle import studies

    res = studies.heading(tmp_path, seeds=2, stds=[0.0], taus=[1.0], progress=False, workers=2,
                          sensing=("ideal", "realistic"))
    ideal, realistic = res["table"]
    assert (ideal["sensing"], realistic["sensing"]) == ("ideal", "realistic")
    assert ideal["lost_fraction"] == 0.0 and realistic["lost_fraction"] == 1.0


def test_motion_capture_latency_decides_whether_the_heading_holds():
    """With realistic sensing (motion capture every 2 ms with noise, a noisy drifting gyro) and
    no disturbance, the +90 deg step holds within 10 deg at 0.5 ms of motion-capture latency;
    at the 2 ms of the realistic sensing preset the flight-test configuration's resonant attitude loop
    (little phase margin near 10 Hz) loses the wriggle's quadrature and the heading (measured
    with four noise seeds: held up to 0.5 ms, 1 of 4 at 0.75 ms, none from 1 ms)."""
    from wriggle import catalogue

    results = {}
    for latency in (5e-4, 2e-3):
        s = shipped("heading")
        for k, v in catalogue.preset("sensing", "realistic"):
            s.set(k, v)
        s.set("sensors.mocap_latency", latency)
        r = run(s, stop_time=5.0, variables=VARS, output_interval=1e-3, progress=False)
        held = r.time >= 3.0
        results[latency] = np.max(np.abs(r["controller.heading_error"][held]))
    assert results[5e-4] < 10 * RAD_PER_DEG < results[2e-3]

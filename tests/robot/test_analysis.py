"""The one analysis (wriggle.analysis) against numbers known independently: the
kinematic prediction against a numpy integration of eq. (4) written here, the summary against
synthetic signals of known rate, amplitude and phase, and the summary's independence of the
rows a user chose to write."""
import math

import numpy as np
import pytest

from wriggle import analysis
from oracles import run
from wriggle.systems import shipped

DEG = math.pi / 180


def integrate_eq4(A1, A2, F, delta, cycles=20, n=2000):
    """Eq. (4) integrated forward (RK4) with the Euler angles roll = A1 sin(w t) and pitch =
    A2 sin(w t + delta) prescribed and omega_3 = 0: omega_2 from the pitch row, theta_2' =
    cos(roll) omega_2 - sin(roll) omega_3, and yaw from the third row, theta_3' = (sin(roll)
    omega_2 + cos(roll) omega_3) / cos(pitch). Returns the mean yaw rate over whole cycles."""
    w = 2 * math.pi * F

    def yaw_rate(t):
        r, p = A1 * math.sin(w * t), A2 * math.sin(w * t + delta)
        dp = A2 * w * math.cos(w * t + delta)
        omega2, omega3 = dp / math.cos(r), 0.0
        return (math.sin(r) * omega2 + math.cos(r) * omega3) / math.cos(p)

    T = cycles / F
    h = T / (cycles * n)
    yaw, t = 0.0, 0.0
    for _ in range(cycles * n):
        k1, k2, k4 = yaw_rate(t), yaw_rate(t + h / 2), yaw_rate(t + h)
        yaw += h / 6 * (k1 + 4 * k2 + k4)
        t += h
    return yaw / T


@pytest.mark.parametrize("A1,A2,F,delta", [(20, 10, 10, 90), (20, 10, 10, -90), (5, 5, 120, 45), (30, 15, 5, 120)])
def test_kinematic_prediction_matches_an_independent_integration_of_eq4(A1, A2, F, delta):
    """Agreement to 1e-9 relative: both are exact for a smooth periodic integrand (the
    trapezoidal rule of the model, RK4 here at 2000 steps per cycle, error ~1e-13)."""
    ref = integrate_eq4(A1 * DEG, A2 * DEG, F, delta * DEG)
    got = analysis.kinematic_yaw_rate(A1 * DEG, A2 * DEG, F, delta * DEG)
    assert got == pytest.approx(ref, rel=1e-9)
    # beyond second order: 20 / 10 deg at 10 Hz is 3.6 % above -(1/2) A1 A2 w sin(delta)
    so = analysis.second_order_yaw_rate(A1 * DEG, A2 * DEG, F, delta * DEG)
    assert abs(got) > abs(so) and math.copysign(1, so) == math.copysign(1, got) == -math.copysign(1, delta)
    # the second order alone, against its closed form: -(1/2) A1 A2 w sin(delta)
    assert so == pytest.approx(-0.5 * A1 * A2 * DEG * DEG * 2 * math.pi * F * math.sin(delta * DEG), rel=1e-12)


def test_the_prediction_for_the_papers_flight_amplitudes():
    """20 / 10 deg at 10 Hz in quadrature: -113.6 deg/s (the paper's 12 % and 18 % errors on
    +131 and -139 deg/s imply a prediction of 114-118 deg/s; the Euler angles' rates taken as
    body rates give 105.8)."""
    assert analysis.kinematic_yaw_rate(20 * DEG, 10 * DEG, 10, 90 * DEG) / DEG == pytest.approx(-113.57, abs=0.01)


class _Stub:
    """A system-like object for the analysis window: a controller with wriggle parameters."""

    def __init__(self, start=1.0, stop=4.0, F=10.0):
        self.parameters = {"controller": {"wriggle_start_time": start, "wriggle_stop_time": stop,
                                          "wriggle_frequency": F, "mode": "flight"}}

        class C:
            variables = dict.fromkeys(self.parameters["controller"])
        self.components = {"controller": C()}
        self.start_time = 0.0

    def value(self, key):
        inst, _, var = key.partition(".")
        return self.parameters[inst][var]


def _summary(t, yaw, roll, pitch, F=10.0):
    s = analysis.Summary(_Stub(F=F), ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_x",
                                      "rigid_body.pos_y", "rigid_body.pos_z"], 4.5, 1e-4)
    z = np.zeros_like(t)
    block = np.column_stack([t, roll, pitch, yaw, 1e-3 * np.sin(t), z, z])
    for k in range(0, len(t), 997):  # in blocks of odd size, as the master streams them
        s.add(block[k:k + 997])
    return s.result()


def test_summary_recovers_known_rate_amplitudes_and_phase():
    t = np.arange(45001) * 1e-4
    w = 2 * math.pi * 10
    roll, pitch = 0.3 * np.sin(w * t + 0.2), 0.1 * np.sin(w * t + 0.2 + 1.0)
    yaw = -1.7 * t + 0.05 * np.sin(2 * w * t)  # a linear turn with a ripple at 2F
    r = _summary(t, yaw, roll, pitch)
    assert r["window"] == pytest.approx((1.8, 4.0))
    assert r["mean_yaw_rate"] == pytest.approx(-1.7, rel=1e-9)
    assert r["roll_amplitude"] == pytest.approx(0.3, rel=1e-9)
    assert r["pitch_amplitude"] == pytest.approx(0.1, rel=1e-9)
    assert r["phase"] == pytest.approx(1.0, abs=1e-9)  # pitch leads roll by 1 rad
    assert r["predicted_yaw_rate"] == pytest.approx(analysis.kinematic_yaw_rate(0.3, 0.1, 10, 1.0))
    assert r["max_position_error"] == pytest.approx(1e-3, rel=1e-6)


def test_an_accelerating_yaw_has_no_mean_rate():
    """Yaw spinning up (rate from -0.5 to -2.7 rad/s over the window): the summary says so and
    gives the rates at the window's ends instead of a slope that depends on the window."""
    t = np.arange(45001) * 1e-4
    yaw = -0.5 * (t - 1.8) ** 2 - 0.5 * (t - 1.8)
    r = _summary(t, yaw, 0.1 * np.sin(20 * math.pi * t), 0.1 * np.cos(20 * math.pi * t))
    assert r["yaw_accelerating"] and "mean_yaw_rate" not in r
    assert r["yaw_rate_start"] == pytest.approx(-0.5, rel=1e-6)
    assert r["yaw_rate_end"] == pytest.approx(-0.5 - 2.2, rel=1e-6)


def test_the_summary_does_not_depend_on_the_rows_written():
    """The summary sees every communication point: writing every 10th row or every row, or
    recording other variables, gives the same numbers to the last bit."""
    s = shipped("flight-test")
    a = run(s, progress=False, keep=False, output_interval=1e-3).summary
    b = run(s, progress=False, keep=False, variables=["controller.thrust_cmd"]).summary
    assert a == b and "mean_yaw_rate" in a


@pytest.mark.parametrize("engine", ["kernel", "python"])
def test_rows_written_are_the_same_with_and_without_a_summary(engine):
    """Without a summary the master records only the rows it writes; they are the same rows,
    bit for bit, on the same grid-absolute points."""
    s = shipped("flight")
    a = run(s, stop_time=0.3, output_interval=7e-4, progress=False, engine=engine)
    b = run(s, stop_time=0.3, output_interval=7e-4, progress=False, engine=engine, summary=False)
    # every 7th of 3000 points (429) and the last, 3000
    assert a.rows == b.rows == 430 and np.array_equal(a.time, b.time) and np.array_equal(a.data, b.data)


class _Mode(_Stub):
    """A stub in another mode, with its flapping frequency."""

    def __init__(self, mode, **kw):
        super().__init__(**kw)
        self.parameters["controller"].update(mode=mode, flapping_frequency=120.0)
        self.components["controller"].variables = dict.fromkeys(self.parameters["controller"])


@pytest.mark.parametrize("start,stop,F,run_stop,expected", [
    # settling min(1 s, a quarter of the wriggle), then whole cycles back from the end
    (1.0, 4.0, 10.0, 4.5, (1.8, 4.0, 10.0)),      # 3 s of wriggle: settle 0.75 s -> 1.75, 22 cycles -> 1.8
    (1.0, 4.0, 3.0, 4.5, (4.0 - 6 / 3.0, 4.0, 3.0)),  # 2.25 s after settling: 6 whole cycles of 1/3 s
    (0.5, 1e6, 10.0, 3.0, (1.2, 3.0, 10.0)),      # the run ends first: settle 0.625 s -> 1.125 s, 18 cycles
    (1.0, 9.0, 10.0, 20.0, (2.0, 9.0, 10.0)),     # 8 s of wriggle: the settling is capped at 1 s
    (2.0, 4.0, 0.0, 4.5, (2.5, 4.0, 0.0)),        # no frequency: no trimming to cycles
])
def test_the_analysis_window(start, stop, F, run_stop, expected):
    s = _Stub(start=start, stop=stop, F=F)
    assert analysis.analysis_window(s, run_stop) == pytest.approx(expected, abs=1e-12)
    assert analysis.wriggle_window(s, run_stop) == (start, min(stop, run_stop))


def test_the_window_in_flapping_mode_counts_wingbeats_and_without_a_controller_is_the_run():
    t0, t1, F = analysis.analysis_window(_Mode("flapping", start=0.0, stop=0.1), 0.1)
    assert F == 120.0 and t1 == 0.1
    assert t0 == pytest.approx(0.1 - 9 / 120.0)  # settle 0.025 s, then the last 9 whole wingbeats
    assert analysis.analysis_window(_Mode("flight", start=0.0, stop=0.1), 0.1)[2] == 10.0

    class Body:
        components = {"rigid_body": type("C", (), {"variables": {"yaw": None}})()}
        start_time = 0.25

    assert analysis.analysis_window(Body(), 2.0) == (0.25, 2.0, 0.0)
    assert analysis.wriggle_window(Body(), 2.0) is None
    s = _Stub(start=0.0)
    s.start_time = 0.5  # a wriggle that began before the run: the window starts with the run
    assert analysis.wriggle_window(s, 3.0) == (0.5, 3.0)


def test_summarize_is_the_streaming_summary_of_the_same_arrays():
    t = np.arange(45001) * 1e-4
    w = 2 * math.pi * 10
    series = {"rigid_body.roll": 0.2 * np.sin(w * t), "rigid_body.pitch": 0.1 * np.sin(w * t - 0.5),
              "rigid_body.yaw": 0.9 * t}
    stub = _Stub()
    stub.step = 1e-4
    r = analysis.summarize(stub, t, series, stop_time=4.5, step=1e-4)
    assert r["mean_yaw_rate"] == pytest.approx(0.9, rel=1e-9)
    assert r["phase"] == pytest.approx(-0.5, abs=1e-9) and r["roll_amplitude"] == pytest.approx(0.2, rel=1e-9)
    assert "max_position_error" not in r  # no position columns given
    assert analysis.summarize(stub, t[:40001], {k: v[:40001] for k, v in series.items()})["window"] == \
        pytest.approx((1.75 + 0.05, 4.0))  # no stop time given: the last time, 4 s


def test_the_summary_of_a_still_run_and_the_second_order_prediction():
    t = np.arange(45001) * 1e-4
    z = np.zeros_like(t)
    r = _summary(t, z, z, z)
    assert r["mean_yaw_rate"] == 0.0 and r["roll_amplitude"] == 0.0 and r["phase"] == 0.0
    assert r["predicted_yaw_rate"] == 0.0
    # -(1/2) A1 A2 (2 pi F) sin(delta): 20 deg x 10 deg at 10 Hz, pitch leading by 90 deg
    assert analysis.second_order_yaw_rate(20 * DEG, 10 * DEG, 10.0, math.pi / 2) == pytest.approx(
        -0.5 * (20 * DEG) * (10 * DEG) * 20 * math.pi, rel=1e-15)
    assert analysis.kinematic_yaw_rate(0.0, 0.3, 10.0, 1.0) == 0.0


def test_describe_prints_each_quantity_in_its_display_unit_with_its_window():
    s = {"window": (1.8, 4.0), "mean_yaw_rate": math.radians(112.3224), "wriggle_frequency": 10.0,
         "roll_amplitude": math.radians(19.933), "pitch_amplitude": math.radians(9.897), "phase": math.radians(-90.04),
         "predicted_yaw_rate": math.radians(112.0), "second_order_yaw_rate": math.radians(108.5),
         "max_position_error": 3.4951e-3}
    assert analysis.describe(s) == [
        "mean yaw rate +112.322 deg/s over t = 1.8 .. 4 s (yaw grows linearly there)",
        "roll / pitch amplitude at 10 Hz: 19.933 / 9.897 deg, pitch leading roll by -90.0 deg",
        "kinematic prediction for them: +112.000 deg/s (second order: +108.500)",
        "largest distance from the start: 3.495 mm (whole run)"]
    spin = {"window": (1.8, 4.0), "yaw_accelerating": True, "yaw_rate_start": math.radians(-12.34),
            "yaw_rate_end": math.radians(-56.78)}
    assert analysis.describe(spin) == [
        "yaw rate changing over t = 1.8 .. 4 s, no mean rate: from -12.3 to -56.8 deg/s (spinning up)"]
    # a hover's yaw rate wandering about zero is not a spin-up, and its figures are shown
    wander = {"window": (1.0, 2.0), "yaw_accelerating": True, "yaw_rate_start": math.radians(-0.0412),
              "yaw_rate_end": math.radians(0.0398)}
    assert analysis.describe(wander) == [
        "yaw rate changing over t = 1 .. 2 s, no mean rate: from -0.0412 to +0.0398 deg/s (reversing)"]
    slowing = {"window": (1.0, 2.0), "yaw_accelerating": True, "yaw_rate_start": 2.0, "yaw_rate_end": 1.0}
    assert analysis.describe(slowing)[0].endswith("(slowing down)")
    assert analysis.describe({}) == []


def test_heading_mode_reports_the_heading_error_not_a_rate_of_turn():
    """In heading mode yaw follows the setpoint: the summary gives the controller's heading error
    over the run's last 0.5 s (mean and largest magnitude), and no yaw rate."""
    t = np.arange(45001) * 1e-4
    err = np.where(t >= 4.0, -0.02 + 0.01 * np.sin(2 * math.pi * 10 * t), 0.5)  # settled for the tail
    yaw = 1.5 - err
    cols = ["rigid_body.yaw", "controller.heading_error"]
    s = analysis.Summary(_Mode("heading"), cols, 4.5, 1e-4)
    block = np.column_stack([t, yaw, err])
    for k in range(0, len(t), 1013):
        s.add(block[k:k + 1013])
    r = s.result()
    tail = err[t >= 4.0]
    assert r["heading_error_mean"] == pytest.approx(tail.mean(), rel=1e-12)
    assert r["heading_error_max"] == pytest.approx(np.abs(tail).max(), rel=1e-12)
    assert "mean_yaw_rate" not in r and "yaw_accelerating" not in r
    assert analysis.describe(r)[0] == (f"heading mode: heading error over the last 0.5 s: mean "
                                       f"{math.degrees(tail.mean()):+.2f} deg, largest "
                                       f"{math.degrees(np.abs(tail).max()):.2f} deg")
    # not in heading mode: the same columns give a rate and no heading error
    s = analysis.Summary(_Mode("flight"), cols, 4.5, 1e-4)
    s.add(block)
    assert "heading_error_mean" not in s.result()
    # heading mode, but a controller without a heading_error output (another one swapped in):
    # neither a heading error nor a rate, and no failure
    s = analysis.Summary(_Mode("heading"), cols[:1], 4.5, 1e-4)
    s.add(block[:, :2])
    r = s.result()
    assert "heading_error_mean" not in r and "mean_yaw_rate" not in r and "yaw_accelerating" not in r


class _Partial(_Stub):
    """A system with only some of the controller's parameters (or no controller at all)."""

    def __init__(self, controller=None, start_time=0.0):
        self.parameters = {"controller": dict(controller)} if controller is not None else {}

        class C:
            variables = dict.fromkeys(controller or {})
        self.components = {"controller": C()} if controller is not None else {"rigid_body": C()}
        self.start_time = start_time


def _fed(system, t, yaw, stop, blocks=(1, 700, 2333)):
    """The summary of yaw (and a still body) fed in uneven blocks, as the master streams them."""
    s = analysis.Summary(system, ["rigid_body.yaw", "rigid_body.pos_x", "rigid_body.pos_y", "rigid_body.pos_z"],
                         stop, 1e-3)
    z = np.zeros_like(t)
    block = np.column_stack([t, yaw, z, z, z])
    k = 0
    for n in [*blocks, len(t)]:
        s.add(block[k:k + n])
        k += n
        if k >= len(t):
            break
    return s.result()


def test_without_a_wriggle_the_yaw_is_fit_over_the_whole_run_in_any_blocks():
    """No controller (a body alone): the window is the run and the rate comes from a quadratic
    fit of every point (the running sums), whatever the blocks: a linear yaw gives its slope,
    an accelerating one its rates at the window's ends."""
    t = np.arange(4001) * 1e-3 + 0.5  # 0.5 .. 4.5 s
    alone = _Partial(None, start_time=0.5)
    assert analysis.analysis_window(alone, 4.5) == (0.5, 4.5, 0.0)
    r = _fed(alone, t, 0.2 - 0.7 * t, 4.5)
    assert r["window"] == (0.5, 4.5) and not r["yaw_accelerating"]
    assert r["mean_yaw_rate"] == pytest.approx(-0.7, rel=1e-12)
    assert _fed(alone, t, 0.2 - 0.7 * t, 4.5, blocks=(4001,))["mean_yaw_rate"] == pytest.approx(r["mean_yaw_rate"],
                                                                                               rel=1e-12)
    acc = _fed(alone, t, 0.3 * (t - 0.5) ** 2 + 0.1 * t, 4.5)  # the rate goes 0.1 -> 2.5 rad/s
    assert acc["yaw_accelerating"] and "mean_yaw_rate" not in acc
    assert acc["yaw_rate_start"] == pytest.approx(0.1, abs=1e-9)
    assert acc["yaw_rate_end"] == pytest.approx(0.1 + 0.6 * 4.0, rel=1e-9)
    # a run shorter than three points has no fit
    assert "mean_yaw_rate" not in _fed(alone, t[:2], t[:2], 0.501, blocks=(2,))


def _cycle_fit(t, yaw, t0, t1, F):
    """Independent reference of the wriggle-mode rate: half-open cycles [t0 + j/F, t0 + (j+1)/F),
    the point at t1 closing the last one; a quadratic through the cycle means' (t, yaw)."""
    n = int(round((t1 - t0) * F))
    k = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    j = np.minimum(np.floor((t[k] - t0) * F + 1e-6), n - 1)
    pts = np.array([[t[k][j == c].mean(), yaw[k][j == c].mean()] for c in range(n)])
    c2, rate, _ = np.polyfit(pts[:, 0] - 0.5 * (t0 + t1), pts[:, 1], 2)
    return rate, c2


@pytest.mark.parametrize("F", [0.75, 10.0])
def test_the_wriggle_mode_rate_is_the_fit_of_whole_cycle_means(F):
    """Against the reference above, with a ripple (cos: largest at the cycles' edges, so a
    closing point left out or counted twice moves the last cycle's mean) and a slow frequency
    (0.75 Hz, below 1 Hz) as well as the paper's 10 Hz. No wriggle stop time: the run's end."""
    stop = 16.0
    sysm = _Partial({"wriggle_start_time": 1.0, "wriggle_frequency": F, "mode": "flight"})
    t0, t1, F_ = analysis.analysis_window(sysm, stop)
    assert t1 == stop and F_ == F and ((t1 - t0) * F) == pytest.approx(round((t1 - t0) * F))
    t = np.arange(16001) * 1e-3
    yaw = -0.4 * t + 0.02 * (t - 8) ** 2 / 64 + 0.05 * np.cos(2 * math.pi * F * (t - t0))
    r = _fed(sysm, t, yaw, stop)
    rate, c2 = _cycle_fit(t, yaw, t0, t1, F)
    assert abs(2 * c2 * (t1 - t0)) < 0.1 * abs(rate)  # linear enough for a mean rate
    assert r["mean_yaw_rate"] == pytest.approx(rate, rel=1e-9)
    # the closing point matters here: without it the last cycle's mean moves
    off = _cycle_fit(t[:-1], yaw[:-1], t0, t1, F)[0]
    assert abs(off - rate) > 1e-6 * abs(rate)
    # a controller without a frequency parameter has F = 0: the point fit over the window
    nof = _Partial({"wriggle_start_time": 1.0, "mode": "flight"})
    assert analysis.analysis_window(nof, stop) == (2.0, 16.0, 0.0)  # 1 s of settling, then to the end
    assert analysis.wriggle_window(nof, stop) == (1.0, 16.0)


def test_window_edges_one_whole_cycle_and_a_flapping_mode_without_its_frequency():
    """The window's trimming at its edges: exactly one whole cycle after settling is trimmed to
    it; a flapping-mode controller with no flapping_frequency has F = 0 (no trimming)."""
    # 0.5 s of wriggle at 3 Hz: settle 0.125 s -> 1.125 s; 0.375 s left = 1.125 cycles -> 1 cycle
    assert analysis.analysis_window(_Stub(start=1.0, stop=1.5, F=3.0), 2.0) == pytest.approx(
        (1.5 - 1 / 3.0, 1.5, 3.0), abs=1e-12)
    # 0.25 s of settling leaves 0.75 s = 0.75 cycles at 1 Hz: less than one, no trimming
    assert analysis.analysis_window(_Stub(start=1.0, stop=2.0, F=1.0), 2.0) == pytest.approx(
        (1.25, 2.0, 1.0), abs=1e-12)
    flap = _Partial({"wriggle_start_time": 1.0, "wriggle_frequency": 10.0, "mode": "flapping"})
    assert analysis.analysis_window(flap, 5.0) == (2.0, 5.0, 0.0)


def test_summarize_ends_the_window_at_the_given_stop_time_not_at_the_last_sample():
    t = np.arange(45001) * 1e-4
    stub = _Stub(stop=1e6)
    stub.step = 1e-4
    r = analysis.summarize(stub, t, {"rigid_body.yaw": 0.9 * t}, stop_time=3.5)
    assert r["window"] == pytest.approx((3.5 - 18 / 10.0, 3.5))  # settle 0.625 s, then 18 whole cycles
    assert analysis.summarize(stub, t, {"rigid_body.yaw": 0.9 * t})["window"][1] == 4.5


def test_the_position_error_is_the_distance_from_where_the_body_started():
    """Not from the origin: a body that starts at (0.1, -0.2, 0.3) m and moves 2 mm along y."""
    t = np.arange(5001) * 1e-3
    s = analysis.Summary(_Partial(None), ["rigid_body.pos_x", "rigid_body.pos_y", "rigid_body.pos_z"], 5.0, 1e-3)
    y = -0.2 + 2e-3 * np.sin(math.pi * t / 10.0) ** 2  # largest at t = 5 s: 2 mm
    block = np.column_stack([t, np.full_like(t, 0.1), y, np.full_like(t, 0.3)])
    for k in range(0, len(t), 1999):
        s.add(block[k:k + 1999])
    assert s.result()["max_position_error"] == pytest.approx(2e-3, rel=1e-9)


def test_the_no_wriggle_fit_is_over_every_point_of_every_block():
    """A yaw that is not a polynomial (a quadratic fit of a subset would differ): the streamed
    fit equals numpy's quadratic least squares over all points, whatever the blocks. No
    wriggle frequency, so no amplitudes are reported."""
    t = np.arange(4001) * 1e-3 + 0.5
    yaw = 0.2 - 0.7 * t + 0.01 * np.sin(3.0 * t)
    alone = _Partial(None, start_time=0.5)
    c2, rate, _ = np.polyfit(t - 2.5, yaw, 2)
    for blocks in [(1, 700, 2333), (4001,), (2000, 2001)]:
        r = _fed(alone, t, yaw, 4.5, blocks=blocks)
        assert r["mean_yaw_rate"] == pytest.approx(rate, rel=1e-10) and r["yaw_accelerating"] is False
        assert "roll_amplitude" not in r and "phase" not in r
    assert abs(rate + 0.7) > 1e-4  # the sine moves the fit: a subset's fit would differ
    # three points are enough for a fit (two are not: see above); three at one time are singular
    assert _fed(alone, t[:3], 2.0 * t[:3], 0.502, blocks=(3,))["mean_yaw_rate"] == pytest.approx(2.0, rel=1e-9)
    same = _fed(alone, np.full(3, 0.5), np.zeros(3), 0.5, blocks=(3,))
    assert "mean_yaw_rate" not in same and "yaw_accelerating" not in same


@pytest.mark.parametrize("rate", [1.0, -2.0])
def test_linear_or_accelerating_is_decided_at_ten_percent_of_the_rate(rate):
    """The yaw rate changes across the window by 8 % (linear: a mean rate) or 12 % (spinning up:
    the rates at the window's ends) of its mean; the 1e-3 rad/s floor is far below both."""
    t = np.arange(4001) * 1e-3 + 0.5  # window 0.5 .. 4.5 s, T = 4 s, mid 2.5 s
    alone = _Partial(None, start_time=0.5)
    for frac, linear in [(0.08, True), (0.12, False)]:
        c = frac * abs(rate) / (2 * 4.0)  # change = 2 c T
        r = _fed(alone, t, rate * (t - 2.5) + c * (t - 2.5) ** 2, 4.5)
        assert r["yaw_accelerating"] is (not linear)
        if linear:
            assert r["mean_yaw_rate"] == pytest.approx(rate, rel=1e-9)
        else:
            assert "mean_yaw_rate" not in r
            assert r["yaw_rate_start"] == pytest.approx(rate - c * 4.0, rel=1e-9)
            assert r["yaw_rate_end"] == pytest.approx(rate + c * 4.0, rel=1e-9)


def test_amplitudes_below_one_hertz_and_a_still_roll():
    """The harmonic sums run for any F > 0 (0.75 Hz here); with roll still and pitch moving the
    phase is 0 by definition (no reference to lead), not NaN."""
    t = np.arange(16001) * 1e-3
    sysm = _Partial({"wriggle_start_time": 1.0, "wriggle_frequency": 0.75, "mode": "flight"})
    s = analysis.Summary(sysm, ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw"], 16.0, 1e-3)
    w = 2 * math.pi * 0.75
    s.add(np.column_stack([t, 0.2 * np.sin(w * t), 0.1 * np.sin(w * t + 0.4), 0.3 * t]))
    r = s.result()
    # 1333.3 samples per cycle: the window's 11 cycles are not a whole number of samples, so the
    # discrete sums are off by about 1/N of a cycle's worth (measured 2.5e-5 relative)
    assert r["roll_amplitude"] == pytest.approx(0.2, rel=1e-4) and r["phase"] == pytest.approx(0.4, abs=1e-4)
    s = analysis.Summary(sysm, ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw"], 16.0, 1e-3)
    s.add(np.column_stack([t, 0 * t, 0.1 * np.sin(w * t + 0.4), 0.3 * t]))
    r = s.result()
    assert r["roll_amplitude"] == 0.0 and r["pitch_amplitude"] == pytest.approx(0.1, rel=1e-4)
    assert r["phase"] == 0.0 and r["predicted_yaw_rate"] == 0.0


def test_the_heading_tail_starts_at_its_first_point_and_a_zero_error_is_reported():
    """The tail's first point (t = stop - 0.5 s) is in it: an error largest there moves the mean
    if it were left out. An error of exactly zero is still reported, as zero."""
    t = np.arange(4501) * 1e-3
    cols = ["rigid_body.yaw", "controller.heading_error"]
    err = np.where(t >= 4.0, 0.01 * np.cos(2 * math.pi * 10 * (t - 4.0)), 0.5)
    s = analysis.Summary(_Mode("heading"), cols, 4.5, 1e-3)
    s.add(np.column_stack([t, 1.0 - err, err]))
    tail = err[4000:]
    assert len(tail) == 501
    assert s.result()["heading_error_mean"] == pytest.approx(tail.mean(), rel=1e-9)
    assert abs(tail.mean() - tail[1:].mean()) > 1e-7  # the first point matters
    s = analysis.Summary(_Mode("heading"), cols, 4.5, 1e-3)
    s.add(np.column_stack([t, 0 * t, 0 * t]))
    assert s.result()["heading_error_mean"] == 0.0 and s.result()["heading_error_max"] == 0.0


def test_a_change_of_rate_exactly_at_the_linearity_band_is_still_linear():
    """The yaw is called turning at a mean rate while its rate changes across the window by at
    most LINEARITY |rate| + LINEARITY_FLOOR, the edge included. Three points a quarter-window
    apart (tau = -0.5, 0, 0.5 s, T = 1 s), yaw = rate tau + c tau^2 with 2 c T exactly at the
    edge: the fit returns them exactly (binary fractions), so the edge is met to the bit; a hair
    more curvature is accelerating."""
    t = np.array([0.0, 0.5, 1.0])
    tau = t - 0.5
    for rate in (0.0, 1.0, -4.0):
        edge = analysis.LINEARITY * abs(rate) + analysis.LINEARITY_FLOOR
        for c, linear in ((edge / 2, True), (edge / 2 * (1 + 1e-9), False)):
            s = analysis.Summary(_Partial(None), ["rigid_body.yaw"], 1.0, 0.5)
            s.add(np.column_stack([t, rate * tau + c * tau * tau]))
            r = s.result()
            assert r["yaw_accelerating"] is (not linear), (rate, c)
            if linear:
                assert r["mean_yaw_rate"] == rate


@pytest.mark.slow
def test_the_summary_is_the_same_bits_for_any_block_size_split_and_loop():
    """The summary a run reports, to the last bit, whether the compiled loop hands back 7 rows
    at a time or 10 000, whether a caller splits the run with step_until, and whichever loop
    steps it (the blocks a summary sums over are aligned to the grid, never to the machine's
    load). The wriggle is on from 0.3 s, so the window's sums vary."""
    from oracles import master

    s = shipped("flight")
    s.set("controller.wriggle_start_time", 0.3)

    def summary(engine="kernel", block=2048, pieces=()):
        m = master(engine, s, stop_time=1.6, summary=True)
        try:
            m.start(keep=False, block=block)
            for t in pieces:
                m.step_until(t)
            m.step_until(1.6)
            return m.result().summary
        finally:
            m.close()
    ref = summary()
    assert ref["roll_amplitude"] > 0 and "mean_yaw_rate" in ref or ref.get("yaw_accelerating")
    for other in (summary(block=7), summary(block=10000), summary(pieces=(0.0001, 0.4097, 0.8191, 1.2345)),
                  summary(engine="python")):
        assert other == ref

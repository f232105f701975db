"""Sensors FMU: the pass-through is exact, sampling and latency against a reference written
here, the noises' statistics, the gyro bias's random walk, bad settings, a system with the
component inserted that keeps its results bit for bit, and the body rates from motion
capture."""
import math

import numpy as np
import pytest

from wriggle._models import Sensors

H = 1e-4
NAMES = ["roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z"]


def model(**params):
    m = Sensors()
    for k, v in params.items():
        m.set(k, v)
    m.initialize()
    return m


def test_the_default_is_an_exact_pass_through():
    m = model()
    rng = np.random.default_rng(3)
    for i in range(50):
        x = rng.normal(size=12) * [0.5, 0.5, 10, 5, 5, 5, 0.1, 0.1, 0.1, 1, 1, 1]
        for n, v in zip(NAMES, x):
            m.set(f"true_{n}", float(v))
        # at once (direct feedthrough) and after a step
        assert [m.get(n) for n in NAMES] == list(x)
        m.do_step(i * H, H)
        assert [m.get(n) for n in NAMES] == list(x)
        assert m.get("gyro_bias_z") == 0.0


def test_sampling_and_latency_follow_a_reference():
    """A ramp true_yaw = 10 t (held over each 0.1 ms step), motion capture every 1 ms with 3 ms
    latency and no noise: at t the output is the sample of the newest grid time t_k <= t - 3
    ms, and a sample at t_k holds the input of the step that ends at t_k (set at t_k - h); the
    reference computes that here, independently."""
    P, L = 1e-3, 3e-3
    m = model(mocap_period=P, mocap_latency=L)
    got, want = [], []
    for i in range(400):
        t = i * H
        m.set("true_yaw", 10.0 * t)
        m.do_step(t, H)
        t_end = (i + 1) * H
        got.append(m.get("yaw"))
        k = math.floor((t_end - L) / P + 1e-9)  # the newest sample old enough
        if k < 1:
            want.append(0.0)  # before the start: the first sample, at rest
        else:
            t_k = k * P
            step = round(t_k / H) - 1  # the step [t_k - h, t_k] saw the input set at its start
            want.append(10.0 * step * H)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert m.get("omega_z") == 0.0  # the gyro is continuous and noise-free here


def test_noise_has_its_standard_deviation_and_no_memory():
    """5000 motion-capture samples of a still body with 0.01 rad of noise: the sample standard
    deviation within 3 % (its own sampling error is 1 %), the lag-one autocorrelation within
    0.05 of 0 (1/sqrt(5000) = 0.014); gyro noise likewise."""
    m = model(mocap_period=H, angle_noise=0.01, gyro_period=H, gyro_noise=0.02, seed=7)
    roll, wz = [], []
    for i in range(5000):
        m.do_step(i * H, H)
        roll.append(m.get("roll"))
        wz.append(m.get("omega_z"))
    for x, sd in ((np.array(roll), 0.01), (np.array(wz), 0.02)):
        assert np.std(x) == pytest.approx(sd, rel=0.03)
        assert abs(np.corrcoef(x[:-1], x[1:])[0, 1]) < 0.05
    # the same seed gives the same errors; another seed others
    again = model(mocap_period=H, angle_noise=0.01, gyro_period=H, gyro_noise=0.02, seed=7)
    other = model(mocap_period=H, angle_noise=0.01, gyro_period=H, gyro_noise=0.02, seed=8)
    again.do_step(0.0, H)
    other.do_step(0.0, H)
    assert again.get("roll") == roll[0] != other.get("roll")


def test_the_gyro_bias_walks_as_sqrt_of_time():
    """Bias random walk 1e-3 rad/s/sqrt(s) sampled at 1 ms: after 1 s each axis's bias has a
    standard deviation of 1e-3 rad/s. Over 3 axes x 40 seeds (120 walks) the sample standard
    deviation is within 20 % (its sampling error is about 6.5 %, 3 sigma)."""
    finals = []
    for seed in range(40):
        m = model(gyro_period=1e-3, gyro_bias_walk=1e-3, seed=seed)
        for i in range(100):
            m.do_step(i * 1e-2, 1e-2)  # 10 gyro samples per step
        finals += [m.get("gyro_bias_x"), m.get("gyro_bias_y"), m.get("gyro_bias_z")]
        assert m.get("omega_x") != 0.0  # the bias shows in the measured rate of a still body
    assert np.std(finals) == pytest.approx(1e-3, rel=0.2)


@pytest.mark.parametrize("params,message", [
    ({"mocap_latency": 5e-3}, "needs samples"),
    ({"mocap_period": 1e-5, "mocap_latency": 0.5}, "at most 510"),
])
def test_bad_settings_are_refused_at_initialization(params, message):
    m = Sensors()
    for k, v in params.items():
        m.set(k, v)
    with pytest.raises(Exception, match=message):
        m.initialize()


def test_a_system_with_ideal_sensors_keeps_its_results_bit_for_bit():
    """The heading system reads the body through Sensors; with its defaults the run equals the
    same system built without the component, sample for sample."""
    from wriggle import catalogue
    from wriggle.analysis import run
    from wriggle.systems import shipped

    plain = shipped("flight-test")
    for k, v in catalogue.settings("heading.ssv", "heading-rate-flight-test.ssv"):
        plain.set(k, v)
    sensed = shipped("heading")
    assert catalogue.entry("heading").parameters == catalogue.entry("flight-test").parameters + (
        "heading.ssv", "heading-rate-flight-test.ssv")
    assert "sensors" in sensed.components and "sensors" not in plain.components
    variables = ["rigid_body.yaw", "rigid_body.roll", "rigid_body.pos_x", "controller.torque_cmd_y"]
    a = run(plain, stop_time=2.0, variables=variables, progress=False)
    b = run(sensed, stop_time=2.0, variables=variables, progress=False)
    assert np.array_equal(a.data, b.data) and abs(a["rigid_body.yaw"][-1]) > 1.0

# ---------------------------------------------------------------- body rates from motion capture
# (rate_source = motion_capture): the raw difference of successive samples against the body
# rates of a prescribed tumbling motion (a reference by rotation matrices, independent of the
# Euler-rate formula), the low-pass sample by sample, the latency shared with the attitude.

P = 2e-3  # 500 Hz


def euler(t):
    """A tumbling motion: roll, pitch and yaw all moving, the body tilted by up to 0.5 rad."""
    return (0.4 * math.sin(2 * math.pi * 3 * t), 0.3 + 0.2 * math.sin(2 * math.pi * 2 * t + 1.0),
            1.5 * t + 0.3 * math.cos(2 * math.pi * 1.5 * t))


def rotation(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def body_rate(t, dt=1e-6):
    """omega in body axes from R^T dR/dt (central difference of the rotation matrix)."""
    R = rotation(*euler(t))
    dR = (rotation(*euler(t + dt)) - rotation(*euler(t - dt))) / (2 * dt)
    W = R.T @ dR
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def drive(m, steps):
    """Feeds the motion (held over each step) and returns the outputs after each step."""
    out = []
    for i in range(steps):
        t = i * H
        for name, v in zip(("true_roll", "true_pitch", "true_yaw"), euler(t)):
            m.set(name, v)
        m.do_step(t, H)
        out.append([m.get(n) for n in ("roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z")])
    return np.array(out)


def test_differenced_attitude_gives_the_body_rates():
    """No filter, no latency: each sample's rate is the difference of its Euler angles and the
    previous sample's over 2 ms, mapped to body axes; against the body rates of the motion from
    rotation matrices at the interval's middle (the difference quotient's own point) within
    O(dt) of the rates' size. All three axes move and the body is tilted, so a rate mapped in
    the wrong frame (the Euler rates themselves, or the mapping's sign of yaw) is off by tenths."""
    m = model(mocap_period=P, rate_source=2)
    out = drive(m, 4000)
    k_end = np.arange(1, 4001) * H
    errors, sizes = [], []
    for i in range(200, 4000, 37):
        t_sample = math.floor(k_end[i] / P + 1e-9) * P  # the sample now held
        # a sample at t_k holds the inputs of the step that ended at t_k, set at t_k - h
        ref = body_rate(0.5 * ((t_sample - H) + (t_sample - P - H)))
        errors.append(np.abs(out[i, 3:] - ref).max())
        sizes.append(np.abs(ref).max())
    assert max(sizes) > 3.0  # rad/s: the motion is a real tumble
    assert max(errors) < 0.02 * max(sizes)


def test_the_low_pass_acts_sample_by_sample():
    """A body that starts turning about x at 5 rad/s (roll ramp, level) with a 20 Hz cutoff:
    sample k holds the roll set at the start of the step ending at k P, v_k = 5 (k P - h)
    (v_0 = 0, the robot at rest), and the estimate follows y_k = y_(k-1) + a ((v_k -
    v_(k-1)) / P - y_(k-1)), a = 1 - exp(-2 pi 20 P), written out here."""
    fc = 20.0
    m = model(mocap_period=P, rate_source=2, rate_filter_frequency=fc)
    a = 1 - math.exp(-2 * math.pi * fc * P)
    v = [0.0] + [5.0 * (k * P - H) for k in range(1, 30)]
    y = [0.0]
    for k in range(1, 30):
        y.append(y[-1] + a * ((v[k] - v[k - 1]) / P - y[-1]))
    got, want = [], []
    for i in range(400):
        t = i * H
        m.set("true_roll", 5.0 * t)
        m.do_step(t, H)
        got.append(m.get("omega_x"))
        want.append(y[math.floor((i + 1) * H / P + 1e-9)])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    assert 0.9 * 5.0 < got[-1] < 5.0  # it rises toward the rate, below it: a lag, not a copy


def test_the_rates_share_the_attitudes_latency():
    """With 4 ms of latency, the rate output at t is the estimate of the sample the attitude
    output comes from: the undelayed model's rate output at t - 4 ms (on the sample grid)."""
    fast = drive(model(mocap_period=P, rate_source=2, rate_filter_frequency=30.0), 2000)
    slow = drive(model(mocap_period=P, rate_source=2, rate_filter_frequency=30.0, mocap_latency=4e-3), 2000)
    lag = round(4e-3 / H)
    np.testing.assert_array_equal(slow[lag + 100:, :], fast[100:-lag, :])
    assert np.ptp(fast[100:, 3]) > 1.0


def test_the_gyro_is_not_read_for_motion_capture_rates():
    """A gyro bias and noise do not reach omega when the rates come from the cameras."""
    m = model(mocap_period=P, rate_source=2, gyro_bias0_x=0.5, gyro_noise=0.3, gyro_period=1e-3)
    for i in range(100):
        m.do_step(i * H, H)
        assert m.get("omega_x") == 0.0 and m.get("omega_y") == 0.0 and m.get("omega_z") == 0.0


def test_motion_capture_rates_without_samples_are_refused():
    m = Sensors()
    m.set("rate_source", 2)
    with pytest.raises(Exception, match="need samples to difference"):
        m.initialize()

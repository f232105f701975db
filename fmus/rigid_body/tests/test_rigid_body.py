"""RigidBody FMU: physics against invariants, closed forms, the paper's kinematic formula and
an independent numpy implementation of eqs. (2)-(4), (7), (8)."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

import wriggle
from wriggle import kinematic
from wriggle._models import RigidBody
from wriggle.orchestrator.fmu import FmuError

H = 1e-4
TABLE_I = dict(m=81e-6, J=(1.42e-9, 1.34e-9, 0.45e-9), r_w=(0.0, 0.0, 7e-3), b_w=2e-4, g=9.81)


def euler_R(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = map(lambda f: f, (math.cos(roll), math.sin(roll), math.cos(pitch),
                                               math.sin(pitch), math.cos(yaw), math.sin(yaw)))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def quat_R(qw, qx, qy, qz):
    return np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ])


def make(params=None, **inputs):
    rb = RigidBody()
    for k, v in (params or {}).items():
        rb.set(k, v)
    rb.initialize()
    for k, v in inputs.items():
        rb.set(k, v)
    return rb


def run(rb, n, names):
    vrs = np.array([RigidBody.vr(x) for x in names], dtype=np.uint32)
    out = np.empty((n + 1, len(names)))
    out[0] = rb.get_real(vrs)
    for i in range(n):
        rb.do_step(i * H, H)
        out[i + 1] = rb.get_real(vrs)
    return out


# ---------------------------------------------------------------- invariants, closed forms

def test_torque_free_spin_conserves_momentum_and_energy():
    """Table I inertia, no torque, drag or gravity, tumbling at ~17 rad/s (1000 deg/s):
    world angular momentum R J w and kinetic energy are conserved to 1e-9 relative over 1 s
    (RK4 at 0.1 ms: local error ~ (|w| h)^5 ~ 1e-14, 10^4 steps)."""
    J = np.array(TABLE_I["J"])
    w0 = np.array([10.0, -12.0, 6.0])
    rb = make(dict(b_w=0.0, g=0.0, omega0_x=w0[0], omega0_y=w0[1], omega0_z=w0[2], roll0=0.3, pitch0=-0.2))
    out = run(rb, 10000, ["omega_x", "omega_y", "omega_z", "q_w", "q_x", "q_y", "q_z"])
    L = np.array([quat_R(*row[3:]) @ (J * row[:3]) for row in out])
    E = 0.5 * np.sum(J * out[:, :3] ** 2, axis=1)
    assert np.max(np.linalg.norm(L - L[0], axis=1)) / np.linalg.norm(L[0]) < 1e-9
    assert np.max(np.abs(E - E[0])) / E[0] < 1e-9
    # and the motion is not trivial: the body rates really change (intermediate-axis tumbling)
    assert np.ptp(out[:, 0]) > 1.0


def test_kinematic_model_reduces_to_dw_dt_equals_tau():
    """J = I, b_w = 0, g = 0: the body rates are the integral of the torque."""
    rb = make(dict(kinematic.KINEMATIC_PARAMETERS), torque_x=2.0, torque_y=-1.0, torque_z=0.5)
    out = run(rb, 1000, ["omega_x", "omega_y", "omega_z"])
    np.testing.assert_allclose(out[-1], [0.2, -0.1, 0.05], rtol=1e-12)


def test_free_fall_and_hover():
    rb = make(dict(b_w=0.0))
    out = run(rb, 2000, ["pos_z", "vel_z"])
    np.testing.assert_allclose(out[-1], [-0.5 * 9.81 * 0.2 ** 2, -9.81 * 0.2], rtol=1e-12)
    hover = make({}, force_z=81e-6 * 9.81)
    out = run(hover, 2000, ["pos_x", "pos_y", "pos_z", "roll", "pitch"])
    assert np.max(np.abs(out)) < 1e-15


def test_the_accelerations_are_the_last_steps_under_its_loads_and_do_not_follow_new_inputs():
    """domega_* and specific_force_* after a step are the equations of motion at the new state
    under that step's inputs: J dw/dt = tau - w x J w, and the specific force (the loads and
    the drag per unit mass, what an accelerometer reads) is dv/dt + w x v less gravity in body
    axes; at the start they are those of no loads. Inputs set since the step change neither
    (no feedthrough: they are the step's)."""
    J = np.array(TABLE_I["J"])
    rb = make(dict(omega0_x=3.0, omega0_y=-2.0, omega0_z=5.0, vel0_x=0.2, vel0_z=-0.1, roll0=0.3, pitch0=-0.2))
    w0, v0, r_w = np.array([3.0, -2.0, 5.0]), np.array([0.2, 0.0, -0.1]), np.array(TABLE_I["r_w"])
    drag0 = -TABLE_I["b_w"] * (v0 + np.cross(w0, r_w))
    start = np.array([rb.get(f"domega_{a}") for a in "xyz"])
    np.testing.assert_allclose(start, (np.cross(r_w, drag0) - np.cross(w0, J * w0)) / J, rtol=1e-12)
    np.testing.assert_allclose([rb.get(f"specific_force_{a}") for a in "xyz"], drag0 / TABLE_I["m"], rtol=1e-12)
    tau, force = np.array([2e-7, -1e-7, 3e-8]), np.array([1e-4, -2e-4, 9e-4])
    for a, t, f in zip("xyz", tau, force):
        rb.set(f"torque_{a}", t)
        rb.set(f"force_{a}", f)
    rb.do_step(0.0, H)
    w = np.array([rb.get(f"omega_{a}") for a in "xyz"])
    v = np.array([rb.get(f"vel_{a}") for a in "xyz"])
    drag = -TABLE_I["b_w"] * (v + np.cross(w, r_w))
    expected_dw = (tau + np.cross(r_w, drag) - np.cross(w, J * w)) / J
    got = np.array([rb.get(f"domega_{a}") for a in "xyz"])
    np.testing.assert_allclose(got, expected_dw, rtol=1e-9)
    np.testing.assert_allclose([rb.get(f"specific_force_{a}") for a in "xyz"], (force + drag) / TABLE_I["m"], rtol=1e-9)
    assert np.abs(got - start).max() > 10.0  # the loads moved it
    rb.set("torque_x", -5e-6)
    rb.set("force_z", 0.0)
    assert rb.get("domega_x") == got[0] and rb.get("specific_force_z") == pytest.approx((force + drag)[2] / TABLE_I["m"])


def test_drag_gives_terminal_velocity():
    """Eq. (8) with gravity only: the body falls at m g / b_w (3.97 m/s), time constant m / b_w."""
    rb = make({})
    v = run(rb, 60000, ["vel_z"])[-1, 0]  # 6 s = 15 time constants
    assert v == pytest.approx(-81e-6 * 9.81 / 2e-4, rel=1e-6)


def test_drag_torque_from_the_wing_offset():
    """A lateral velocity v_x makes the drag f_d = -b_w v_x at r_w = 7 mm above the CM; its
    moment r_w x f_d is a pitch torque -r_w b_w v_x about y."""
    rb = make(dict(g=0.0, vel0_x=0.1, J1=1.0, J2=1.0, J3=1.0))
    rb.do_step(0.0, H)
    # dw_y/dt = tau_y / J2 = -(7e-3)(2e-4)(0.1) = -1.4e-7 (to first order over one step)
    assert rb.get("omega_y") / H == pytest.approx(-7e-3 * 2e-4 * 0.1, rel=1e-3)


def test_yaw_is_continuous_through_many_turns():
    rb = make(dict(omega0_z=10.0, b_w=0.0, g=0.0))
    yaw = run(rb, 20000, ["yaw"])[:, 0]
    assert yaw[-1] == pytest.approx(20.0, rel=1e-12)  # 3.2 turns, no wrap to (-pi, pi]
    assert np.all(np.diff(yaw) > 0)


def test_euler_outputs_follow_the_papers_convention():
    """R = Rz(yaw) Ry(pitch) Rx(roll): the quaternion output and the Euler outputs agree."""
    rb = make(dict(roll0=0.4, pitch0=-0.3, yaw0=2.5, g=0.0))
    q = [rb.get(n) for n in ("q_w", "q_x", "q_y", "q_z")]
    np.testing.assert_allclose(quat_R(*q), euler_R(0.4, -0.3, 2.5), atol=1e-15)
    assert [rb.get("roll"), rb.get("pitch"), rb.get("yaw")] == pytest.approx([0.4, -0.3, 2.5], abs=1e-15)


# ---------------------------------------------------------------- the paper's kinematic model

@pytest.mark.parametrize("F", [60.0, 120.0, 240.0])
@pytest.mark.parametrize("A", [0.01, 0.05, 0.1])
def test_kinematic_wriggle_matches_second_order_formula(F, A):
    """Mean yaw rate within 3 % of -(1/2) A1 A2 (2 pi F) sin(delta) for attitude amplitudes up
    to 0.1 rad (the neglected terms are O(A^2) relative: ~1 % at 0.1 rad)."""
    r = kinematic.run(F, W1=A * 2 * math.pi * F, delta=math.pi / 2, duration=0.25)
    assert r.mean_yaw_rate == pytest.approx(r.predicted_yaw_rate, rel=0.03)
    assert r.mean_yaw_rate < 0  # delta > 0: right turn (see wriggle.kinematic)


def test_kinematic_wriggle_vanishes_at_zero_and_180_degrees():
    W = 1000 / kinematic.DEG_PER_RAD
    at90 = kinematic.run(120.0, W, delta=math.pi / 2).mean_yaw_rate
    for delta in (0.0, math.pi):
        r = kinematic.run(120.0, W, delta=delta)
        assert abs(r.mean_yaw_rate) < 0.01 * abs(at90)
        assert np.ptp(r.series["yaw"]) > 0  # yaw does move within a cycle, its mean does not
    # the turn direction flips with the sign of delta
    left = kinematic.run(120.0, W, delta=-math.pi / 2).mean_yaw_rate
    assert left == pytest.approx(-at90, rel=1e-9)


# ---------------------------------------------------------------- independent implementation

def reference_rhs(x, p, f_in, tau_in):
    """Eqs. (2)-(4), (7), (8) in the paper's own Euler-angle form (not the FMU's quaternion)."""
    roll, pitch, yaw = x[0:3]
    w, v = x[3:6], x[6:9]
    J, r_w = np.array(p["J"]), np.array(p["r_w"])
    R = euler_R(roll, pitch, yaw)
    f_d = -p["b_w"] * (v + np.cross(w, r_w))
    f = f_in + f_d + R.T @ np.array([0.0, 0.0, -p["m"] * p["g"]])
    tau = tau_in + np.cross(r_w, f_d)
    sr, cr, tp, cp = math.sin(roll), math.cos(roll), math.tan(pitch), math.cos(pitch)
    W = np.array([[1, sr * tp, cr * tp], [0, cr, -sr], [0, sr / cp, cr / cp]])  # eq. (4)
    return np.concatenate([W @ w, (tau - np.cross(w, J * w)) / J, f / p["m"] - np.cross(w, v), R @ v])


@pytest.mark.slow
def test_agrees_with_independent_numpy_euler_angle_integration():
    """Table I, gravity, drag, a tilted start and time-varying torque for 0.3 s. Both integrate
    the same ODE with RK4 at 0.1 ms in different coordinates, so they differ only by the O(h^4)
    truncation error and rounding: measured 7e-13 (largest over all states, relative to
    max(|x|, 1)). 1e-10 leaves a margin of 100 for compilers and platforms while any modelling
    difference (a sign, a missing term) shows up at 1e-4 and above."""
    p = TABLE_I
    x = np.array([0.15, -0.1, 0.4, 1.0, -2.0, 0.5, 0.02, -0.01, 0.05, 0.0, 0.0, 0.0])
    params = dict(roll0=x[0], pitch0=x[1], yaw0=x[2], omega0_x=x[3], omega0_y=x[4], omega0_z=x[5],
                  vel0_x=x[6], vel0_y=x[7], vel0_z=x[8])
    rb = make(params)
    names = ["roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "vel_x", "vel_y", "vel_z",
             "pos_x", "pos_y", "pos_z"]
    vrs = np.array([RigidBody.vr(n) for n in names], dtype=np.uint32)
    in_vrs = np.array([RigidBody.vr(n) for n in ("force_x", "force_y", "force_z",
                                                  "torque_x", "torque_y", "torque_z")], dtype=np.uint32)
    n = 3000
    for i in range(n):
        t = i * H
        f_in = np.array([1e-5 * math.sin(30 * t), 0.0, 1.02 * p["m"] * p["g"]])
        tau_in = np.array([3e-7 * math.sin(2 * math.pi * 10 * t), 2e-7 * math.cos(2 * math.pi * 10 * t), 1e-9])
        rb.set_real(in_vrs, np.concatenate([f_in, tau_in]))
        rb.do_step(t, H)
        k1 = reference_rhs(x, p, f_in, tau_in)
        k2 = reference_rhs(x + 0.5 * H * k1, p, f_in, tau_in)
        k3 = reference_rhs(x + 0.5 * H * k2, p, f_in, tau_in)
        k4 = reference_rhs(x + H * k3, p, f_in, tau_in)
        x = x + H / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    got = rb.get_real(vrs)
    scale = np.maximum(np.abs(x), 1.0)
    assert np.max(np.abs(got - x) / scale) < 1e-10, (got - x)
    assert abs(x[0] - 0.15) > 0.01  # the attitude really moved


# ---------------------------------------------------------------- through fmpy

def test_simulate_fmu_with_inputs():
    """fmpy's own simulate_fmu drives the FMU with its inputs: a constant roll torque of
    1e-9 N m on J1, without drag and gravity, spins the body up at 1e-9 / J1 rad/s^2."""
    names = ["force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]
    rows = [(t,) + tuple(1e-9 if n == "torque_x" else 0.0 for n in names) for t in (0.0, 0.05)]
    inp = np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])
    res = simulate_fmu(str(wriggle.fmu_path("RigidBody")), stop_time=0.05, step_size=H, input=inp,
                       start_values={"g": 0.0, "b_w": 0.0}, output=["omega_x", "roll"])
    assert len(res) == 501
    assert res["omega_x"][-1] == pytest.approx(1e-9 / 1.42e-9 * 0.05, rel=1e-9)
    assert res["roll"][-1] == pytest.approx(0.5 * 1e-9 / 1.42e-9 * 0.05 ** 2, rel=1e-9)


# ---------------------------------------------------------------- bad parameters through the FMU

@pytest.mark.parametrize("name,value,message", [
    ("m", -1.0, "outside its valid range"),
    ("J1", -1e-9, "outside its valid range"),
    ("J2", 0.0, "outside its valid range"),
    ("b_w", math.nan, "must be finite"),
    ("max_step", 0.0, "outside its valid range"),
    ("pitch0", 2.0, "outside its valid range"),
])
def test_invalid_parameters_are_errors(open_fmu, name, value, message):
    f = open_fmu("RigidBody")
    with pytest.raises(FmuError, match=message):
        f.set(**{name: value})
    assert name in f.last_error()


def test_non_physical_inertia_is_an_error_at_initialization(open_fmu):
    f = open_fmu("RigidBody")
    with pytest.raises(FmuError, match="triangle inequality"):
        f.initialize(J1=1e-9, J2=1e-9, J3=5e-9)


def test_diverging_state_is_an_error_not_a_nan(open_fmu):
    """A huge torque on a tiny inertia overflows the state: the step fails with a message."""
    f = open_fmu("RigidBody")
    f.initialize(J1=1e-15, J2=1e-15, J3=1e-15)
    f.set(torque_x=1e9, torque_y=1e9)
    with pytest.raises(FmuError, match="no longer finite|diverged"):
        for _ in range(100000):
            f.step(1e-2)


def test_disturbance_torque_is_a_seeded_ornstein_uhlenbeck_process():
    """Stationary standard deviation as set (within 10 % over 200 correlation times), the
    lag-one-time-constant autocorrelation near 1/e, reproducible per seed, zero by default."""
    def series(seed, n=200000):
        rb = make(dict(disturbance_torque_std=1e-7, disturbance_time_constant=0.01, disturbance_seed=seed,
                       J1=1.0, J2=1.0, J3=1.0, g=0.0, b_w=0.0))
        return run(rb, n, ["disturbance_x", "disturbance_y"])
    a, b, c = series(1), series(1), series(2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    x = a[:, 0]
    assert np.std(x) == pytest.approx(1e-7, rel=0.1)
    lag = 100  # one time constant at 0.1 ms
    r = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert r == pytest.approx(math.exp(-1), abs=0.05)
    assert abs(np.corrcoef(a[:, 0], a[:, 1])[0, 1]) < 0.1  # the axes are independent
    quiet = run(make({}), 100, ["disturbance_x"])
    assert np.all(quiet == 0.0)


def test_yaw_damping_decays_the_yaw_rate_with_time_constant_J3_over_c():
    c = 6.5e-8
    rb = make(dict(yaw_damping=c, omega0_z=10.0, g=0.0, b_w=0.0))
    w = run(rb, 100, ["omega_z"])[:, 0]  # 10 ms
    assert w[-1] == pytest.approx(10.0 * math.exp(-0.01 * c / 0.45e-9), rel=1e-6)
    assert run(make(dict(omega0_z=10.0, g=0.0, b_w=0.0)), 100, ["omega_z"])[-1, 0] == 10.0  # 0 by default


@pytest.mark.parametrize("kind", ["bias", "stochastic"])
def test_the_disturbance_torque_acts_in_the_body_frame(kind):
    """An isotropic body (no gyroscopic term), no gravity or drag, started tilted and turned
    (roll 0.7, pitch -0.4, yaw 1.1 rad): a torque in the body frame changes the body rates by its
    integral over J. Bias: a constant torque about body y gives omega = (0, tau t / J, 0)
    exactly. Stochastic: the rates equal h / J times the running sum of the disturbance outputs
    (the output after a step is the torque that acted during it). A world-frame torque would
    spread over the body axes by the attitude."""
    J = 1.4e-9
    params = dict(J1=J, J2=J, J3=J, g=0.0, b_w=0.0, roll0=0.7, pitch0=-0.4, yaw0=1.1)
    if kind == "bias":
        params.update(disturbance_bias_y=2e-8)
    else:
        params.update(disturbance_torque_std=2e-8, disturbance_time_constant=0.01, disturbance_seed=3)
    n = 2000
    out = run(make(params), n, ["omega_x", "omega_y", "omega_z", "disturbance_x", "disturbance_y", "disturbance_z",
                                "roll", "pitch"])
    w, d = out[:, 0:3], out[:, 3:6]
    if kind == "bias":
        t = np.arange(n + 1) * H
        assert np.allclose(w[:, 1], 2e-8 * t / J, rtol=1e-12, atol=0)
        assert np.all(w[:, [0, 2]] == 0.0)
    else:
        expected = np.vstack([np.zeros(3), np.cumsum(d[1:], axis=0) * H / J])
        assert np.abs(w).max() > 0.3  # rad/s: the body is really spun
        assert np.allclose(w, expected, rtol=1e-9, atol=1e-12)

"""Wing aerodynamics FMUs: hover calibration, symmetry, oval kinematics, convergence, an
independent numpy implementation of the strip equations, and eq. (6) against the
quasi-steady model it was fitted to."""
import math

import numpy as np
import pytest

from wriggle import _models, calibrate, wingbeat
from wriggle.orchestrator.fmu import FmuError

DEG = math.pi / 180
QS = _models.WingAeroQuasiSteady
PHI0 = _models.calibration["Phi0"]
MG = calibrate.weight()


@pytest.fixture(scope="module")
def hover():
    return wingbeat.run(PHI0)


# ---------------------------------------------------------------- hover calibration

def test_cycle_averaged_lift_at_phi0_carries_the_weight(hover):
    """The calibration (calibration.hpp) is current: lift at Phi_0 = m g within 1 %, carried
    equally by the two wings of a symmetric stroke (mirror images: to rounding)."""
    assert hover.mean("force_z") == pytest.approx(MG, rel=0.01)
    assert hover.mean("lift_left") == pytest.approx(hover.mean("lift_right"), rel=1e-12)
    assert hover.mean("lift_left") + hover.mean("lift_right") == pytest.approx(hover.mean("force_z"), rel=1e-12)


def test_peak_passive_pitch_at_hover_is_plausible(hover):
    """45-60 deg (PHYSICS.md sec. 5: RoboBee-class wings rotate passively to a peak pitch of
    that order, i.e. a mid-stroke angle of attack of 30-45 deg, where C_L = 1.8 sin(2 alpha)
    is within 15 % of its maximum). The hinge was tuned to 52.5 deg; both wings agree."""
    psi = hover.peak("psi_left")
    assert 45 * DEG <= psi <= 60 * DEG
    assert psi == pytest.approx(52.5 * DEG, abs=0.05 * DEG)
    assert hover.peak("psi_right") == psi


def test_periodic_steady_state(hover):
    """After the settling cycles the pitch motion repeats: the averaging window (3 cycles,
    250 steps) against the 3 cycles before it (measured: 1.3e-6 rad apart)."""
    w = hover.window
    per = w.stop - w.start
    psi = hover.series["psi_left"]
    last, before = psi[w.stop - per:w.stop], psi[w.stop - 2 * per:w.stop - per]
    assert np.max(np.abs(last - before)) < 1e-4 * np.max(np.abs(last))


# ---------------------------------------------------------------- symmetry and oval kinematics

def test_mirror_symmetric_flat_kinematics_give_no_roll_or_yaw(hover):
    for name in ("torque_x", "torque_z", "force_y"):
        assert np.max(np.abs(hover.series[name])) < 1e-18
    assert np.max(np.abs(hover.series["torque_y"])) > 1e-6  # the flapping pitch torque is there


@pytest.fixture(scope="module")
def oval():
    return {Th: wingbeat.run(PHI0, Theta=Th * DEG, record=wingbeat.LOADS + ("torque_x_lift",))
            for Th in (7.5, 15.0)}


def test_flat_roll_harmonic_is_below_one_percent_of_oval(hover, oval):
    assert abs(hover.first_harmonic("torque_x")) < 0.01 * abs(oval[7.5].first_harmonic("torque_x"))


def test_oval_roll_torque_grows_with_deviation(oval):
    """The roll fundamental is of order 1 uN m at 7.5 deg and about doubles at 15 deg; the
    deviation leaves the mean roll torque zero (the oval is symmetric over a cycle)."""
    r7, r15 = abs(oval[7.5].first_harmonic("torque_x")), abs(oval[15.0].first_harmonic("torque_x"))
    assert 0.3e-6 < r7 < 5e-6
    assert 1.8 < r15 / r7 < 2.6
    assert abs(oval[7.5].mean("torque_x")) < 1e-12


ROOT_Z = QS.variables()[[v["name"] for v in QS.variables()].index("root_z")]["start"]


def _fig5_phases(b):
    """Phases (deg) to the pitch fundamental of the roll fundamental about the CM, about the
    wing roots' midpoint (0, 0, root_z), and of the part between them, -root_z F_y (the
    sideways force acting root_z above the CM)."""
    r, p, fy = (b.first_harmonic(n) for n in ("torque_x", "torque_y", "force_y"))
    about_roots = r + ROOT_Z * fy  # tau_P = tau_CM - P x F, x component, P = (0, 0, root_z)
    return (wingbeat.phase_difference_deg(r, p), wingbeat.phase_difference_deg(about_roots, p),
            wingbeat.phase_difference_deg(-ROOT_Z * fy, p), abs(r), abs(about_roots), abs(ROOT_Z * fy))


def test_fig5_finding_the_roll_fundamental_is_not_in_quadrature_with_pitch(oval):
    """A documented finding (README, Fig. 5): the paper's oval roll torque is 90 deg from the
    pitch torque; in this model it is not. About the wing roots' midpoint the roll fundamental
    lags the pitch one by about 53 deg (measured -52.8 / -54.9 deg at 7.5 / 15 deg deviation);
    about the CM the deviated wings' sideways force, whose moment -root_z F_y is near the pitch
    phase (+35.9 / +36.5 deg) and as large as the rest, pulls it to -4.2 / -8.3 deg. Bands of
    +-15 deg around the measured phases: a sign error in the sideways force or the roll arm
    moves them by far more. The quadrature part that turns the body grows with the deviation."""
    q = {}
    for Th, (cm, roots, side, a_cm, a_roots, a_side) in ((Th, _fig5_phases(b)) for Th, b in oval.items()):
        assert -20 <= cm <= 10, (Th, cm)
        assert -70 <= roots <= -38, (Th, roots)
        assert 20 <= side <= 52, (Th, side)
        assert 0.5 * a_roots <= a_side <= 2 * a_roots  # the sideways part is not a correction
        q[Th] = a_cm * abs(math.sin(math.radians(cm)))
    assert q[15.0] > 1.8 * q[7.5] > 0


# ---------------------------------------------------------------- convergence

@pytest.mark.parametrize("change", [{"n_strips": 40}, {"max_step": 5e-5}])
def test_convergence_of_mean_lift(hover, change):
    """Doubling the strip count (20 -> 40) or halving the internal step (0.1 -> 0.05 ms)
    changes the mean lift at Phi_0 by less than 0.5 %."""
    finer = wingbeat.run(PHI0, parameters=change)
    assert finer.mean("force_z") == pytest.approx(hover.mean("force_z"), rel=0.005)


# ---------------------------------------------------------------- independent numpy implementation

def _rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]), np.array([[-s, 0, c], [0, 0, 0], [-c, 0, -s]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]])


def _ddrot(axis, a):
    """Second derivative of the elementary rotation: minus the rotation's 2x2 block."""
    R, _ = _rot(axis, a)
    D = -R.copy()
    i = "xyz".index(axis)
    D[i, :] = 0
    D[:, i] = 0
    return D


def _wing_R(q, dq, ddq):
    """R = Rz(-phi) Rx(theta) Ry(psi) and its first two time derivatives, by the product rule
    over the three elementary rotations (not the angular-velocity sum the C++ uses)."""
    axes = ("z", "x", "y")
    sign = (-1.0, 1.0, 1.0)
    R = [_rot(ax, s * a)[0] for ax, s, a in zip(axes, sign, q)]
    dR = [_rot(ax, s * a)[1] * s * da for ax, s, a, da in zip(axes, sign, q, dq)]
    ddR = [_ddrot(ax, s * a) * (s * da) ** 2 + _rot(ax, s * a)[1] * s * dda
           for ax, s, a, da, dda in zip(axes, sign, q, dq, ddq)]
    A, B, C = R
    dA, dB, dC = dR
    ddA, ddB, ddC = ddR
    Rw = A @ B @ C
    dRw = dA @ B @ C + A @ dB @ C + A @ B @ dC
    ddRw = (ddA @ B @ C + A @ ddB @ C + A @ B @ ddC
            + 2 * (dA @ dB @ C + dA @ B @ dC + A @ dB @ dC))
    return Rw, dRw, ddRw


def _vee(M):
    S = 0.5 * (M - M.T)
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def numpy_wing_loads(p, kin, psi, dpsi, ddpsi):
    """Eqs. of PHYSICS.md sec. 5 for the canonical (left) wing, written independently:
    velocities and accelerations of material points from R, dR/dt, d2R/dt2."""
    phi, dphi, ddphi, th, dth, ddth = kin
    R, dR, ddR = _wing_R((phi, th, psi), (dphi, dth, dpsi), (ddphi, ddth, ddpsi))
    s0, c0, n0 = np.array([0, 1.0, 0]), np.array([0, 0, -1.0]), np.array([-1.0, 0, 0])
    s, cvec, n = R @ s0, R @ c0, R @ n0
    Om = _vee(dR @ R.T)
    dOm = _vee(ddR @ R.T + dR @ dR.T)
    root = np.array([0.0, p["root_offset"], p["root_z"]])
    rho = p["rho"]
    N, L, cbar = p["n_strips"], p["wing_length"], p["mean_chord"]
    dr = L / N
    force, torque, hinge = np.zeros(3), np.zeros(3), 0.0
    for i in range(N):
        r = (i + 0.5) * dr
        x = 2 * r / L - 1
        c = 4 * cbar / math.pi * math.sqrt(1 - x * x)
        P0 = r * s0
        v = dR @ P0
        vc, vn = v @ cvec, v @ n
        alpha = math.atan2(abs(vn), abs(vc))
        CL = p["CL_max"] * math.sin(2 * alpha)
        CD = (p["CD_90"] + p["CD_0"]) / 2 - (p["CD_90"] - p["CD_0"]) / 2 * math.cos(2 * alpha)
        F_tr = -math.copysign(1.0, vn) * 0.5 * rho * (vc ** 2 + vn ** 2) * (CL * math.cos(alpha) + CD * math.sin(alpha)) * c * dr
        d_cp = (p["cop_slope"] * alpha / math.pi + p["cop_offset"]) * c
        y_cp = d_cp if vc <= 0 else c - d_cp
        w_s = Om @ s
        q = -0.5 * rho * p["C_rd"] * w_s * abs(w_s)
        F_rd, _M_rd = q * c ** 3 / 3 * dr, q * c ** 4 / 4 * dr
        # added mass: normal velocity W of the mid-chord material point, differentiated; the
        # impulse form adds -m_a W dn/dt (the impulse m_a W n turning with the wing) and the
        # couple's -I_a w_s ds/dt
        Q0 = P0 + 0.5 * c * c0
        W = n @ (dR @ Q0)
        W_dot = (dR @ n0) @ (dR @ Q0) + n @ (ddR @ Q0)
        a = 0.5 * c
        m_a = math.pi * rho * a * a * dr
        impulse = p.get("added_mass_form", 1) == 1
        F_am = -m_a * (W_dot * n + (W * (dR @ n0) if impulse else 0.0))
        I_a = math.pi * rho * a ** 4 / 8 * dr
        C_am = -I_a * ((dOm @ s) * s + ((Om @ s) * (dR @ s0) if impulse else 0.0))
        for F, y in ((F_tr * n, y_cp), (F_rd * n, 0.75 * c), (F_am, 0.5 * c)):
            point = root + R @ (P0 + y * c0)
            force += F
            torque += np.cross(point, F)
            hinge += s @ np.cross(R @ (y * c0), F)  # moment about the pitch axis
        torque += C_am
        hinge += C_am @ s  # (the damping force at 3c/4 carries M_rd)
    return force, torque, hinge


def numpy_pitch_residual(p, kin, psi, dpsi, ddpsi, hinge_aero):
    """s . dH/dt - (aerodynamic + hinge moments about the pitch axis): zero for the right ddpsi.
    H is the wing's angular momentum about its (fixed) root, from its inertia tensor."""
    phi, dphi, ddphi, th, dth, ddth = kin
    R, dR, ddR = _wing_R((phi, th, psi), (dphi, dth, dpsi), (ddphi, ddth, ddpsi))
    N, L, cbar = p["n_strips"], p["wing_length"], p["mean_chord"]
    dr = L / N
    r = (np.arange(N) + 0.5) * dr
    c = 4 * cbar / math.pi * np.sqrt(1 - (2 * r / L - 1) ** 2)
    sigma = (1 - p.get("wing_spar_fraction", 0.0)) * p["wing_mass"] / np.sum(c * dr)  # the spar: on the axis
    # points (0, r, -y), y in [0, c]: exact chordwise moments
    m0, m1, m2 = sigma * c * dr, sigma * c ** 2 / 2 * dr, sigma * c ** 3 / 3 * dr
    Iyy_r2 = np.sum(m0 * r * r)
    I0 = np.array([[np.sum(m0 * r * r) + np.sum(m2), 0, 0],
                   [0, np.sum(m2), np.sum(m1 * r)],
                   [0, np.sum(m1 * r), Iyy_r2]])
    Om = _vee(dR @ R.T)
    dOm = _vee(ddR @ R.T + dR @ dR.T)
    w_body = R.T @ Om
    dw_body = dR.T @ Om + R.T @ dOm
    dH = dR @ (I0 @ w_body) + R @ (I0 @ dw_body)
    s = R @ np.array([0, 1.0, 0])
    return s @ dH - (hinge_aero - p["hinge_stiffness"] * psi)


# the default wing, the normal-only added mass, and a wing with most of its mass on the spar
WING_VARIANTS = [{}, {"added_mass_form": 2}, {"wing_spar_fraction": 0.8, "added_mass_form": 1}]


@pytest.fixture(scope="module", params=WING_VARIANTS, ids=["default", "normal-only", "spar-0.8"])
def qs_model(request):
    m = QS()
    for k, v in request.param.items():
        m.set(k, v)
    m.initialize()
    params = {v["name"]: m.get(v["name"]) for v in QS.variables() if v["causality"] == "parameter"}
    params["n_strips"] = int(params["n_strips"])
    params["added_mass_form"] = int(params["added_mass_form"])
    return m, params


def test_the_impulse_added_mass_force_averages_to_zero_over_a_wingbeat():
    """With the translational and damping coefficients set to zero only the added mass acts. Its
    impulse form -d(m_a W n)/dt is the derivative of a periodic quantity, so its mean over a
    prescribed periodic wingbeat vanishes (uniform samples of a smooth periodic function: the
    mean of the derivative is zero to rounding, here below 1e-9 of the peak); the normal-only
    form's mean lift is a sizeable part of its peak (an advanced pitch correlates W with the
    turning of n)."""
    f, w = 120.0, 2 * math.pi * 120.0
    means = {}
    for form in (1, 2):
        m = QS()
        for k in ("CL_max", "CD_0", "CD_90", "C_rd"):
            m.set(k, 0.0)
        m.set("added_mass_form", form)
        m.initialize()
        F = []
        for t in np.linspace(0, 1 / f, 64, endpoint=False):
            kin = list(wingbeat.wing_kinematics(t, f, 0.6, 0.0, 0.0, 7.5 * DEG)[:6])
            psi = 0.9 * math.sin(w * t + 1.2)
            dpsi, ddpsi = 0.9 * w * math.cos(w * t + 1.2), -0.9 * w * w * math.sin(w * t + 1.2)
            F.append(m.wing_loads(kin, psi, dpsi, ddpsi)["force"])
        F = np.array(F)
        means[form] = (np.abs(F.mean(axis=0)), np.abs(F).max())
    mean, peak = means[1]
    assert np.all(mean < 1e-9 * peak), mean / peak
    mean, peak = means[2]
    assert mean[2] > 0.05 * peak  # the normal-only form has a mean lift


def test_strip_equations_agree_with_numpy_reference(qs_model):
    """Oval kinematics and a prescribed pitch trajectory over a wingbeat: force, torque and
    hinge moment agree with the independent numpy implementation to 1e-9 relative (both
    double precision; the two differ in formulation, so only rounding separates them,
    measured 5e-15)."""
    m, p = qs_model
    f, w = 120.0, 2 * math.pi * 120.0
    worst = 0.0
    for t in np.linspace(0, 1 / f, 37, endpoint=False):
        kin = wingbeat.wing_kinematics(t, f, 0.6, 0.1, 0.05, 7.5 * DEG)[:6]
        psi, dpsi, ddpsi = 0.9 * math.sin(w * t + 0.4), 0.9 * w * math.cos(w * t + 0.4), -0.9 * w * w * math.sin(w * t + 0.4)
        ref_f, ref_t, ref_h = numpy_wing_loads(p, kin, psi, dpsi, ddpsi)
        got = m.wing_loads(list(kin), psi, dpsi, ddpsi)
        for a, b in ((np.array(got["force"]), ref_f), (np.array(got["torque"]), ref_t),
                     (np.array([got["hinge_moment"]]), np.array([ref_h]))):
            scale = np.max(np.abs(b))
            worst = max(worst, np.max(np.abs(a - b)) / scale)
    assert worst < 1e-9


def test_pitch_acceleration_satisfies_the_wing_equation_of_motion(qs_model):
    """The C++ hinge equation (added mass solved for, inertial coupling in wing axes) against
    Euler's equation s . dH/dt = M written with the wing's inertia tensor in numpy."""
    m, p = qs_model
    f, w = 120.0, 2 * math.pi * 120.0
    for t in np.linspace(0, 1 / f, 11, endpoint=False):
        kin = list(wingbeat.wing_kinematics(t, f, 0.6, 0.1, 0.05, 7.5 * DEG)[:6])
        psi, dpsi = 0.7 * math.sin(w * t - 0.3), 0.7 * w * math.cos(w * t - 0.3)
        dd = m.pitch_acceleration(kin, psi, dpsi)
        _, _, hinge = numpy_wing_loads(p, kin, psi, dpsi, dd)
        res = numpy_pitch_residual(p, kin, psi, dpsi, dd, hinge)
        scale = p["hinge_stiffness"] * 1.0  # moments of order k_h x 1 rad
        assert abs(res) < 1e-9 * scale


# ---------------------------------------------------------------- eq. (6) against the quasi-steady model

def test_stroke_averaged_model_matches_quasi_steady_over_the_calibrated_range():
    """At points inside the calibrated range (Phi_0 +- 7.5 deg, |Phi_delta|, |Phi_m| <= 10 deg)
    but off the fitting grid, the stroke-averaged FMU's lift and torques agree with the cycle
    averages of the quasi-steady model within 5 % of each output's largest value over the
    range (torques pass through zero, so a pointwise ratio would be meaningless there; the
    fit's own residuals are 1-4 %, calibration.md)."""
    rng = np.random.default_rng(7)
    pts = [(PHI0 + rng.uniform(-7.5, 7.5) * DEG, rng.uniform(-10, 10) * DEG, rng.uniform(-10, 10) * DEG)
           for _ in range(8)]
    pts += [(PHI0 + 7.5 * DEG, 10 * DEG, 10 * DEG), (PHI0 - 7.5 * DEG, -10 * DEG, 10 * DEG)]
    qs = calibrate.cycle_averages(pts, _models.calibration["hinge_stiffness"])
    scale = np.max(np.abs(qs[:, 3:]), axis=0)
    for (P, d, mm), row in zip(pts, qs):
        sa = wingbeat.run(P, d, mm, model="WingAeroStrokeAveraged", settle=0, average=1)
        got = np.array([sa.mean("force_z"), sa.mean("torque_x"), sa.mean("torque_y")])
        assert np.all(np.abs(got - row[3:]) <= 0.05 * scale), (P / DEG, d / DEG, mm / DEG, got, row[3:])


def test_stroke_averaged_torque_sizes():
    """PHYSICS.md sec. 6: torques of order 1 uN m for Phi_delta, Phi_m of order 10 deg, and the
    model is eq. (6) with the calibrated constants, computed here independently:
    F = alpha_l Phi - beta_l, tau_x = (alpha_1 Phi - beta_1) Phi_delta, tau_y = (alpha_2 Phi -
    beta_2) Phi_m."""
    c = _models.calibration
    m = _models.WingAeroStrokeAveraged()
    P, Pd, Pm = PHI0 + 3 * DEG, 10 * DEG, -8 * DEG
    m.set("Phi", P)
    m.set("Phi_delta", Pd)
    m.set("Phi_m", Pm)
    m.initialize()
    assert 0.3e-6 < abs(m.get("torque_x")) < 5e-6
    assert 0.3e-6 < abs(m.get("torque_y")) < 5e-6
    assert m.get("force_z") == pytest.approx(c["alpha_l"] * P - c["beta_l"], rel=1e-12)
    assert m.get("torque_x") == pytest.approx((c["alpha_1"] * P - c["beta_1"]) * Pd, rel=1e-12)
    assert m.get("torque_y") == pytest.approx((c["alpha_2"] * P - c["beta_2"]) * Pm, rel=1e-12)


def test_both_models_share_the_connection_interface():
    qs = {v["name"]: v for v in QS.variables()}
    sa = {v["name"]: v for v in _models.WingAeroStrokeAveraged.variables()}
    inputs = [n for n, v in qs.items() if v["causality"] == "input"]
    assert inputs == [n for n, v in sa.items() if v["causality"] == "input"]
    assert set(wingbeat.KINEMATIC_INPUTS + ["Phi", "Phi_delta", "Phi_m"] + list(wingbeat.BODY_MOTION)) == set(inputs)
    for out in wingbeat.LOADS + ("lift",):
        assert qs[out]["causality"] == sa[out]["causality"] == "output"
        assert qs[out]["unit"] == sa[out]["unit"]


# ---------------------------------------------------------------- through the FMU

def test_quasi_steady_fmu_is_stable_and_periodic_at_0_1_ms(open_fmu):
    """30 wingbeats through fmpy at 0.1 ms communication steps: the pitch motion settles into
    the same periodic motion as the Python module (bit for bit) and stays bounded."""
    f = open_fmu("WingAeroQuasiSteady")
    vin = [f.vr(n) for n in wingbeat.KINEMATIC_INPUTS]
    h, n = 1e-4, 2500
    kin = wingbeat.wing_kinematics(np.arange(n + 1) * h, 120.0, PHI0, 0.0, 0.0, 7.5 * DEG)
    f.slave.setReal(vin, list(kin[:, 0]))
    f.initialize()
    psi = []
    for i in range(n):
        f.slave.setReal(vin, list(kin[:, i]))
        psi.append(f.get("psi_left"))
        f.step(h)
    psi = np.array(psi)
    assert np.max(np.abs(psi)) < 80 * DEG
    per = 250  # 3 cycles
    assert np.max(np.abs(psi[-per:] - psi[-2 * per:-per])) < 1e-4
    ref = wingbeat.run(PHI0, Theta=7.5 * DEG, settle=27, average=3)
    np.testing.assert_array_equal(psi, ref.series["psi_left"][:n])


@pytest.mark.parametrize("name,value,message", [
    ("mean_chord", 0.0, "outside its valid range"),
    ("mean_chord", -1e-3, "outside its valid range"),
    ("wing_length", 0.0, "outside its valid range"),
    ("hinge_stiffness", 0.0, "outside its valid range"),
    ("hinge_stiffness", -1e-6, "outside its valid range"),
    ("phi_left", math.nan, "must be finite"),
    ("ddtheta_right", math.inf, "must be finite"),
    ("dphi_right", -math.inf, "must be finite"),
])
def test_bad_parameters_and_kinematics_are_errors(open_fmu, name, value, message):
    f = open_fmu("WingAeroQuasiSteady")
    with pytest.raises(FmuError, match=message):
        f.set(**{name: value})
    assert name in f.last_error()


def test_too_soft_hinge_is_an_error_not_a_nan(open_fmu):
    f = open_fmu("WingAeroQuasiSteady")
    f.initialize(hinge_stiffness=1e-9)
    vin = [f.vr(n) for n in wingbeat.KINEMATIC_INPUTS]
    with pytest.raises(FmuError, match="pitch exceeds 180 deg|no longer finite"):
        for i in range(2000):
            f.slave.setReal(vin, list(wingbeat.wing_kinematics(i * 1e-4, 120.0, 1.0)))
            f.step(1e-4)


def test_each_wing_alone_gives_the_mirror_image_of_the_other():
    """Only the left wing flapping (the right one held at rest), then only the right one with
    the same kinematics: the body loads are mirror images about the x-z plane, so force_x,
    force_z and torque_y are equal and force_y, torque_x and torque_z opposite. This checks each
    of the right wing's mirror signs on its own (a flipped sign in one of them breaks one
    line), unlike a symmetric stroke, where an error can cancel."""
    f, h = 120.0, 1e-4
    out = {}
    for side in ("left", "right"):
        m = QS()
        names = [f"{q}_{s}" for s in ("left", "right") for q in ("phi", "dphi", "ddphi", "theta", "dtheta", "ddtheta")]
        vin = np.array([QS.vr(n) for n in names], dtype=np.uint32)
        loads = ["force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]
        vout = np.array([QS.vr(n) for n in loads], dtype=np.uint32)
        t = np.arange(601) * h
        kin = wingbeat.wing_kinematics(t, f, PHI0, 0.0, 0.1, 7.5 * DEG)[:6]  # a wing with offset and deviation
        rest = np.zeros_like(kin)
        u = np.vstack([kin, rest]) if side == "left" else np.vstack([rest, kin])
        m.set_real(vin, u[:, 0].copy())
        m.initialize()
        rows = []
        for i in range(len(t)):
            m.set_real(vin, u[:, i].copy())
            rows.append(m.get_real(vout))
            if i < len(t) - 1:
                m.do_step(t[i], h)
        out[side] = np.array(rows)
    L, R = out["left"], out["right"]
    scale = np.abs(L).max(axis=0)
    for j, sign in enumerate((1, -1, 1, -1, 1, -1)):
        assert scale[j] > 0
        np.testing.assert_allclose(R[:, j], sign * L[:, j], atol=1e-12 * scale[j], rtol=0)


# ---------------------------------------------------------------- wings that feel the body

def _mean_loads(body):
    b = wingbeat.run(PHI0, body=body)
    return {n: b.mean(n) for n in wingbeat.LOADS}


def test_zero_body_motion_is_the_still_air_model_bit_for_bit():
    """Body-motion inputs set to exactly zero take the still-air path: every output of a
    wingbeat equal to the last bit."""
    a = wingbeat.run(PHI0, Theta=7.5 * DEG)
    b = wingbeat.run(PHI0, Theta=7.5 * DEG, body={n: 0.0 for n in wingbeat.BODY_MOTION})
    for name in a.series:
        assert np.array_equal(a.series[name], b.series[name]), name


def test_the_strip_sum_of_a_moving_body_converges_to_the_factored_still_air_sum():
    """A body motion of 1e-9 m/s takes the strip-by-strip path (the velocity is no longer
    proportional to the radius); it must give the still-air planform-moment sums to rounding
    (1e-9 relative of each load's range: the motion itself changes them by ~1e-9 / 5 m/s)."""
    a = wingbeat.run(PHI0, Theta=7.5 * DEG)
    b = wingbeat.run(PHI0, Theta=7.5 * DEG, body={"vel_x": 1e-9})
    for name in wingbeat.LOADS:
        span = np.ptp(a.series[name])
        assert np.max(np.abs(a.series[name] - b.series[name])) <= 1e-9 * span, name


@pytest.mark.parametrize("motion,load,step", [("omega_z", "torque_z", 1.0), ("omega_x", "torque_x", 1.0),
                                              ("omega_y", "torque_y", 1.0), ("vel_x", "force_x", 0.05),
                                              ("vel_y", "force_y", 0.05), ("vel_z", "force_z", 0.05)])
def test_body_motion_is_damped_by_the_flapping_wings(motion, load, step):
    """Hover flapping with the body turning or moving at a constant rate: the cycle-mean load on
    that axis opposes the motion, in both directions (Hedrick, Cheng & Deng 2009: flapping
    counter-torques and counter-forces)."""
    rest = _mean_loads(None)[load]
    for sign in (1.0, -1.0):
        moved = _mean_loads({motion: sign * step})[load]
        assert sign * (moved - rest) < 0, (motion, sign, moved, rest)


def test_a_yawing_body_gets_the_flapping_counter_torque_of_the_calibration():
    """The cycle-mean yaw torque at omega_z = 0.3 rad/s against the stroke-averaged model's
    linear damping at the same rate (the fit, calibration.md): within 1 % (the fit's linearity
    is 0.00 % at 4x its step)."""
    tz = _mean_loads({"omega_z": 0.3})["torque_z"]
    sa = _models.WingAeroStrokeAveraged()
    sa.set("Phi", PHI0)
    sa.set("omega_z", 0.3)
    sa.initialize()
    assert tz < 0 and sa.get("torque_z") == pytest.approx(tz, rel=0.01)


def test_translational_force_of_a_moving_body_against_an_independent_numpy_strip_sum():
    """One wing at one instant of the stroke, the body translating at (0.3, -0.2, 0.1) m/s: the
    change of the wing force from still air, and the translational hinge moment (each strip's
    centre of pressure), equal a numpy blade-element sum written here,
    strip by strip, of the translational force with the strip velocity u0 + r v and of the added
    mass's share, -m_a (d(u0.n)/dt n + (u0.n) dn/dt), the impulse form's (rotational damping
    does not see a pure translation). Tolerance 1e-9 relative: the same equations summed in
    another order."""
    m = QS()
    m.initialize()
    geo = m.wing_geometry()
    p = {v["name"]: v["start"] for v in QS.variables()}
    kin = (0.3, 800.0, -2e5, 0.05, 10.0, 1e3)
    psi, dpsi = 0.6, -50.0
    vel = np.array([0.3, -0.2, 0.1])
    still = m.wing_loads(kin, psi, dpsi, 0.0)
    moving = m.wing_loads(kin, psi, dpsi, 0.0, body_vel=tuple(vel))

    def R(axis, a):
        c, s = math.cos(a), math.sin(a)
        return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]

    phi, dphi, _, theta, dtheta, _ = kin
    Rs = R("z", -phi)
    Rsd = Rs @ R("x", theta)
    Rw = Rsd @ R("y", psi)
    s_ax, n_ax = Rsd @ [0, 1, 0], Rw @ [-1, 0, 0]
    c_ax = Rw @ [0, 0, -1]
    omega = -dphi * np.array([0, 0, 1.0]) + dtheta * (Rs @ [1, 0, 0])
    v1 = np.cross(omega, s_ax)  # velocity of the axis at unit radius

    def translational(u0):
        """The strips' translational force (along n) and its moment about the pitch axis: each
        strip's force times its centre of pressure's distance behind the axis, from the leading
        edge of the flow."""
        F = M = 0.0
        for r, c in zip(geo["r"], geo["c"]):
            u = u0 + r * v1
            un, uc = u @ n_ax, u @ c_ax
            U2 = un * un + uc * uc
            sa, ca = abs(un) / math.sqrt(U2), abs(uc) / math.sqrt(U2)
            CL = p["CL_max"] * 2 * sa * ca
            CD = 0.5 * (p["CD_90"] + p["CD_0"]) - 0.5 * (p["CD_90"] - p["CD_0"]) * (ca * ca - sa * sa)
            f = -math.copysign(1.0, un) * 0.5 * p["rho"] * U2 * (CL * ca + CD * sa) * c * geo["dr"]
            cop = p["cop_slope"] * math.atan2(abs(un), abs(uc)) / math.pi + p["cop_offset"]
            F += f
            M += f * (cop if uc <= 0 else 1.0 - cop) * c
        return F * n_ax, M

    Omega = omega + dpsi * s_ax  # the wing's angular velocity
    dn = np.cross(Omega, n_ax)
    added_mass = sum(-math.pi * p["rho"] * (c / 2) ** 2 * geo["dr"] * ((vel @ dn) * n_ax + (vel @ n_ax) * dn)
                     for c in geo["c"])
    expected = translational(vel)[0] - translational(np.zeros(3))[0] + added_mass
    got = np.array(moving["force"]) - np.array(still["force"])
    assert np.linalg.norm(expected) > 1e-6 * np.linalg.norm(still["force"])  # the motion matters
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.linalg.norm(still["force"]))
    # the centre of pressure of each strip: the translational hinge moment, moving and still,
    # with the leading edge leading (the stroke at this instant, u_c < 0) and trailing (the
    # stroke reversed: the strips' u_c > 0 but for the root's, where the body's motion wins)
    for sign in (1.0, -1.0):
        k = (kin[0], sign * kin[1], *kin[2:])
        v1 = np.cross(-k[1] * np.array([0, 0, 1.0]) + dtheta * (Rs @ [1, 0, 0]), s_ax)
        still, moving = m.wing_loads(k, psi, dpsi, 0.0), m.wing_loads(k, psi, dpsi, 0.0, body_vel=tuple(vel))
        uc = [(vel + r * v1) @ c_ax for r in geo["r"]]
        assert (max(uc) < 0) if sign > 0 else (min(uc) < 0 < max(uc))
        for u0, loads in ((vel, moving), (np.zeros(3), still)):
            assert loads["translational_moment"] == pytest.approx(translational(u0)[1], rel=1e-9)
        assert abs(moving["translational_moment"] - still["translational_moment"]) > 1e-4 * abs(
            still["translational_moment"])

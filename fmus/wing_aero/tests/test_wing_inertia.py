"""The wings' inertial reaction on the body (WingAeroQuasiSteady's inertial_* outputs, and their
place in force_* and torque_* when wing_inertia is included) against a numpy model written
here: each wing as point masses (the membrane spread over the model's strips and, chordwise,
over 400 points; the spar along the span on the pitch axis), moved by the same stroke,
deviation and pitch, their momentum differentiated numerically."""
import math

import numpy as np
import pytest

from wriggle import _models, wingbeat

QS = _models.WingAeroQuasiSteady
PHI0 = _models.calibration["Phi0"]
F = 120.0
W = 2 * math.pi * F
KIN = ("phi", "dphi", "ddphi", "theta", "dtheta", "ddtheta")


def _rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _points(m):
    """Wing-frame points (0, r, -y) of the canonical wing and their masses."""
    geo = m.wing_geometry()
    r, c, dr = np.array(geo["r"]), np.array(geo["c"]), geo["dr"]
    mass, spar = m.get("wing_mass"), m.get("wing_spar_fraction")
    sigma = (1 - spar) * mass / float(np.sum(c * dr))
    n = 400
    u = (np.arange(n) + 0.5) / n
    rr = np.repeat(r, n)
    yy = (c[:, None] * u[None, :]).ravel()
    mm = np.repeat(sigma * c * dr / n, n)
    R, ns = m.get("wing_length"), 4000
    rs = (np.arange(ns) + 0.5) * R / ns
    pts = np.concatenate([np.stack([np.zeros_like(rr), rr, -yy], 1), np.stack([np.zeros(ns), rs, np.zeros(ns)], 1)])
    return pts, np.concatenate([mm, np.full(ns, spar * mass / ns)])


def _positions(m, pts, k, psi, t, mirror):
    """Body-frame positions at time t of a wing with stroke, deviation and pitch expanded to
    second order from their values and derivatives at 0 (k: phi..ddtheta, psi: angle, rate,
    acceleration); the right wing is the mirror image (y -> -y) of the canonical one."""
    phi = k[0] + k[1] * t + 0.5 * k[2] * t * t
    th = k[3] + k[4] * t + 0.5 * k[5] * t * t
    ps = psi[0] + psi[1] * t + 0.5 * psi[2] * t * t
    Rw = _rot("z", -phi) @ _rot("x", th) @ _rot("y", ps)
    p = np.array([0.0, m.get("root_offset"), m.get("root_z")]) + pts @ Rw.T
    return p * np.array([1.0, -1.0, 1.0]) if mirror else p


def numpy_reaction(m, kin, psi, omega_b):
    """(force, torque about the CM) of both wings' inertial reaction in a body turning steadily
    at omega_b: minus each point's mass times its acceleration relative to the body, its
    Coriolis and its centripetal acceleration, a + 2 w_b x v + w_b x (w_b x p), and the moment of
    that about the CM, less the centripetal force of the point's nominal place (stroke,
    deviation and pitch zero), which the body's mass properties hold."""
    pts, mass = _points(m)
    dt = 1e-6
    force, torque = np.zeros(3), np.zeros(3)
    zero = (0.0,) * 6
    for side, mirror in (("left", False), ("right", True)):
        p = [_positions(m, pts, kin[side], psi[side], s * dt, mirror) for s in (-1, 0, 1)]
        v = (p[2] - p[0]) / (2 * dt)
        a = (p[2] - 2 * p[1] + p[0]) / dt ** 2
        acc = a + 2 * np.cross(omega_b, v) + np.cross(omega_b, np.cross(omega_b, p[1]))
        nominal = _positions(m, pts, zero, (0.0, 0.0, 0.0), 0.0, mirror)
        acc_nominal = np.cross(omega_b, np.cross(omega_b, nominal))
        force -= mass @ acc - mass @ acc_nominal
        torque -= np.sum(mass[:, None] * (np.cross(p[1], acc) - np.cross(nominal, acc_nominal)), axis=0)
    return force, torque


def _model(kin, psi0, omega_b=(0.0, 0.0, 0.0), **params):
    m = QS()
    for k, v in params.items():
        m.set(k, v)
    for side in ("left", "right"):
        for name, v in zip(KIN, kin[side]):
            m.set(f"{name}_{side}", v)
        m.set(f"psi0_{side}", psi0[side][0])
        m.set(f"dpsi0_{side}", psi0[side][1])
    for a, v in zip("xyz", omega_b):
        m.set(f"omega_{a}", v)
    m.initialize()
    return m


@pytest.mark.parametrize("omega_b", [(0.0, 0.0, 0.0), (3.0, -11.0, 2.0)])
def test_the_inertial_reaction_is_minus_the_rate_of_change_of_the_wings_momentum(omega_b):
    """A state mid-stroke with deviation on both wings (unequal, so nothing cancels by
    symmetry), the pitch swinging: the six components agree with the numpy point masses within
    1e-5 of the largest (measured 1.3e-6: the chordwise points' quadrature), in a body at rest
    and in one turning at the wingbeat's rocking rates."""
    kin = {"left": (0.3, -PHI0 * W * 0.9, -PHI0 * W * W * 0.4, 0.12, 0.25 * W * 0.2, -0.25 * W * W * 0.1),
           "right": (-0.2, PHI0 * W * 0.7, PHI0 * W * W * 0.6, -0.05, -0.25 * W * 0.3, 0.25 * W * W * 0.2)}
    psi0 = {"left": (0.6, -300.0), "right": (-0.4, 500.0)}
    m = _model(kin, psi0, omega_b)
    psi = {s: (m.get(f"psi_{s}"), m.get(f"dpsi_{s}"), m.get(f"ddpsi_{s}")) for s in ("left", "right")}
    got_f = np.array([m.get(f"inertial_force_{a}") for a in "xyz"])
    got_t = np.array([m.get(f"inertial_torque_{a}") for a in "xyz"])
    ref_f, ref_t = numpy_reaction(m, kin, psi, np.array(omega_b))
    assert np.abs(ref_t).max() > 1e-6 and np.abs(ref_f).max() > 1e-4  # a real reaction: uN m, 0.1 mN
    assert np.abs(got_f - ref_f).max() <= 1e-5 * np.abs(ref_f).max()
    assert np.abs(got_t - ref_t).max() <= 1e-5 * np.abs(ref_t).max()


def test_included_the_reaction_adds_to_the_aerodynamic_loads_and_left_out_it_does_not():
    kin = {"left": (0.3, -PHI0 * W, 0.0, 0.1, 0.0, -0.1 * W * W), "right": (0.3, -PHI0 * W, 0.0, -0.1, 0.0, 0.1 * W * W)}
    psi0 = {"left": (0.5, 100.0), "right": (0.5, 100.0)}
    out, aero = _model(kin, psi0, wing_inertia=2), _model(kin, psi0)
    for a in "xyz":
        for q in ("force", "torque"):
            assert out.get(f"{q}_{a}") == pytest.approx(aero.get(f"{q}_{a}") + aero.get(f"inertial_{q}_{a}"), rel=1e-12,
                                                       abs=1e-18)
    assert out.get("lift") == aero.get("lift") == aero.get("lift_left") + aero.get("lift_right")


def test_over_a_wingbeat_the_reaction_averages_to_zero_and_outweighs_the_aerodynamic_rocking():
    """A settled hover wingbeat: the momentum is periodic, so the cycle means vanish as the
    sampling refines; at 0.1 ms they are within 2 % of each component's swing (the pitch
    acceleration jumps at stroke reversal, where the centre of pressure changes sides, and the
    rectangle rule over the samples is first order there: measured 1.5e-5 N in z at 0.1 ms, 3.6e-6
    at 25 us). The first harmonics against the aerodynamic ones (measured): pitch 25.9 against
    11.3 uN m, roll at 15 deg deviation 13.5 against 3.6 uN m."""
    names = ("inertial_torque_x", "inertial_torque_y", "inertial_force_x", "inertial_force_z")
    beat = wingbeat.run(PHI0, record=("torque_y", *names))
    for name in names[1:]:
        x = beat.series[name][beat.window]
        assert abs(beat.mean(name)) < 0.02 * (x.max() - x.min()), name
    fine = wingbeat.run(PHI0, step=2.5e-5, record=("inertial_force_z",))
    assert abs(fine.mean("inertial_force_z")) < 0.3 * abs(beat.mean("inertial_force_z"))
    assert abs(beat.first_harmonic("inertial_torque_y")) > 2 * abs(beat.first_harmonic("torque_y"))
    oval = wingbeat.run(PHI0, Theta=math.radians(15), record=("torque_x", "inertial_torque_x"))
    assert abs(oval.first_harmonic("inertial_torque_x")) > 3 * abs(oval.first_harmonic("torque_x"))


# ---- a body rocking under flapping wings: Newton-Euler of body and point-mass wings about the CM

def _attitude(t, rock):
    """Body-to-world rotation of a body rocking about its fixed CM: roll and pitch oscillating
    at the wingbeat (rock: amplitudes and phases, rad) after a yaw that oscillates too."""
    (ax, px), (ay, py), (az, pz) = rock
    return _rot("z", az * math.sin(W * t + pz)) @ _rot("y", ay * math.sin(W * t + py)) @ _rot("x", ax * math.sin(W * t + px))


def _body_rates(t, rock, dt=1e-6):
    """Angular velocity and acceleration, body frame, of _attitude: [w]x = R^T dR/dt (central
    differences), alpha its derivative."""
    def omega(s):
        R, dR = _attitude(s, rock), (_attitude(s + dt, rock) - _attitude(s - dt, rock)) / (2 * dt)
        K = R.T @ dR
        return np.array([K[2, 1], K[0, 2], K[1, 0]])
    return omega(t), (omega(t + dt) - omega(t - dt)) / (2 * dt)


def _wing_motion(t, side):
    """Stroke, deviation and pitch of one wing as functions of time (value, rate, acceleration):
    a figure-eight stroke with a pitch leading it; the two wings differ so nothing cancels."""
    amp = {"left": (PHI0, 0.15, 0.9, 0.3), "right": (0.9 * PHI0, -0.1, 1.0, 0.5)}[side]
    phi_a, th_a, psi_a, lead = amp
    def harmonic(a, n, phase):
        x = n * W * t + phase
        return a * math.sin(x), a * n * W * math.cos(x), -a * (n * W) ** 2 * math.sin(x)
    phi, th, psi = harmonic(phi_a, 1, 0.0), harmonic(th_a, 2, 0.4), harmonic(psi_a, 1, math.pi / 2 + lead)
    return (*phi, *th), psi


G = np.array([0.0, 0.0, -9.81])  # m/s^2, world


def _cm_acceleration(t):
    """The CM's acceleration in the world, m/s^2: the recoil of the wings' swing, in size."""
    return np.array([30.0 * math.sin(W * t + 1.0), 5.0 * math.sin(2 * W * t), 20.0 * math.cos(W * t)])


def _specific_force(t, rock):
    """The CM's acceleration less gravity's, body frame, as RigidBody gives it."""
    return (_cm_acceleration(t) - G) @ _attitude(t, rock)


def _reference(m, pts, mass, t, rock, dt=1e-6):
    """(force, torque about the CM), body frame, that both wings put on the body beyond what the
    body's own mass properties (the wings at rest at stroke, deviation and pitch zero) account
    for: minus each point's mass times its acceleration in the world (the CM's plus R p
    differentiated twice) less gravity, and its moment about the CM, less those of its nominal
    place turning with the body."""
    R = _attitude(t, rock)
    a_cm = (_cm_acceleration(t) - G) @ R
    force, torque = np.zeros(3), np.zeros(3)
    zero = (0.0,) * 6
    for side, mirror in (("left", False), ("right", True)):
        def world(s, nominal=False):
            k, psi = (zero, (0.0, 0.0, 0.0)) if nominal else _wing_motion(s, side)
            return _positions(m, pts, k, psi, 0.0, mirror) @ _attitude(s, rock).T
        for nominal, sign in ((False, -1.0), (True, 1.0)):
            p = [world(t + d, nominal) for d in (-dt, 0.0, dt)]
            acc = (p[2] - 2 * p[1] + p[0]) / dt ** 2 @ R + a_cm  # world acceleration less g, body components
            body = p[1] @ R
            force += sign * (mass @ acc)
            torque += sign * np.sum(mass[:, None] * np.cross(body, acc), axis=0)
    return force, torque


def _ours(m, t, rock, alpha=True):
    """The same from WingAeroQuasiSteady's inertial reaction of each wing, the right one by
    mirroring the canonical wing's: the body's rates and acceleration as the FMU takes them."""
    w, a = _body_rates(t, rock)
    f_s = _specific_force(t, rock)
    if not alpha:
        a = np.zeros(3)
    mirror_pseudo, mirror_polar = np.array([-1.0, 1.0, -1.0]), np.array([1.0, -1.0, 1.0])
    force, torque = np.zeros(3), np.zeros(3)
    for side, sign in (("left", 1.0), ("right", -1.0)):
        k, psi = _wing_motion(t, side)
        bw, ba, bf = (w, a, f_s) if side == "left" else (w * mirror_pseudo, a * mirror_pseudo, f_s * mirror_polar)
        f, tq = (np.array(v) for v in m.wing_inertial_reaction(list(k), *psi, body_omega=tuple(bw), body_alpha=tuple(ba),
                                                                body_specific_force=tuple(bf)))
        force += f if side == "left" else f * mirror_polar
        torque += tq if side == "left" else tq * mirror_pseudo
    return force, torque


ROCK = ((math.radians(1.5), 0.9), (math.radians(2.0), 0.5), (math.radians(0.5), 2.0))
WEIGHT = 81e-6 * 9.81  # N, Table I's mass


def test_in_a_rocking_body_the_reaction_is_newton_euler_of_the_point_masses_and_has_no_mean():
    """One wingbeat of a body rocking 1.5 deg in roll, 2 deg in pitch and 0.5 deg in yaw at the
    wingbeat's frequency, its CM shaken at tens of m/s^2, under a figure-eight stroke: the numpy
    Newton-Euler reference (the points' world accelerations) has a world-frame cycle mean of
    zero to rounding (measured 1e-10 of the weight), ours agrees with it at every sample within
    1e-5 of the largest (measured 1.5e-7 in force, 2.5e-7 in torque), so its mean is zero within
    1e-3 of the weight; without the body's angular acceleration it is 7 % of the weight."""
    m = _model({"left": (0.0,) * 6, "right": (0.0,) * 6}, {"left": (0.0, 0.0), "right": (0.0, 0.0)})
    pts, mass = _points(m)
    n = 64
    ts = np.arange(n) / n / F
    ref_f, ref_t, our_f, our_t, old_f = [], [], [], [], []
    for t in ts:
        R = _attitude(t, ROCK)
        rf, rt = _reference(m, pts, mass, t, ROCK)
        of, ot = _ours(m, t, ROCK)
        ref_f.append(R @ rf); ref_t.append(rt); our_f.append(R @ of); our_t.append(ot)
        old_f.append(R @ _ours(m, t, ROCK, alpha=False)[0])
    ref_f, ref_t, our_f, our_t, old_f = map(np.array, (ref_f, ref_t, our_f, our_t, old_f))
    swing = np.abs(ref_f).max()
    assert swing > WEIGHT  # a reaction larger than the weight swings through the cycle
    assert np.abs(ref_f.mean(axis=0)).max() < 1e-9 * swing  # exact mechanics: no mean
    assert np.abs(our_f - ref_f).max() <= 1e-5 * swing
    assert np.abs(our_t - ref_t).max() <= 1e-5 * np.abs(ref_t).max()
    assert np.abs(our_f.mean(axis=0)).max() < 1e-3 * WEIGHT
    assert np.abs(old_f.mean(axis=0)).max() > 0.05 * WEIGHT


def _hinge_inertia_reference(m, pts, mass, t, rock, shaken=True, dt=1e-6):
    """The moment about the left wing's pitch axis that its mass needs in the rocking, shaken
    body: sum of m (p - root) x (a - g) . s, a each point's world acceleration."""
    k, psi = _wing_motion(t, "left")
    R = _attitude(t, rock)
    p = [_positions(m, pts, *_wing_motion(t + d, "left"), 0.0, False) @ _attitude(t + d, rock).T for d in (-dt, 0.0, dt)]
    acc = (p[2] - 2 * p[1] + p[0]) / dt ** 2 @ R + ((_cm_acceleration(t) - G) @ R if shaken else 0.0)
    root = np.array([0.0, m.get("root_offset"), m.get("root_z")])
    s = _rot("z", -k[0]) @ _rot("x", k[3]) @ np.array([0.0, 1.0, 0.0])
    return float(np.sum(mass[:, None] * np.cross(p[1] @ R - root, acc), axis=0) @ s)


def test_the_hinge_equation_is_euler_about_the_root_in_the_rocking_body():
    """The wing's own inertia in the hinge equation, I_ss ddpsi plus its coupling to stroke,
    deviation and the body's motion (read back from the model's pitch acceleration and its
    aerodynamic hinge moment), against the numpy point masses at prescribed pitch through the
    rocking, shaken wingbeat: within 1e-4 of the largest at every sample (the chordwise
    quadrature), the body's motion moving it by over 2 % of that."""
    m = _model({"left": (0.0,) * 6, "right": (0.0,) * 6}, {"left": (0.0, 0.0), "right": (0.0, 0.0)})
    pts, mass = _points(m)
    geo = m.wing_geometry()
    k_h = m.get("hinge_stiffness")
    ref, ours, still = [], [], []
    for t in np.arange(16) / 16 / F:
        k, (psi, dpsi, ddpsi) = _wing_motion(t, "left")
        w, a = _body_rates(t, ROCK)
        body = dict(body_omega=tuple(w), body_alpha=tuple(a), body_specific_force=tuple(_specific_force(t, ROCK)))
        dd_model = m.pitch_acceleration(list(k), psi, dpsi, **body)
        h0 = m.wing_loads(list(k), psi, dpsi, 0.0, **body)["hinge_moment"]
        coupling = h0 - k_h * psi - (geo["I_ss"] + geo["I_am"]) * dd_model
        ours.append(geo["I_ss"] * ddpsi + coupling)
        ref.append(_hinge_inertia_reference(m, pts, mass, t, ROCK))
        still.append(_hinge_inertia_reference(m, pts, mass, t, ((0.0, 0.0),) * 3, shaken=False))
    ref, ours, still = map(np.array, (ref, ours, still))
    scale = np.abs(ref).max()
    assert np.abs(ours - ref).max() <= 1e-4 * scale
    assert np.abs(ref - still).max() > 0.02 * scale

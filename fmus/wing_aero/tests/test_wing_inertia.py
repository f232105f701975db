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
    """(force, torque about the CM) of both wings' inertial reaction: minus each point's mass
    times its acceleration relative to the body and its Coriolis acceleration in the turning
    body, a + 2 w_b x v, and the moment of that about the CM."""
    pts, mass = _points(m)
    dt = 1e-6
    force, torque = np.zeros(3), np.zeros(3)
    for side, mirror in (("left", False), ("right", True)):
        p = [_positions(m, pts, kin[side], psi[side], s * dt, mirror) for s in (-1, 0, 1)]
        v = (p[2] - p[0]) / (2 * dt)
        a = (p[2] - 2 * p[1] + p[0]) / dt ** 2
        acc = a + 2 * np.cross(omega_b, v)
        force -= mass @ acc
        torque -= np.sum(mass[:, None] * np.cross(p[1], acc), axis=0)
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

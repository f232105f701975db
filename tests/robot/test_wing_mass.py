"""The wings' mass and the body as one mechanical system, closed through the master: in empty
space (no gravity, air a millionth as dense, no feedback) a body flapping its wings with their
inertial reaction keeps its momentum, so the whole system's centre of mass moves on a straight
line, whatever the body does (here it tumbles at about 14 rad/s in pitch)."""
import numpy as np
import pytest

from wriggle import _models, stroke_frequency
from wriggle.orchestrator.master import run

STEP = 2e-5  # s: without aerodynamic damping the hinge's delayed coupling to the body grows at 0.1 ms
KIN = [f"wing_aero.{q}_{side}" for side in ("left", "right") for q in ("phi", "theta", "psi")]


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _first_moments():
    """(M_r, M_y): the wing's first mass moments along its span and chord (membrane over the
    planform, the spar along the span), from the model's geometry."""
    m = _models.WingAeroQuasiSteady()
    m.initialize()
    g = m.wing_geometry()
    r, c, dr = np.array(g["r"]), np.array(g["c"]), g["dr"]
    mass, spar = m.get("wing_mass"), m.get("wing_spar_fraction")
    sigma = (1 - spar) * mass / g["area"]
    return sigma * np.sum(r * c * dr) + spar * mass * m.get("wing_length") / 2, sigma * np.sum(c * c * dr) / 2


def system_centre_of_mass(accelerations=True, stop=0.2):
    """The world position of the centre of mass of body and wings over a run, one mean per
    wingbeat: the body's CM plus R dP / m, dP the wings' first moment moved from where the body's
    mass properties count it."""
    s = stroke_frequency.system("coupled", 15.0)
    for key, value in (("wing_aero.rho", 1e-6), ("rigid_body.g", 0.0), ("wing_aero.wing_inertia", 2),
                       ("controller.k_d", 0.0)):
        s.set(key, value)
    if not accelerations:
        s.connections = [c for c in s.connections if not (c.dst == "wing_aero" and c.dst_var.startswith(
            ("domega", "specific_force")))]
    s.step = STEP
    names = [f"rigid_body.pos_{a}" for a in "xyz"] + [f"rigid_body.q_{a}" for a in "wxyz"] + KIN
    r = run(s, stop_time=stop, variables=names, output_interval=STEP, progress=False)
    assert r.completed, r.error
    M_r, M_y = _first_moments()
    nominal = M_r * np.array([0.0, 1.0, 0.0]) + M_y * np.array([0.0, 0.0, -1.0])
    dP = np.zeros((len(r.time), 3))
    for side, mirror in (("left", 1.0), ("right", -1.0)):
        for k, (phi, th, psi) in enumerate(zip(*(r[f"wing_aero.{q}_{side}"] for q in ("phi", "theta", "psi")))):
            Rsd = _rot("z", -phi) @ _rot("x", th)
            M1 = M_r * Rsd[:, 1] - M_y * (Rsd @ _rot("y", psi))[:, 2]
            dP[k] += (M1 - nominal) * np.array([1.0, mirror, 1.0])
    qw, qx, qy, qz = (r[f"rigid_body.q_{a}"] for a in "wxyz")
    R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                  [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                  [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]]).transpose(2, 0, 1)
    body = np.stack([r[f"rigid_body.pos_{a}"] for a in "xyz"], axis=1)
    cm = body + np.einsum("nij,nj->ni", R, dP) / float(s.value("rigid_body.m"))
    n = round(1 / 120 / STEP)
    means = np.array([cm[i:i + n].mean(axis=0) for i in range(0, len(cm) - n + 1, n)])
    return means, body


def _off_a_line(means):
    t = np.arange(len(means))
    return max(np.abs(means[:, a] - np.polyval(np.polyfit(t, means[:, a], 1), t)).max() for a in range(3))


@pytest.mark.slow
def test_body_and_wings_in_empty_space_keep_their_momentum():
    """Over 0.2 s (24 wingbeats) the system's centre of mass stays within 0.02 mm of a straight
    line (measured 0.005 mm) while the body moves by millimetres; with the wings' reaction
    missing the body's angular acceleration and specific force it leaves the line by over 0.5 mm
    (measured 1.5 mm)."""
    means, body = system_centre_of_mass()
    assert np.abs(body - body[0]).max() > 2e-3
    assert _off_a_line(means) < 2e-5
    without, _ = system_centre_of_mass(accelerations=False)
    assert _off_a_line(without) > 5e-4

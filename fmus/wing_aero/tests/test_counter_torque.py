"""The flapping counter-torque reference of calibration.md (calibrate.flapping_counter_torque_reference)
against the formula written out here from the planform, with the angle of attack read off the
hover wingbeat's samples at peak stroke speed."""
import math

import numpy as np
import pytest

from wriggle import _models, calibrate, wingbeat

PHI0 = _models.calibration["Phi0"]


def test_the_counter_torque_reference_takes_the_angle_of_attack_at_peak_stroke_speed():
    """Hedrick, Cheng & Deng's c = 2 rho C_D 4 f Phi int c r (r + r0)^2 dr over the elliptical
    planform (integrated here on 20 000 points, the reference on the model's 20 strips: they
    agree within 1 %), with C_D at the angle of attack of the samples nearest mid-stroke
    (|cos w t| < 0.05), within 0.5 deg of the reference's interpolated one. That angle is near
    52 deg, not the 37.5 deg of the peak pitch, and the reference then lies within 10 % of the
    model's own yaw damping (measured +5.8 %); at 37.5 deg it would be 30 % below."""
    beat = wingbeat.run(PHI0)
    c_ref, C_D_ref, alpha_ref = calibrate.flapping_counter_torque_reference(PHI0, beat)

    t = beat.time[beat.window]
    w = 2 * math.pi * beat.f
    near = np.abs(np.cos(w * t)) < 0.05
    alpha = math.pi / 2 - float(np.mean(np.abs(beat.series["psi_left"][beat.window][near])))
    assert alpha_ref == pytest.approx(alpha, abs=math.radians(0.5))
    assert math.radians(45) < alpha_ref < math.radians(60)

    m = _models.WingAeroQuasiSteady()
    p = {k: m.get(k) for k in ("wing_length", "mean_chord", "root_offset", "rho", "CD_0", "CD_90")}
    C_D = 0.5 * (p["CD_90"] + p["CD_0"]) - 0.5 * (p["CD_90"] - p["CD_0"]) * math.cos(2 * alpha)
    R, n = p["wing_length"], 20000
    r = (np.arange(n) + 0.5) * R / n
    chord = 4 * p["mean_chord"] / math.pi * np.sqrt(1 - (2 * r / R - 1) ** 2)
    c = 2 * p["rho"] * C_D * 4 * beat.f * PHI0 * float(np.sum(chord * r * (r + p["root_offset"]) ** 2) * R / n)
    assert C_D_ref == pytest.approx(C_D, rel=0.01)
    assert c_ref == pytest.approx(c, rel=0.01)

    model = _models.calibration["yaw_damping"]
    assert c_ref == pytest.approx(model, rel=0.10)
    C_D_peak_pitch = 0.5 * (p["CD_90"] + p["CD_0"]) - 0.5 * (p["CD_90"] - p["CD_0"]) * math.cos(2 * math.radians(37.5))
    assert c * C_D_peak_pitch / C_D < 0.75 * model

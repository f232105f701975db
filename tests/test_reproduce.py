"""Targets of the paper's reproduction that this model meets (the others are reported in
report.md by `wriggle reproduce` and discussed in the issue notes)."""
import numpy as np

from wriggle import reproduce


def test_fig8_lower_frequency_swings_more_and_turns_faster(tmp_path):
    """Fig. 8 (T0 = 0.5 uN m, damping k_d, stroke-averaged wings): from F = 5 to 20 Hz the
    attitude amplitudes and the mean yaw rate fall monotonically (the paper's statement)."""
    res = reproduce.fig8(tmp_path, duration=2.0, reference=False)
    F = sorted(res)
    yaw = [abs(res[f]["yaw_rate"]) for f in F]
    roll = [res[f]["roll_amp"] for f in F]
    pitch = [res[f]["pitch_amp"] for f in F]
    assert yaw[0] > yaw[1] > yaw[2] > 0
    assert roll[0] > roll[1] > roll[2] and pitch[0] > pitch[1] > pitch[2]
    assert all(res[f]["yaw_rate"] < 0 for f in F)  # delta = +90 deg: a right turn
    assert (tmp_path / "fig8_stroke_averaged.png").is_file()


def test_numpy_reference_reduces_to_the_kinematic_model():
    """The Fig. 8 reference integrator with J = I, no drag, no gravity, no damping and the body
    starting at rest turns at the second-order rate of its (offset) oscillation: a check that
    the reference itself is right."""
    W, F = 1.0, 20.0
    Om = 2 * np.pi * F
    t, yaw = reproduce.numpy_reference(F, W * Om, np.pi / 2, 0.0, 0.5, h=1e-4,
                                       p=dict(m=81e-6, J=np.array([1.0, 1.0, 1.0]), r_w=np.zeros(3), b_w=0.0, g=0.0))
    rate = np.polyfit(t, yaw, 1)[0]
    A = W / Om
    assert rate == __import__("pytest").approx(-0.5 * A * A * Om, rel=0.05)

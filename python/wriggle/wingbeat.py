"""Prescribed wingbeats through the wing aerodynamics models (paper Sec. III, Figs. 5-6).

The kinematics are those of PHYSICS.md section 4 and eq. (6):

    phi_L,R(t)   = Phi_m + (Phi +- Phi_delta / 2) cos(2 pi f t)
    theta_L(t)   = +Theta sin(2 pi f t),  theta_R(t) = -Theta sin(2 pi f t)

"flat" is Theta = 0; "oval" mirrors the deviation between the wings so that one rises while
the other falls (with theta > 0 tip up on each wing). The wing models integrate their passive
pitch from psi = 0 at t = 0; cycle averages are taken after ``settle`` cycles, over windows of
whole cycles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wriggle.orchestrator.files import ResultFile
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD, RAD_PER_DEG
from .registry import PORTS
from .signals import harmonic, whole_cycles

KINEMATIC_INPUTS = list(PORTS["kinematics"][:12])  # each wing's stroke and deviation angles and their derivatives
LOADS = PORTS["loads"]
BODY_MOTION = PORTS["body_motion"]
FLAPPING_FREQUENCY = 120.0  # Hz [paper]


def wing_kinematics(t, f, Phi, Phi_delta=0.0, Phi_m=0.0, Theta=0.0):
    """The 12 kinematic inputs (KINEMATIC_INPUTS order) at time t (scalar or array)."""
    w = 2.0 * math.pi * f
    c, s = np.cos(w * t), np.sin(w * t)
    out = []
    for amp, dev in ((Phi + 0.5 * Phi_delta, Theta), (Phi - 0.5 * Phi_delta, -Theta)):
        out += [Phi_m + amp * c, -amp * w * s, -amp * w * w * c,
                dev * s, dev * w * c, -dev * w * w * s]
    return np.array(out)


@dataclass
class Wingbeat:
    f: float
    step: float
    time: np.ndarray
    series: dict = field(repr=False)
    window: slice = field(default_factory=lambda: slice(None))  # averaging window (whole cycles)
    root_z: float = 7e-3  # m: height of the wing roots above the CM in this run

    def mean(self, name):
        """The mean of a series over the averaging window (whole wingbeats)."""
        return float(np.mean(self.series[name][self.window]))

    def peak(self, name):
        """The largest magnitude of a series over the averaging window."""
        return float(np.max(np.abs(self.series[name][self.window])))

    def first_harmonic(self, name):
        """The complex first harmonic at the flapping frequency of a series."""
        return harmonic(self.time[self.window], self.series[name][self.window], self.f)


def run(Phi, Phi_delta=0.0, Phi_m=0.0, Theta=0.0, f=FLAPPING_FREQUENCY, settle=9, average=3, step=1e-4,
        model="WingAeroQuasiSteady", parameters=None, record=LOADS + ("lift", "lift_left", "lift_right", "psi_left",
                                                                       "psi_right"), body=None):
    """Drives one wing model class (wriggle._models, no FMI) with prescribed kinematics; returns
    the recorded outputs, sampled at the communication points with the inputs of that instant.
    body: {"omega_z": 1.0, ...}, the body's motion (BODY_MOTION inputs, body frame), held
    constant.
    For the calibration (which fits the model, so it drives it at any amplitude and body rate)
    and the wing model's unit tests; the experiments use the ``wingbeat`` system through the
    master (through_master)."""
    from . import _models

    cls = getattr(_models, model)
    m = cls()
    for k, v in (parameters or {}).items():
        m.set(k, v)
    names = [r for r in record if any(v["name"] == r for v in cls.variables())]
    vin = np.array([cls.vr(n) for n in KINEMATIC_INPUTS], dtype=np.uint32)
    vcyc = np.array([cls.vr(n) for n in ("Phi", "Phi_delta", "Phi_m")], dtype=np.uint32)
    vout = np.array([cls.vr(n) for n in names], dtype=np.uint32)
    ncyc, nwin = whole_cycles(f, average / f, step)
    _, nset = whole_cycles(f, settle / f, step)
    n = nset + nwin
    t = np.arange(n + 1) * step
    kin = wing_kinematics(t, f, Phi, Phi_delta, Phi_m, Theta)
    m.set_real(vcyc, np.array([Phi, Phi_delta, Phi_m]))
    for k, v in (body or {}).items():
        m.set(k, v)
    m.set_real(vin, kin[:, 0].copy())
    m.initialize()
    out = np.empty((n + 1, len(names)))
    for i in range(n + 1):
        m.set_real(vin, kin[:, i].copy())
        out[i] = m.get_real(vout)
        if i < n:
            m.do_step(t[i], step)
    root_z = m.get("root_z") if any(v["name"] == "root_z" for v in cls.variables()) else 0.0
    return Wingbeat(f, step, t, {k: out[:, j] for j, k in enumerate(names)}, slice(nset, n), root_z)


def through_master(Theta=0.0, settle=9, average=3, settings=(), stop_time=None):
    """One wingbeat experiment as the shipped ``wingbeat`` system (the controller's flapping
    mode at the hover amplitude driving WingAeroQuasiSteady) run by the FMI master; the
    deviation Theta (rad) as controller.deviation_amplitude. Outputs at every step; the
    averaging window is the last ``average`` cycles after ``settle`` (``stop_time``, s: the
    wingbeats that fit in it settle, less the ``average`` ones)."""
    from .analysis import run
    from .systems import shipped

    s = shipped("wingbeat")
    s.set("controller.deviation_amplitude", Theta)
    for key, value in settings:
        s.set(key, value)
    f = float(s.value("controller.flapping_frequency"))
    if stop_time is not None:
        settle = math.floor(float(stop_time) * f + 1e-9) - average
        if settle < 0:
            raise ValueError(f"a stop time of {stop_time:g} s holds fewer than the {average} wingbeats averaged at "
                             f"{f:g} Hz")
    _, nset = whole_cycles(f, settle / f, s.step) if settle > 0 else (0, 0)
    _, nwin = whole_cycles(f, average / f, s.step)
    n = nset + nwin
    s.stop_time = n * s.step
    wing = [v.name for v in s.component("wing_aero").md.modelVariables if v.causality == "output" and v.type == "Real"]
    kin = ["phi_left", "theta_left", "theta_right", "Phi"]
    r = run(s, variables=[f"wing_aero.{v}" for v in wing] + [f"controller.{v}" for v in kin], progress=False)
    if not r.completed:
        raise RuntimeError(f"wingbeat run failed: {r.error}")
    series = {v: r[f"wing_aero.{v}"] for v in wing}
    series.update({v: r[f"controller.{v}"] for v in kin})
    return Wingbeat(f, s.step, r.time, series, slice(nset, n), float(s.value("wing_aero.root_z")))


def roll_about_roots(beat):
    """First harmonic of the roll torque about the wing roots' midpoint (0, 0, root_z) of the
    run rather than the CM: tau_x + root_z F_y (tau_P = tau_CM - P x F)."""
    return beat.first_harmonic("torque_x") + beat.root_z * beat.first_harmonic("force_y")


def phase_difference_deg(a, b):
    """Phase of harmonic a minus that of b, in (-180, 180] deg."""
    d = math.degrees(np.angle(a) - np.angle(b))
    return (d + 180.0) % 360.0 - 180.0


def study(out_dir, deviations=(0.0, 7.5, 15.0), stop_time=None):
    """``wriggle wingbeat``: one wingbeat experiment per deviation amplitude (deg) through the
    master; per run its mean lift, peak passive pitch, the first harmonics of the roll and
    pitch torques and their phase differences, in wingbeat_summary.csv; Fig. 5 (oval) and
    Fig. 6 (flat) in out_dir. Returns the rows ({name: SI value}, the phases in deg)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    beats, rows = {}, []
    for Th in deviations:
        label = "flat" if Th == 0 else f"oval, deviation {Th:g} deg"
        b = through_master(Th * RAD_PER_DEG, stop_time=stop_time)
        beats[label] = b
        r, p, rl = (b.first_harmonic(n) for n in ("torque_x", "torque_y", "torque_x_lift"))
        ra = roll_about_roots(b)
        rows.append({"label": label, "deviation_deg": Th, "mean_lift_N": b.mean("lift"),
                     "peak_psi_rad": b.peak("psi_left"), "roll_first_harmonic_Nm": abs(r),
                     "pitch_first_harmonic_Nm": abs(p),
                     "roll_minus_pitch_phase_deg": phase_difference_deg(r, p) if abs(r) > 1e-12 else math.nan,
                     "roll_of_vertical_forces_minus_pitch_phase_deg":
                         phase_difference_deg(rl, p) if abs(rl) > 1e-12 else math.nan,
                     "roll_about_roots_minus_pitch_phase_deg":
                         phase_difference_deg(ra, p) if abs(ra) > 1e-12 else math.nan,
                     "Phi0_rad": float(b.series["Phi"][-1])})
    columns = [k for k in rows[0] if k not in ("label", "Phi0_rad")]
    with ResultFile(out / "wingbeat_summary.csv") as summary:
        summary.f.write(",".join(columns) + "\n")
        for row in rows:
            summary.f.write(",".join(repr(float(row[k])) for k in columns) + "\n")
    for row, (label, b) in zip(rows, beats.items()):
        name = "fig6_flat" if label == "flat" else f"fig5_oval_{label.split()[-2]}deg"
        plot_wingbeats({label: b}, out / f"{name}.png",
                       f"One wingbeat at Phi_0 = {row['Phi0_rad'] * DEG_PER_RAD:.1f} deg, 120 Hz: {label}")
    return rows


def _headroom(ax, fraction):
    """Raises the top of an axis by ``fraction`` of its span, for a legend above the curves."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + fraction * (hi - lo))


def plot_wingbeats(beats, path, title):
    """Figs. 5-6 style: one wingbeat of kinematics (top), the lift of each wing and of both with
    its cycle mean against the weight (middle), and the roll / pitch torques (bottom), with each
    torque's first harmonic dashed. beats: {label: Wingbeat}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, len(beats), figsize=(6.5 * len(beats), 9.5), sharex=True, squeeze=False,
                             constrained_layout=True)
    for col, (label, b) in enumerate(beats.items()):
        per = int(round(1.0 / (b.f * b.step)))
        k = slice(b.window.stop - per, b.window.stop + 1)
        phase = (b.time[k] - b.time[k][0]) * b.f * 360.0
        top, middle, bottom = axes[0, col], axes[1, col], axes[2, col]
        for name, style, text in (("phi_left", "-", "stroke phi"), ("theta_left", "-", "deviation theta"),
                                  ("psi_left", "-", "pitch psi (passive)"), ("theta_right", ":", "theta, right wing")):
            top.plot(phase, b.series[name][k] * DEG_PER_RAD, style, label=text)
        top.set_ylabel("left wing angles (deg)")
        if len(beats) > 1:  # one beat: the figure's title names it
            top.set_title(label, fontsize=10)
        _headroom(top, 0.35)  # the legends sit above the data, never on it
        top.legend(fontsize=8, loc="upper center", ncol=4)
        top.grid(alpha=0.3)
        for name, style, text in (("lift_left", "-", "left wing"), ("lift_right", ":", "right wing"),
                                  ("lift", "-", "both wings")):
            if name in b.series:
                middle.plot(phase, b.series[name][k] * 1e3, style, lw=1.6 if name == "lift" else 1.0,
                            color="k" if name == "lift" else None, label=text)
        middle.axhline(b.mean("lift") * 1e3, color="k", ls="--", lw=0.8,
                       label=f"cycle mean {b.mean('lift') * 1e3:.3f} mN")
        from ._models import RigidBody

        start = {v["name"]: v["start"] for v in RigidBody.variables()}
        middle.axhline(start["m"] * start["g"] * 1e3, color="tab:orange", lw=0.8,
                       label=f"weight m g = {start['m'] * start['g'] * 1e3:.3f} mN")
        middle.set_ylabel("lift, body z (mN)")
        _headroom(middle, 0.4)
        middle.legend(fontsize=8, loc="upper center", ncol=3)
        middle.grid(alpha=0.3)
        for name, color, text in (("torque_x", "tab:red", "roll"), ("torque_y", "tab:green", "pitch")):
            y = b.series[name][k]
            A = b.first_harmonic(name)
            fit = np.real(A * np.exp(2j * math.pi * b.f * b.time[k]))
            bottom.plot(phase, y * 1e6, color=color, label=f"{text} torque")
            bottom.plot(phase, fit * 1e6, "--", color=color,
                        label=f"{text} 1st harmonic: {abs(A) * 1e6:.2f} uN m, {math.degrees(np.angle(A)):.0f} deg")
        bottom.set_xlabel("phase of the wingbeat (deg)")
        bottom.set_ylabel("torque about the CM (uN m)")
        _headroom(bottom, 0.45)
        bottom.legend(fontsize=8, loc="upper center", ncol=2)
        bottom.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path, dpi=120)

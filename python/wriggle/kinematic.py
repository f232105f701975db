"""The kinematic wriggle of the paper's Sec. II: the shipped ``kinematics`` system
(FlightController in torque mode driving the RigidBody FMU) run by the FMI master.

With an isotropic inertia J = j I, no drag and no gravity the RigidBody FMU is the paper's
kinematic model (w x J w vanishes; the torque is scaled by j). It is driven by the torque of
eq. (1),

    tau = T0 [s sin(2 pi F t), sin(2 pi F t + delta), 0],

T0 = j W2 (2 pi F) and s = W1 / W2, W_i being the body-rate amplitudes. The initial state is
that of the zero-mean solution, w(0) = -[W1, W2 cos(delta)] and pitch(0) = -A2 sin(delta)
(the system derives it from those parameters), so rates and angles oscillate about zero as
in eq. (5) and the paper's Fig. 3, and the attitude does not drift. The controller samples
the torque at the middle of each 0.1 ms hold interval: sampling at its start would add a
bias of T0 h / 2 to the rates, which integrates to an attitude drift.

Sign convention (z up, yaw positive counter-clockwise seen from above): to second order in
the attitude amplitudes A_i = W_i / (2 pi F) the cycle-averaged yaw rate is

    mean d(yaw)/dt = -(1/2) A1 A2 (2 pi F) sin(delta),

so delta > 0 (pitch leads roll, roll lags pitch) turns right (negative yaw) and delta < 0
turns left, as the paper's Fig. 9 says of roll lagging and leading pitch.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wriggle.orchestrator.files import ResultFile
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD
from .signals import whole_cycles

KINEMATIC_PARAMETERS = {"J1": 1.0, "J2": 1.0, "J3": 1.0, "b_w": 0.0, "g": 0.0}
RECORDED = ("roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "yaw_rate")


def second_order_yaw_rate(A1, A2, F, delta):
    """Cycle-averaged yaw rate (rad/s) to second order in the attitude amplitudes (rad)."""
    return -0.5 * A1 * A2 * (2.0 * math.pi * F) * math.sin(delta)


@dataclass
class KinematicRun:
    F: float
    W1: float
    W2: float
    delta: float
    step: float
    cycles: int
    time: np.ndarray
    series: dict = field(repr=False)
    summary: dict = field(default_factory=dict, repr=False)

    @property
    def A1(self):
        """Roll amplitude (rad): the body-rate amplitude W1 over 2 pi F."""
        return self.W1 / (2 * math.pi * self.F)

    @property
    def A2(self):
        """Pitch amplitude (rad): W2 over 2 pi F."""
        return self.W2 / (2 * math.pi * self.F)

    @property
    def mean_yaw_rate(self):
        """The master's summary: the slope of yaw over the analysis window (rad/s)."""
        return self.summary.get("mean_yaw_rate", math.nan)

    @property
    def predicted_yaw_rate(self):
        """The second-order prediction of eq. (4) for this run (rad/s)."""
        return second_order_yaw_rate(self.A1, self.A2, self.F, self.delta)


def system(F, W1, W2=None, delta=math.pi / 2, duration=0.5):
    """The shipped ``kinematics`` system set for frequency F (Hz), body-rate amplitudes W1
    (roll), W2 (pitch) in rad/s and phase delta (rad), over whole cycles of ``duration``; its
    zero-mean initial state follows (a derivation of the system)."""
    from .systems import shipped

    if F <= 0 or duration <= 0:
        raise ValueError("F and duration must be positive")
    W2 = W1 if W2 is None else W2
    if not W2 > 0:  # T0 comes from the pitch amplitude, the roll one from the scale
        raise ValueError("the pitch rate amplitude W2 must be positive")
    s = shipped("kinematics")
    j = float(s.value("rigid_body.J2"))
    w = 2.0 * math.pi * F
    s.set("controller.wriggle_frequency", F)
    s.set("controller.wriggle_torque_amplitude", j * W2 * w)
    s.set("controller.wriggle_roll_torque_scale", W1 / W2)
    s.set("controller.wriggle_phase", delta)
    cycles, n = whole_cycles(F, duration, s.step)
    s.stop_time = n * s.step
    return s, W2, cycles


def run(F, W1, W2=None, delta=math.pi / 2, duration=0.5):
    """Kinematic wriggle through the master on the ``kinematics`` system; the body's outputs at
    every step and the master's summary."""
    from .analysis import run as master_run

    s, W2, cycles = system(F, W1, W2, delta, duration)
    r = master_run(s, variables=[f"rigid_body.{n}" for n in RECORDED], progress=False)
    if not r.completed:
        raise RuntimeError(f"kinematic run failed: {r.error}")
    return KinematicRun(F, W1, W2, delta, s.step, cycles, r.time,
                        {name: r[f"rigid_body.{name}"] for name in RECORDED}, r.summary)


def write_csv(path, runs_by_label):
    """One CSV per run set: time, then <label>.rigid_body.<variable> columns (SI units)."""
    labels = list(runs_by_label)
    n = min(len(r.time) for r in runs_by_label.values())
    with ResultFile(path) as out:
        f = out.f
        w = csv.writer(f)
        w.writerow(["time"] + [f"{lab}.rigid_body.{v}" for lab in labels for v in RECORDED])
        first = runs_by_label[labels[0]]
        for i in range(n):
            row = [repr(float(first.time[i]))]
            for lab in labels:
                row += [repr(float(runs_by_label[lab].series[v][i])) for v in RECORDED]
            w.writerow(row)


def study(out_dir, duration=0.5, progress=print):
    """The Fig. 3 study: (a) fixed attitude amplitude, (b) fixed body-rate amplitude, at
    F = 60, 120, 240 Hz; (c) roll rate amplitude 1000, 500, 0 deg/s against pitch 1000 deg/s;
    (d) phase sweep delta = 0..180 deg. Writes summary.csv, one time-series CSV per set and
    fig3_kinematics.png into out_dir; returns the summary rows."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    W = 1000.0 / DEG_PER_RAD  # 1000 deg/s
    A = 0.05          # rad, set (a)
    sets = {
        "a_fixed_attitude": {f"F{F}": dict(F=F, W1=A * 2 * math.pi * F) for F in (60, 120, 240)},
        "b_fixed_rate": {f"F{F}": dict(F=F, W1=W) for F in (60, 120, 240)},
        "c_roll_amplitude": {f"roll{int(r)}": dict(F=120, W1=r / DEG_PER_RAD, W2=W) for r in (1000, 500, 0)},
        "d_phase": {f"delta{d}": dict(F=120, W1=W, delta=d / DEG_PER_RAD) for d in range(0, 181, 15)},
    }
    rows, runs = [], {}
    total = sum(len(s) for s in sets.values())
    done = 0
    for set_name, cases in sets.items():
        runs[set_name] = {}
        for label, kw in cases.items():
            r = run(duration=duration, **kw)
            runs[set_name][label] = r
            done += 1
            pred = r.predicted_yaw_rate
            rows.append({
                "set": set_name, "case": label, "F_Hz": r.F,
                "W_roll_deg_s": r.W1 * DEG_PER_RAD, "W_pitch_deg_s": r.W2 * DEG_PER_RAD, "delta_deg": r.delta * DEG_PER_RAD,
                "A_roll_deg": r.A1 * DEG_PER_RAD, "A_pitch_deg": r.A2 * DEG_PER_RAD,
                "mean_yaw_rate_deg_s": r.mean_yaw_rate * DEG_PER_RAD,
                "second_order_deg_s": pred * DEG_PER_RAD,
                "ratio": (r.mean_yaw_rate / pred) if abs(pred) > 1e-12 else float("nan"),
            })
            if progress:
                progress(f"  [{done:2d}/{total}] {set_name:17s} {label:9s} "
                         f"mean yaw rate {r.mean_yaw_rate * DEG_PER_RAD:9.3f} deg/s")
        if set_name != "d_phase":
            write_csv(out_dir / f"{set_name}.csv", runs[set_name])
    with ResultFile(out_dir / "summary.csv") as out:
        w = csv.DictWriter(out.f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot_study(runs, out_dir / "fig3_kinematics.png")
    return rows


def _pretty(label):
    """A run's label as a legend says it: F60 -> 60 Hz, roll500 -> 500 deg/s (of roll rate)."""
    if label.startswith("F") and label[1:].isdigit():
        return f"{label[1:]} Hz"
    if label.startswith("roll") and label[4:].isdigit():
        return f"{label[4:]} deg/s"
    return label


def plot_study(runs, path):
    """Fig. 3 of the paper: the attitude traces and the yaw rate against the prediction."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), constrained_layout=True)
    titles = {
        "a_fixed_attitude": "(a) attitude amplitude 0.05 rad (2.9 deg)",
        "b_fixed_rate": "(b) body-rate amplitude 1000 deg/s",
        "c_roll_amplitude": "(c) F = 120 Hz, pitch 1000 deg/s, roll as labelled",
    }
    for col, (set_name, title) in enumerate(titles.items()):
        top, bottom = axes[0, col], axes[1, col]
        for label, r in runs[set_name].items():
            k = slice(0, min(len(r.time), 3 * int(round(1 / (r.F * r.step))) + 1))
            text = _pretty(label)
            line, = top.plot(r.time[k] * 1e3, r.series["roll"][k] * DEG_PER_RAD, label=f"{text}, roll")
            top.plot(r.time[k] * 1e3, r.series["pitch"][k] * DEG_PER_RAD, "--", color=line.get_color(),
                     label=f"{text}, pitch")
            bottom.plot(r.time, r.series["yaw"] * DEG_PER_RAD, color=line.get_color(),
                        label=f"{text}: {r.mean_yaw_rate * DEG_PER_RAD:.1f} deg/s")
        top.set_title(title, fontsize=10)
        top.set_xlabel("time (ms), first three cycles")
        top.set_ylabel("roll (solid), pitch (dashed) (deg)")
        lo, hi = top.get_ylim()
        top.set_ylim(lo, hi + 0.45 * (hi - lo))  # the legend above the traces, not on them
        top.legend(fontsize=7, ncol=3, loc="upper center")
        top.grid(alpha=0.3)
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("yaw (deg)")
        bottom.legend(fontsize=8, title="mean yaw rate", title_fontsize=8)
        bottom.grid(alpha=0.3)
    fig.suptitle("Kinematic wriggle (J = I, no drag, no gravity) through the RigidBody FMU, 0.1 ms steps")
    save_figure(fig, path, dpi=120)

    # the phase sweep
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    d = runs["d_phase"]
    deltas = np.array([r.delta for r in d.values()])
    sim = np.array([r.mean_yaw_rate for r in d.values()])
    fine = np.linspace(0, math.pi, 181)
    r0 = next(iter(d.values()))
    ax.plot(fine * DEG_PER_RAD, [second_order_yaw_rate(r0.A1, r0.A2, r0.F, x) * DEG_PER_RAD for x in fine],
            label="second order: -(1/2) A1 A2 2piF sin(delta)")
    ax.plot(deltas * DEG_PER_RAD, sim * DEG_PER_RAD, "o", label="RigidBody FMU")
    ax.set_xlabel("phase delta (deg)")
    ax.set_ylabel("mean yaw rate (deg/s)")
    ax.set_title("(d) F = 120 Hz, 1000 deg/s on both axes")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, Path(path).with_name("fig3d_phase.png"), dpi=120)

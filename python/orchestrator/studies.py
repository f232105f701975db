"""Studies shipped as commands (``wriggle study NAME``), each a sweep on every core:

- ``phase``: the kinematics system, delta = 0..180 deg, with the sin(delta) fit;
- ``frequency``: the shipped ``flight`` system (stroke-averaged wings), setpoints of the given amplitude at
  F = 2..20 Hz: yaw rate against the largest position error, the trade-off of the paper's
  conclusions (lower F turns faster but swings the body more); the recommended setting is the
  fastest turn whose position error stays within ``--max-position-error``;
- ``amplitude``: the ``flight`` system at 10 Hz over a grid of roll and pitch setpoint amplitudes
  (heat map).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from . import sweep as sw
from .files import temporary_folder
from .ssp import write_ssp
from .system import shipped

DEG = 180.0 / math.pi


def _bytes(system):
    with temporary_folder() as tmp:
        return write_ssp(system, tmp / "s.ssp").read_bytes()


def _plot(path, x, ys, xlabel, labels, title, twin=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for y, lab, style in zip(ys, labels, ("ko", "b-")):
        ax.plot(x, y, style, label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mean yaw rate (deg/s)")
    ax.grid(alpha=0.3)
    if twin is not None:
        ax2 = ax.twinx()
        ax2.plot(x, twin, "s--", color="tab:red", label="largest position error")
        ax2.set_ylabel("largest position error (mm)", color="tab:red")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def phase(out_dir, workers=None, progress=True):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = np.linspace(0, math.pi, 13)
    # the kinematics system derives its zero-mean initial state from the phase (a derivation)
    rows = sw.run_to_csv(sw.Sweep(_bytes(shipped("kinematics")), grids=[("controller.wriggle_phase", list(d))]),
                         out_dir / "phase.csv", ["controller.wriggle_phase"], workers=workers, progress=progress)
    y = np.array([r["mean_yaw_rate_deg_s"] for r in rows])
    C = float(np.sum(y * np.sin(d)) / np.sum(np.sin(d) ** 2))
    worst = float(np.max(np.abs(y - C * np.sin(d))) / abs(C))
    fine = np.linspace(0, math.pi, 181)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    ax.plot(d * DEG, y, "ko", label="simulated (kinematics system)")
    ax.plot(fine * DEG, C * np.sin(fine), "b-", label=f"{C:.3f} sin(delta) deg/s")
    ax.set_xlabel("phase delta (deg)")
    ax.set_ylabel("mean yaw rate (deg/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Phase sweep: largest deviation from the sin law {100 * worst:.2f} % of the amplitude", fontsize=10)
    fig.savefig(out_dir / "phase.png", dpi=110)
    plt.close(fig)
    return {"amplitude_deg_s": C, "worst_relative_deviation": worst}


def frequency(out_dir, amplitude=10 / DEG, max_position_error=10.0, workers=None, progress=True):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    s = shipped("flight")
    s.set("controller.wriggle_roll_amplitude", amplitude)
    s.set("controller.wriggle_pitch_amplitude", amplitude)
    F = [2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0]
    rows = sw.run_to_csv(sw.Sweep(_bytes(s), grids=[("controller.wriggle_frequency", F)]), out_dir / "frequency.csv",
                         ["controller.wriggle_frequency"], workers=workers, progress=progress)
    # the mean yaw rate where yaw is linear over the window; where it accelerates (no yaw damping
    # in the defaults), the rate at the window's end, flagged in the CSV by an empty mean
    yaw = np.array([r["mean_yaw_rate_deg_s"] if math.isfinite(r["mean_yaw_rate_deg_s"]) else r["yaw_rate_end_deg_s"]
                    for r in rows])
    err = np.array([r["max_position_error_mm"] for r in rows])
    _plot(out_dir / "frequency.png", F, [yaw], "wriggle frequency F (Hz)", ["mean yaw rate"],
          f"Closed-loop flight, setpoints {amplitude * DEG:g} deg, stroke-averaged wings", twin=err)
    ok = [(abs(y), f, e) for y, f, e, r in zip(yaw, F, err, rows) if r["status"] == "ok" and e <= max_position_error]
    best = max(ok) if ok else None
    return {"frequencies": F, "yaw_rates_deg_s": yaw.tolist(), "position_errors_mm": err.tolist(),
            "accelerating": [not math.isfinite(r["mean_yaw_rate_deg_s"]) for r in rows],
            "recommended": None if best is None else {"wriggle_frequency": best[1], "yaw_rate_deg_s": best[0],
                                                      "position_error_mm": best[2]}}


def amplitude(out_dir, workers=None, progress=True):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    amps = [a / DEG for a in (0.0, 5.0, 10.0, 15.0, 20.0)]
    keys = ["controller.wriggle_roll_amplitude", "controller.wriggle_pitch_amplitude"]
    rows = sw.run_to_csv(sw.Sweep(_bytes(shipped("flight")), grids=[(keys[0], amps), (keys[1], amps)]),
                         out_dir / "amplitude.csv", keys, workers=workers, progress=progress)
    sw.plot(rows, keys, out_dir / "amplitude.png")
    return {"runs": len(rows), "failed": sum(r["status"] != "ok" for r in rows)}


STUDIES = {"phase": phase, "frequency": frequency, "amplitude": amplitude}

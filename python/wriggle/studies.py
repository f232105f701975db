"""Studies shipped as commands (``wriggle study NAME``), each a sweep on every core:

- ``phase``: the kinematics system, delta = 0..180 deg, with the sin(delta) fit;
- ``frequency``: the shipped ``flight`` system (stroke-averaged wings), setpoints of the given amplitude at
  F = 2..20 Hz: yaw rate against the largest position error, the trade-off of the paper's
  conclusions (lower F turns faster but swings the body more); the recommended setting is the
  fastest turn whose position error stays within ``--max-position-error``;
- ``amplitude``: the ``flight`` system at 10 Hz over a grid of roll and pitch setpoint amplitudes
  (heat map).

Each reports the wriggle summary's columns and, in its CSVs, any ``metrics`` given
(wriggle.orchestrator.metrics) by their names, as ``wriggle sweep`` does.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from . import sweep_rows
from wriggle.orchestrator import sweep as sw
from wriggle.orchestrator.files import ResultFile
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD
from . import catalogue
from .systems import shipped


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
    save_figure(fig, path, dpi=110)


def phase(out_dir, workers=None, progress=True, metrics=()):
    """The yaw rate against the wriggle phase delta (0 .. 180 deg) in the kinematics system, against
    the second-order prediction; phase.csv and phase.png in out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = np.linspace(0, math.pi, 13)
    # the kinematics system derives its zero-mean initial state from the phase (a derivation)
    rows = sw.run_to_csv(sweep_rows.sweep(shipped("kinematics"), grids=[("controller.wriggle_phase", list(d))],
                                          metrics=metrics),
                         out_dir / "phase.csv", ["controller.wriggle_phase"], workers=workers, progress=progress)
    y = np.array([r["mean_yaw_rate_deg_s"] for r in rows])
    C = float(np.sum(y * np.sin(d)) / np.sum(np.sin(d) ** 2))
    worst = float(np.max(np.abs(y - C * np.sin(d))) / abs(C))
    fine = np.linspace(0, math.pi, 181)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    ax.plot(d * DEG_PER_RAD, y, "ko", label="simulated (kinematics system)")
    ax.plot(fine * DEG_PER_RAD, C * np.sin(fine), "b-", label=f"{C:.3f} sin(delta) deg/s")
    ax.set_xlabel("phase delta (deg)")
    ax.set_ylabel("mean yaw rate (deg/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Phase sweep: largest deviation from the sin law {100 * worst:.2f} % of the amplitude", fontsize=10)
    save_figure(fig, out_dir / "phase.png", dpi=110)
    return {"amplitude_deg_s": C, "worst_relative_deviation": worst}


def frequency(out_dir, amplitude=10 / DEG_PER_RAD, max_position_error=10.0, workers=None, progress=True, metrics=()):
    """The closed-loop yaw rate and the position error against the wriggle frequency at the
    given setpoint amplitude (rad), and the frequency of the fastest turn whose position error stays within
    max_position_error (mm); frequency.csv and frequency.png in out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    s = shipped("flight")
    s.set("controller.wriggle_roll_amplitude", amplitude)
    s.set("controller.wriggle_pitch_amplitude", amplitude)
    F = [2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0]
    rows = sw.run_to_csv(sweep_rows.sweep(s, grids=[("controller.wriggle_frequency", F)], metrics=metrics), out_dir / "frequency.csv",
                         ["controller.wriggle_frequency"], workers=workers, progress=progress)
    # the mean yaw rate where yaw is linear over the window; where it accelerates (no yaw damping
    # in the defaults), the rate at the window's end, flagged in the CSV by an empty mean
    yaw = np.array([r["mean_yaw_rate_deg_s"] if math.isfinite(r["mean_yaw_rate_deg_s"]) else r["yaw_rate_end_deg_s"]
                    for r in rows])
    err = np.array([r["max_position_error_mm"] for r in rows])
    _plot(out_dir / "frequency.png", F, [yaw], "wriggle frequency F (Hz)", ["mean yaw rate"],
          f"Closed-loop flight, setpoints {amplitude * DEG_PER_RAD:g} deg, stroke-averaged wings", twin=err)
    ok = [(abs(y), f, e) for y, f, e, r in zip(yaw, F, err, rows) if r["status"] == "ok" and e <= max_position_error]
    best = max(ok) if ok else None
    return {"frequencies": F, "yaw_rates_deg_s": yaw.tolist(), "position_errors_mm": err.tolist(),
            "accelerating": [not math.isfinite(r["mean_yaw_rate_deg_s"]) for r in rows],
            "recommended": None if best is None else {"wriggle_frequency": best[1], "yaw_rate_deg_s": best[0],
                                                      "position_error_mm": best[2]}}


def amplitude(out_dir, workers=None, progress=True, metrics=()):
    """The closed-loop yaw rate over a grid of roll and pitch setpoint amplitudes;
    amplitude.csv and amplitude.png (a heat map) in out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    amps = [a / DEG_PER_RAD for a in (0.0, 5.0, 10.0, 15.0, 20.0)]
    keys = ["controller.wriggle_roll_amplitude", "controller.wriggle_pitch_amplitude"]
    s = shipped("flight")
    rows = sw.run_to_csv(sweep_rows.sweep(s, grids=[(keys[0], amps), (keys[1], amps)], metrics=metrics),
                         out_dir / "amplitude.csv", keys, workers=workers, progress=progress)
    from .figures import sweep_axes, sweep_figure

    sweep_figure(rows, keys, out_dir / "amplitude.png", axis=sweep_axes(s, keys),
            title=f"The flight system, wriggle at {s.value('controller.wriggle_frequency'):g} Hz: the mean yaw rate "
                  f"over the setpoint amplitudes")
    return {"runs": len(rows), "failed": sum(r["status"] != "ok" for r in rows)}




# ---------------------------------------------------------------- heading regulation under disturbance

HEADING_STD = [0.0, 5e-9, 1e-8, 2e-8, 3.5e-8, 5e-8]   # N m: the tether torque's standard deviation per axis
HEADING_TAU = [0.05, 0.2, 1.0]                # s: its correlation time
HOLD_LIMIT = 10.0                             # deg: "holds the heading" = within this after settling
LOST_LIMIT = 100.0                            # mm: a run whose CM went farther from its start lost its hover
LATENCIES = [0.0, 2.5e-4, 5e-4, 7.5e-4, 1e-3, 2e-3, 5e-3]  # s: the motion-capture latencies tried
LATENCY_SEEDS = 4                             # sensor-noise seeds per latency


def heading(out_dir, seeds=8, workers=None, dask=None, progress=True, stds=None, taus=None, stop_time=5.0,
            sensing=("ideal", "realistic"), metrics=()):
    """Monte Carlo of heading regulation against the tether disturbance (RigidBody's
    Ornstein-Uhlenbeck torque, standard deviation x correlation time on a grid, ``seeds`` seeds
    each): the shipped ``heading`` system (a +90 deg step at 0.5 s, the error judged from 3 s),
    and beside it the open-loop left turn of the flight-test system under the same
    disturbances (Fig. 10: wriggling from 0.5 s with no heading loop). ``sensing``: the heading
    loop with ideal sensing (the controller reads the body's state) and/or with realistic
    sensing (the catalogue's realistic sensing preset: motion capture with latency and noise, a gyro with a
    drifting bias; the seed axis seeds the sensors' noise too). Returns the table rows."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stds, taus = stds or HEADING_STD, taus or HEADING_TAU
    grids = [("rigid_body.disturbance_torque_std", list(stds)), ("rigid_body.disturbance_time_constant", list(taus))]
    keys = [k for k, _ in grids] + [sweep_rows.SEED_PARAMETER]
    engine = "dask" if dask else "pool"
    closed = shipped("heading")
    rows_c = {}
    for kind in sensing:
        s = shipped("heading")
        if kind == "realistic":
            for key, value in catalogue.preset("sensing", "realistic"):
                s.set(key, value)
        elif kind != "ideal":
            raise ValueError(f"unknown sensing {kind!r}; choose ideal or realistic")
        rows_c[kind] = sw.run_to_csv(sweep_rows.sweep(s, grids=grids, seeds=seeds, stop_time=stop_time, metrics=metrics),
                                     out_dir / f"heading_closed_{kind}.csv", keys, engine=engine, dask=dask,
                                     workers=workers, progress=progress)
    open_loop = shipped("flight-test")
    open_loop.set("controller.wriggle_phase", -math.pi / 2)   # left: the turn the step asks for
    open_loop.set("controller.wriggle_start_time", closed.value("controller.wriggle_start_time"))
    open_loop.set("controller.wriggle_stop_time", stop_time)
    rows_o = sw.run_to_csv(sweep_rows.sweep(open_loop, grids=grids, seeds=seeds, stop_time=stop_time, metrics=metrics),
                           out_dir / "heading_open_loop.csv", keys, engine=engine, dask=dask, workers=workers,
                           progress=progress)
    table = []
    for kind in sensing:
        for sd in stds:
            for tau in taus:
                def pick(rows):
                    return [r for r in rows if r["rigid_body.disturbance_torque_std"] == sd
                            and r["rigid_body.disturbance_time_constant"] == tau and r["status"] == "ok"]
                c, o = pick(rows_c[kind]), pick(rows_o)
                err = np.array([r["max_heading_error_deg"] for r in c])
                rms = np.array([r["rms_heading_error_deg"] for r in c])
                turn = np.array([r["net_yaw_change_deg"] for r in o])
                lost = np.array([r["max_position_error_mm"] > LOST_LIMIT for r in c])
                table.append({"sensing": kind, "std_Nm": sd, "tau_s": tau, "runs": len(c),
                              "hold_fraction": float(np.mean(err <= HOLD_LIMIT)) if len(c) else math.nan,
                              "lost_fraction": float(np.mean(lost)) if len(c) else math.nan,
                              "max_error_deg_median": float(np.median(err)) if len(c) else math.nan,
                              "rms_error_deg_mean": float(np.mean(rms)) if len(c) else math.nan,
                              "rms_error_deg_sd": float(np.std(rms)) if len(c) else math.nan,
                              "open_loop_turn_deg_mean": float(np.mean(turn)) if len(o) else math.nan,
                              "open_loop_turn_deg_sd": float(np.std(turn)) if len(o) else math.nan})
    rejected = {}
    for kind in sensing:
        for tau in taus:
            ok = [t["std_Nm"] for t in table if t["sensing"] == kind and t["tau_s"] == tau and t["hold_fraction"] >= 0.9]
            rejected[(kind, tau)] = max(ok) if ok else None
    calm = {kind: next(t for t in table if t["sensing"] == kind and t["std_Nm"] == min(stds)) for kind in sensing}
    latency = []
    if "realistic" in sensing:  # how much motion-capture delay the loop tolerates, undisturbed
        s = shipped("heading")
        for key, value in catalogue.preset("sensing", "realistic"):
            s.set(key, value)
        lgrids = [("sensors.mocap_latency", list(LATENCIES)), ("sensors.seed", list(range(1, LATENCY_SEEDS + 1)))]
        rows_l = sw.run_to_csv(sweep_rows.sweep(s, grids=lgrids, stop_time=stop_time, metrics=metrics), out_dir / "heading_latency.csv",
                               [k for k, _ in lgrids], engine=engine, dask=dask, workers=workers, progress=progress)
        for L in LATENCIES:
            c = [r for r in rows_l if r["sensors.mocap_latency"] == L and r["status"] == "ok"]
            err = np.array([r["max_heading_error_deg"] for r in c])
            latency.append({"latency_s": L, "runs": len(c),
                            "hold_fraction": float(np.mean(err <= HOLD_LIMIT)) if len(c) else math.nan,
                            "rms_error_deg_mean": float(np.mean([r["rms_heading_error_deg"] for r in c]))
                            if len(c) else math.nan,
                            "max_position_error_mm_mean": float(np.mean([r["max_position_error_mm"] for r in c]))
                            if len(c) else math.nan})
    if latency:
        with ResultFile(out_dir / "heading_latency_table.csv") as f:
            w = csv.DictWriter(f.f, fieldnames=list(latency[0]))
            w.writeheader()
            w.writerows(latency)
    with ResultFile(out_dir / "heading_table.csv") as f:
        w = csv.DictWriter(f.f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    _heading_plot(table, stds, taus, out_dir / "heading.png", seeds, list(sensing))
    return {"table": table, "largest_rejected": rejected, "seeds": seeds, "latency": latency,
            "calm_rms_error_deg": {k: v["rms_error_deg_mean"] for k, v in calm.items()}}


def _heading_plot(table, stds, taus, path, seeds, sensing):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(sensing)
    fig, axes = plt.subplots(1, n + 1, figsize=(6 * (n + 1), 4.8), constrained_layout=True, squeeze=False)
    for a, kind in zip(axes[0, :n], sensing):
        z = np.array([[next(t["hold_fraction"] for t in table if t["sensing"] == kind and t["std_Nm"] == sd
                            and t["tau_s"] == tau) for sd in stds] for tau in taus])
        im = a.imshow(z, origin="lower", aspect="auto", cmap="viridis", vmin=0, vmax=1)
        a.set_xticks(range(len(stds)), [f"{sd * 1e9:g}" for sd in stds])
        a.set_yticks(range(len(taus)), [f"{tau:g}" for tau in taus])
        for j in range(len(taus)):
            for i in range(len(stds)):
                a.text(i, j, f"{z[j, i]:.2f}", ha="center", va="center", color="w" if z[j, i] < 0.6 else "k",
                       fontsize=9)
        a.set_xlabel("disturbance torque standard deviation (nN m)")
        a.set_ylabel("correlation time (s)")
        fig.colorbar(im, ax=a, label=f"fraction holding within +-{HOLD_LIMIT:g} deg")
        a.set_title(f"Heading loop, {kind} sensing: +90 deg step, fraction holding from 3 s ({seeds} seeds)",
                    fontsize=9)
    b = axes[0, n]
    x = np.array(stds) * 1e9
    tau = taus[-1]
    rows = [t for t in table if t["tau_s"] == tau and t["sensing"] == sensing[0]]
    b.plot(x, [t["open_loop_turn_deg_sd"] for t in rows], "o-", color="tab:red",
           label="open-loop left turn (Fig. 10): spread of the heading at 5 s")
    for kind, style in zip(sensing, ("s-", "^--")):
        rows = [t for t in table if t["tau_s"] == tau and t["sensing"] == kind]
        b.plot(x, [t["rms_error_deg_mean"] for t in rows], style, color="k",
               label=f"heading loop, {kind} sensing: rms error from 3 s")
    b.axhline(HOLD_LIMIT, color="0.6", lw=0.8)
    b.set_xlabel("disturbance torque standard deviation (nN m)")
    b.set_ylabel("heading deviation caused by the disturbance (deg)")
    b.set_title(f"The same disturbances (correlation time {tau:g} s), with and without the loop", fontsize=9)
    b.grid(alpha=0.3)
    b.legend(fontsize=7, loc="upper left")
    save_figure(fig, path, dpi=110)

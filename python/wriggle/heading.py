"""Heading regulation by wriggle (beyond the paper: it shows open-loop turns only). The shipped
systems ``heading`` (stroke-averaged wings) and ``heading-quasi-steady`` run the controller in
heading mode: a PI loop from the heading error (yaw_setpoint minus yaw, taken the short way
round) to a yaw-rate command, which sets the wriggle's direction (pitch leading roll by -90 deg
turns left, +90 deg right) and its size (both setpoint amplitudes scaled by sqrt(|rate| /
heading_rate_max), since the mean yaw rate grows as their product); inside heading_band it
stops, keeping only what cancels a steady yaw torque (the integral). fmus/controller/README.md
documents the loop and its parameters.

Here: step responses from hover (``step_response``, ``wriggle heading --target DEG``), their
figures of merit (``metrics``), and missions from a file of headings (``read_schedule``,
``wriggle heading --schedule FILE``), which the master plays into ``controller.yaw_setpoint``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wriggle.errors import WriggleError
from wriggle.orchestrator.files import ResultFile
from .figures import save_figure
from wriggle.orchestrator.units import DEG_PER_RAD

from .flight import LOST

SETTLE_BAND = 5.0 / DEG_PER_RAD   # rad: settled once the heading stays within this of the target
RECORD = ["rigid_body.yaw", "rigid_body.roll", "rigid_body.pitch", "rigid_body.pos_x", "rigid_body.pos_y",
          "rigid_body.pos_z", "controller.yaw_setpoint", "controller.heading_error", "controller.yaw_rate_command",
          "rigid_body.q_w", "rigid_body.q_x", "rigid_body.q_y", "rigid_body.q_z", "controller.Phi", "controller.Phi_delta",
          "controller.Phi_m"]  # the last seven for wriggle animate



@dataclass
class Metrics:
    """A heading step's figures of merit (SI units: s, rad, m)."""
    step: float              # the commanded change, taken the short way (rad)
    rise_time: float         # s from the step until 90 % of it (10 % to 90 %: also reported)
    rise_10_90: float        # s from 10 % to 90 % of the step
    settling_time: float     # s from the step until the heading stays within SETTLE_BAND (nan: never)
    overshoot: float         # rad beyond the target, in the step's direction (>= 0)
    steady_error: float      # rad: mean of target - yaw over the last 0.5 s
    position_excursion: float  # m: largest horizontal distance from the hover point after the step
    height_excursion: float = math.nan  # m: largest |z - z0| after the step (a lost altitude shows here)
    lost: bool = False       # the body left the hover point by more than flight.LOST: no step figures

    def row(self):
        """The figures of merit as a CSV row, in the units its column names say."""
        return {"lost": float(self.lost),
                "step_deg": self.step * DEG_PER_RAD, "rise_time_s": self.rise_time, "rise_10_90_s": self.rise_10_90,
                "settling_time_s": self.settling_time, "overshoot_deg": self.overshoot * DEG_PER_RAD,
                "steady_error_deg": self.steady_error * DEG_PER_RAD, "position_excursion_mm": self.position_excursion * 1e3,
                "height_excursion_mm": self.height_excursion * 1e3}


def metrics(t, yaw, target, t_step, pos_x=None, pos_y=None, x0=0.0, y0=0.0, tail=0.5, pos_z=None, z0=0.0):
    """Figures of merit of a heading step at t_step to the (absolute) target heading, from the
    unwrapped yaw: the step is taken the short way, target - yaw(t_step) wrapped to [-pi, pi],
    unless the yaw ended nearer the same heading the other way round (a step near half a turn:
    the way the yaw went). A run whose body left the hover point by more than
    flight.LOST, horizontally or in height, is lost: its rise, settling, overshoot and error
    are nan, whatever its yaw did."""

    t, yaw = np.asarray(t), np.asarray(yaw)
    k0 = int(np.searchsorted(t, t_step - 1e-12))
    start = yaw[k0]
    step = math.remainder(target - start, 2 * math.pi)
    if abs(abs(step) - math.pi) < 1e-9:  # half a turn: either way is the short way; the one taken
        step = math.copysign(math.pi, yaw[-1] - start)
    other = step - math.copysign(2 * math.pi, step)  # the same heading the other way round
    if abs(yaw[-1] - (start + other)) < abs(yaw[-1] - (start + step)):
        step = other  # the loop went the long way (a step near half a turn): measured as it went
    goal = start + step
    after = slice(k0, None)
    tt, yy = t[after], yaw[after]
    sgn = 1.0 if step >= 0 else -1.0
    progress = (yy - start) * sgn / abs(step) if step != 0 else np.ones_like(yy)

    def first(level):
        idx = np.nonzero(progress >= level)[0]
        return tt[idx[0]] if len(idx) else math.nan

    t10, t90 = first(0.1), first(0.9)
    outside = np.nonzero(np.abs(yy - goal) > SETTLE_BAND)[0]
    if len(outside) == 0:
        settling = 0.0
    elif outside[-1] == len(yy) - 1:
        settling = math.nan  # still outside at the end
    else:
        settling = tt[outside[-1] + 1] - t_step
    overshoot = max(0.0, float(np.max((yy - goal) * sgn)))
    last = t >= t[-1] - tail
    steady = float(np.mean(goal - yaw[last]))
    excursion = math.nan  # not recorded
    if pos_x is not None:
        px, py = np.asarray(pos_x)[after], np.asarray(pos_y)[after]
        excursion = float(np.max(np.hypot(px - x0, py - y0)))
    height = math.nan if pos_z is None else float(np.max(np.abs(np.asarray(pos_z)[after] - z0)))
    if excursion > LOST or height > LOST:
        nan = math.nan
        return Metrics(step, nan, nan, nan, nan, nan, excursion, height, lost=True)
    return Metrics(step, t90 - t_step, t90 - t10, settling, overshoot, steady, excursion, height)


def system(aero=None, settings=(), configuration="flight-test"):
    """The catalogue's heading system of a configuration (flight-test or robot) and wing model
    (None: the configuration's shipped one), with settings applied."""
    from . import catalogue
    from .systems import shipped

    s = shipped(catalogue.select("heading", configuration, aero).name)
    for key, value in settings:
        s.set(key, value)
    return s


def step_response(target, aero=None, stop_time=None, settings=(), csv_path=None, schedule=None,
                  progress=False, configuration="flight-test"):
    """One run of the heading system: a step to ``target`` (rad) at the wriggle's start (after
    the hover), or a ``schedule`` [(t, heading)] played into yaw_setpoint. (RunResult, system)."""
    from .analysis import run

    s = system(aero, settings, configuration)
    inputs = None
    if schedule is not None:
        inputs = {"controller.yaw_setpoint": schedule}
    else:
        s.set("controller.yaw_setpoint", target)
    r = run(s, csv=csv_path, variables=RECORD, output_interval=1e-3, progress=progress,
            stop_time=stop_time, inputs=inputs)
    return r, s


def read_schedule(path):
    """A mission file: CSV time,heading_deg (or time,yaw_setpoint in rad), read as any signal
    the master plays (wriggle.orchestrator.files.read_signal). Returns [(t, heading in rad)]."""
    from wriggle.orchestrator.files import read_signal

    return read_signal(path)


def schedule_metrics(r, schedule, s):
    """Per scheduled heading change: its Metrics, from its time to the next change (or the end)."""
    t = r.time
    out = []
    x0, y0, z0 = (s.value(f"rigid_body.pos0_{a}") for a in "xyz")
    start = s.value("controller.wriggle_start_time")
    for k, (tk, target) in enumerate(schedule):
        t_on = max(tk, start)
        t_off = schedule[k + 1][0] if k + 1 < len(schedule) else t[-1] + 1.0
        m = (t >= t_on - 1e-12) & (t < t_off - 1e-12)
        if m.sum() < 2:
            continue
        z = r["rigid_body.pos_z"][m] if "rigid_body.pos_z" in r.columns else None  # else: nan, not recorded
        out.append((tk, target, metrics(t[m], r["rigid_body.yaw"][m], target, t[m][0], r["rigid_body.pos_x"][m],
                                        r["rigid_body.pos_y"][m], x0, y0, pos_z=z, z0=z0)))
    return out


def experiment(out_dir, targets=(90.0,), schedule=None, aero=None, settings=(), stop_time=None,
               animate=False, configuration="flight-test"):
    """``wriggle heading``: step responses from hover to each of ``targets`` (deg), or the mission
    in the file ``schedule``; their time series, heading_summary.csv (the figures of merit, one
    row per step or scheduled change), the figure, and with ``animate`` the first run as
    heading.gif, all in out_dir. Returns (system, [(label, RunResult, t_step)], rows, files)."""
    import csv

    from . import figures

    from wriggle.orchestrator.files import check_output

    out = Path(out_dir)
    step_files = [out / f"heading_{t:+g}deg.csv".replace("+", "p").replace("-", "m") for t in targets]
    outputs = ([out / "heading_schedule.csv", out / "heading_schedule.png"] if schedule else
               step_files + [out / "heading_steps.png"]) + [out / "heading_summary.csv"]
    for path in outputs + ([out / "heading.gif"] if animate else []):  # before anything runs
        check_output(path, [schedule] if schedule else [], option="--out")
    out.mkdir(parents=True, exist_ok=True)
    s = system(aero, settings, configuration)
    t_step = s.value("controller.wriggle_start_time")
    runs, rows = [], []
    if schedule:
        try:
            mission = read_schedule(schedule)
        except ValueError as exc:
            raise WriggleError(f"--schedule: {exc}") from None
        stop = stop_time or max(mission[-1][0] + 3.0, 4.0)
        r, s = step_response(None, aero, stop, settings, out / "heading_schedule.csv", schedule=mission,
                             configuration=configuration)
        if not r.completed:
            raise WriggleError(f"the run stopped: {r.error}")
        runs.append((f"schedule {Path(schedule).name}", r, None))
        for tk, target, m in schedule_metrics(r, mission, s):
            rows.append({"time_s": tk, "target_deg": target * DEG_PER_RAD, **m.row()})
    else:
        for target in targets:
            stop = stop_time or 5.0
            path = step_files[targets.index(target)]
            r, s = step_response(target / DEG_PER_RAD, aero, stop, settings, path, configuration=configuration)
            if not r.completed:
                raise WriggleError(f"the step to {target:g} deg stopped: {r.error}")
            m = metrics(r.time, r["rigid_body.yaw"], target / DEG_PER_RAD, t_step, r["rigid_body.pos_x"],
                        r["rigid_body.pos_y"], s.value("rigid_body.pos0_x"), s.value("rigid_body.pos0_y"),
                        pos_z=r["rigid_body.pos_z"], z0=s.value("rigid_body.pos0_z"))
            away = max(m.position_excursion, m.height_excursion)
            runs.append((f"step to {target:+g} deg: lost control ({away:.2f} m from the hover point)" if m.lost else
                         f"step to {target:+g} deg: settles in {m.settling_time:.2f} s, overshoot "
                         f"{m.overshoot * DEG_PER_RAD:.1f} deg", r, t_step))
            rows.append({"time_s": t_step, "target_deg": target, **m.row()})
    with ResultFile(out / "heading_summary.csv") as f:
        w = csv.DictWriter(f.f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    wrote = []
    if animate:
        label, r, _ = runs[0]
        wrote.append(figures.animate(r, out / "heading.gif", title=f"{s.name}: {label}"))
    name = "heading_schedule.png" if schedule else "heading_steps.png"
    from .flight import aero_of

    plot(runs, out / name, f"Heading regulation by wriggle: the {s.name} system ({aero_of(s)} wings),\n"
                           f"heading loop from {t_step:g} s, full wriggle "
                           f"{s.value('controller.heading_rate_max') * DEG_PER_RAD:.0f} deg/s", t_on=t_step)
    wrote += [out / name, out / "heading_summary.csv"]
    return s, runs, rows, wrote


def plot(results, path, title, t_on=0.0):
    """results: [(label, RunResult, t_step or None)]: yaw and setpoint above, roll and pitch below;
    t_on: when the heading loop starts (for a schedule)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(results), figsize=(max(8.0, 5.2 * len(results) + 1), 6.2), sharex=True, squeeze=False,
                             constrained_layout=True)
    for col, (label, r, t_step) in enumerate(results):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(r.time, r["rigid_body.yaw"] * DEG_PER_RAD, "k", label="yaw")
        # the setpoint: yaw_setpoint unwrapped in time (each change is taken the short way, as
        # the loop takes it), shown from the loop's start
        sp = np.unwrap(r["controller.yaw_setpoint"]) * DEG_PER_RAD
        on = r.time >= (t_on if t_step is None else t_step)
        sp = np.where(on, sp, np.nan)
        top.plot(r.time, sp, "--", color="tab:blue", label="setpoint")
        top.fill_between(r.time, sp - SETTLE_BAND * DEG_PER_RAD, sp + SETTLE_BAND * DEG_PER_RAD, color="tab:blue", alpha=0.12,
                         label="+-5 deg")
        if t_step is not None:
            top.axvline(t_step, color="0.6", lw=0.8)
        top.set_ylabel("heading (deg)")
        top.set_title(label, fontsize=9)
        top.grid(alpha=0.3)
        top.legend(fontsize=7, loc="best")
        bottom.plot(r.time, r["rigid_body.roll"] * DEG_PER_RAD, color="tab:red", lw=0.7, label="roll")
        bottom.plot(r.time, r["rigid_body.pitch"] * DEG_PER_RAD, color="tab:green", lw=0.7, label="pitch")
        bottom.set_ylabel("attitude (deg)")
        bottom.set_xlabel("time (s)")
        bottom.grid(alpha=0.3)
        bottom.legend(fontsize=7, loc="upper right")
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path, dpi=110)

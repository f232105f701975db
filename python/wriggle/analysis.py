"""The wriggle summary: one analysis for every command, computed one way whichever door the
run came through (``wriggle run``, ``flight``, ``kinematic``, ``study``, ``sweep``,
``reproduce``, the Python API), from every communication point (not from the rows a user
chose to write), streaming so that memory does not grow with the run. It watches a run as an
observer of the engine's master (``WriggleSummary``); ``run()`` is the engine's run with it.

The window. Wriggling runs from ``controller.wriggle_start_time`` to ``wriggle_stop_time`` (or
the stop time). The analysis window ends there and starts after a settling time, min(1 s, a
quarter of the wriggle), trimmed to whole wriggle cycles, so that oscillations at F average
out exactly. A system without a wriggle generator (a controller of one's own, the wings alone) has no
summary: what it is measured by are the metrics its run is given (wriggle.orchestrator.metrics).

What is reported (SI units, angles in rad):

- ``mean_yaw_rate``: the slope of yaw over the window, reported only when yaw grows linearly
  there. Yaw is averaged over each wriggle cycle first (so the ripple at F and its harmonics
  cancel instead of biasing a least-squares slope) and a quadratic is fitted to the cycle
  means; if the yaw rate changes across the window by more than 10 % of its mean (plus
  1e-3 rad/s), the body is spinning up, and the summary says so (``yaw_accelerating``) and
  gives ``yaw_rate_start`` and ``yaw_rate_end`` instead.
- ``roll_amplitude``, ``pitch_amplitude`` at the wriggle frequency, and ``phase``: how far
  pitch leads roll (rad; > 0 turns right).
- ``predicted_yaw_rate``: eq. (4) integrated with the achieved oscillations prescribed,
  roll = A1 sin(w t), pitch = A2 sin(w t + phase), omega_3 = 0 (``kinematic_yaw_rate``); and
  ``second_order_yaw_rate``, -(1/2) A1 A2 w sin(phase), its small-amplitude limit.
- ``max_position_error``: the largest distance of the CM from where it started, whole run.

A summary is only of what the run covered: a run that ended before its stop time (a failure,
an interrupt, ``result()`` called early) has no window statistics; its summary holds
``incomplete`` (why) and ``covered`` (the first and last times seen), and the largest distance
from the start over that span where every position was finite.
- In heading mode (``controller.mode`` = 4) the yaw follows ``yaw_setpoint`` instead of
  turning steadily, so no yaw rate is reported; ``heading_error_mean`` and
  ``heading_error_max`` (rad) are the mean and the largest magnitude of the controller's
  ``heading_error`` over the run's last 0.5 s.
"""
from __future__ import annotations

import math

import numpy as np

from wriggle.orchestrator import master as _master
from wriggle.orchestrator.observers import Observer
from wriggle.orchestrator.units import DEG_PER_RAD

SUMMARY_VARIABLES = ("rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_x",
                     "rigid_body.pos_y", "rigid_body.pos_z")
HEADING_MODE = "heading"  # controller.mode: the heading loop sets the wriggle (wriggle_frequency, yaw_setpoint)
HEADING_TAIL = 0.5      # s: the heading error is judged over the run's last this
LINEARITY = 0.10        # relative change of the yaw rate across the window still called "linear"
LINEARITY_FLOOR = 1e-3  # rad/s: below this, changes of the rate are noise


def second_order_yaw_rate(A1, A2, F, phase):
    """Cycle-averaged yaw rate (rad/s) to second order in the attitude amplitudes (rad)."""
    return -0.5 * A1 * A2 * (2.0 * math.pi * F) * math.sin(phase)


def kinematic_yaw_rate(A1, A2, F, phase, samples=4096):
    """The kinematic model's cycle-averaged yaw rate (rad/s) for prescribed Euler angles
    roll = A1 sin(w t), pitch = A2 sin(w t + phase) and no body yaw rate (omega_3 = 0).
    Eq. (4) then gives omega_2 = pitch' / cos(roll) and yaw' = sin(roll) omega_2 / cos(pitch)
    = tan(roll) pitch' / cos(pitch), averaged here over one cycle (the integrand is a smooth
    periodic function, so the trapezoidal rule on ``samples`` points is exact to rounding)."""
    w = 2.0 * math.pi * F
    wt = np.arange(samples) * (2.0 * math.pi / samples)
    roll = A1 * np.sin(wt)
    pitch = A2 * np.sin(wt + phase)
    dpitch = A2 * w * np.cos(wt + phase)
    return float(np.mean(np.tan(roll) * dpitch / np.cos(pitch)))


def _has(system, key):
    """Whether the system has the variable <instance>.<variable>."""
    inst, _, var = key.partition(".")
    return inst in system.components and var in system.components[inst].variables


def _parameter(system, key, default=None):
    """System.value as a float, or default where the system has no such variable."""
    return float(system.value(key)) if _has(system, key) else default


def controller_mode(system):
    """The name of the controller's mode (torque, flapping, flight, heading, drive), or None
    where the system has no controller with a mode."""
    if not _has(system, "controller.mode"):
        return None
    value = system.value("controller.mode")
    if isinstance(value, str):
        return value
    choices = getattr(system.components["controller"], "choices", None) or {}
    names = {v: k for k, v in (choices.get("mode") or {}).items()}
    return names.get(int(value), int(value))


def summary_variables(system):
    """The columns the summary reads from this system, among those it has: the body's attitude
    and position, and in heading mode the controller's heading error (recorded every step, so
    only where it is used)."""
    keys = list(SUMMARY_VARIABLES)
    if controller_mode(system) == HEADING_MODE:
        keys.append("controller.heading_error")
    return [k for k in keys if _has(system, k)]


def wriggle_window(system, stop_time, start_time=None):
    """(start, stop) of the wriggle within the run [start_time (the system's unless given),
    stop_time], or None if the system has no wriggle generator (no controller)."""
    start = _parameter(system, "controller.wriggle_start_time")
    if start is None:
        return None
    stop = _parameter(system, "controller.wriggle_stop_time", math.inf)
    return max(start, system.start_time if start_time is None else start_time), min(stop, stop_time)


def wriggle_effect(system, stop_time):
    """What a cross-check must see of this system (crosscheck.Effect): the wriggle, from its
    start to its end within the run, moving the body's roll, pitch and yaw; None without a
    wriggle generator."""
    from wriggle.orchestrator.crosscheck import Effect

    window = wriggle_window(system, stop_time)
    return None if window is None else Effect("the wriggle", window[0], window[1], ("roll", "pitch", "yaw"))


def analysis_window(system, stop_time, start_time=None):
    """(t0, t1, F): the summary's window within the run [start_time (the system's unless
    given), stop_time] and the wriggle frequency (0 without a controller)."""
    run_start = system.start_time if start_time is None else start_time
    start = _parameter(system, "controller.wriggle_start_time")
    if start is None:
        return run_start, stop_time, 0.0
    F = _parameter(system, "controller.wriggle_frequency", 0.0)
    if controller_mode(system) == "flapping":  # flapping: the wriggle is the wingbeat's own
        F = _parameter(system, "controller.flapping_frequency", 0.0)
    start = max(start, run_start)
    end = min(_parameter(system, "controller.wriggle_stop_time", math.inf), stop_time)
    t0 = start + min(1.0, 0.25 * max(0.0, end - start))
    if F > 0 and end > t0:
        cycles = math.floor((end - t0) * F + 1e-9)
        if cycles >= 1:
            t0 = end - cycles / F
    return t0, end, F


class Summary:
    """Streaming statistics of a run; add(block) with rows [time, columns...], then result()."""

    def __init__(self, system, columns, stop_time, step, start_time=None):
        self.col = {c: j + 1 for j, c in enumerate(columns)}
        self.t0, self.t1, self.F = analysis_window(system, stop_time, start_time)
        self.tol = 1e-9 * max(1.0, abs(stop_time)) + 1e-3 * step  # a point on the window's edge is in it
        self.mid = 0.5 * (self.t0 + self.t1)
        self.cycles = {}  # cycle index -> [points, sum t, sum yaw] (F > 0: one bin per wriggle cycle)
        self.S = np.zeros(8)  # F = 0: n, sum tau, tau^2, tau^3, tau^4, y, tau y, tau^2 y  (tau = t - mid)
        self.H = {"roll": 0j, "pitch": 0j}
        self.nH = 0
        self.pos0, self.drift = None, 0.0
        self.covered = None  # (first, last) time seen
        self.heading = controller_mode(system) == HEADING_MODE
        self.tail = stop_time - HEADING_TAIL
        self.he = [0, 0.0, 0.0]  # heading mode, over the tail: points, sum of the error, largest |error|

    def add(self, block):
        """Takes a block of rows (time, then the recorded columns) into the running sums."""
        t = block[:, 0]
        if len(t):
            self.covered = (self.covered[0] if self.covered else float(t[0]), float(t[-1]))
        k = (t >= self.t0 - self.tol) & (t <= self.t1 + self.tol)
        if "rigid_body.yaw" in self.col and k.any():
            y = block[k, self.col["rigid_body.yaw"]]
            if self.F > 0:
                # half-open cycles [t0 + j/F, t0 + (j+1)/F); the point at t1 closes the last one
                j = np.minimum(np.floor((t[k] - self.t0) * self.F + 1e-6).astype(int),
                               int(round((self.t1 - self.t0) * self.F)) - 1)
                for c in np.unique(j):
                    m = j == c
                    acc = self.cycles.setdefault(int(c), [0, 0.0, 0.0])
                    acc[0] += int(m.sum())
                    acc[1] += float(t[k][m].sum())
                    acc[2] += float(y[m].sum())
            else:
                tau = t[k] - self.mid
                tau2 = tau * tau
                self.S += [len(tau), tau.sum(), tau2.sum(), (tau2 * tau).sum(), (tau2 * tau2).sum(), y.sum(),
                           (tau * y).sum(), (tau2 * y).sum()]
            if self.F > 0:  # over whole cycles, half-open: the closing point would leak
                kh = k & (t < self.t1 - self.tol)
                e = np.exp(-2j * math.pi * self.F * t[kh])
                for name in self.H:
                    if f"rigid_body.{name}" in self.col:
                        self.H[name] += np.sum(block[kh, self.col[f"rigid_body.{name}"]] * e)
                self.nH += int(kh.sum())
        if self.heading and "controller.heading_error" in self.col:
            e = block[t >= self.tail - self.tol, self.col["controller.heading_error"]]
            if len(e):
                self.he = [self.he[0] + len(e), self.he[1] + float(e.sum()), max(self.he[2], float(np.abs(e).max()))]
        pos = [self.col.get(f"rigid_body.pos_{a}") for a in "xyz"]
        if all(pos):
            P = block[:, pos]
            if self.pos0 is None:
                self.pos0 = P[0].copy()
            self.drift = max(self.drift, float(np.max(np.linalg.norm(P - self.pos0, axis=1))))

    def result(self, incomplete=None):
        """The summary as a dict (SI units): the mean yaw rate over whole wriggle cycles,
        the roll and pitch amplitudes and phase, the second-order prediction, the position error.
        ``incomplete``: why the run ended before its stop time, if it did; then only what the
        run covered is reported (see the module's docstring)."""
        out = {"window": (self.t0, self.t1)}
        if incomplete is not None:
            out.update(incomplete=incomplete, covered=self.covered)
            if self.pos0 is not None and math.isfinite(self.drift):
                out["max_position_error"] = self.drift
            return out
        if self.cycles:  # the cycle means, as points of the fit
            pts = np.array([[a[1] / a[0], a[2] / a[0]] for _, a in sorted(self.cycles.items())])  # none empty
            tau, y = pts[:, 0] - self.mid, pts[:, 1]
            tau2 = tau * tau
            self.S = np.array([len(tau), tau.sum(), tau2.sum(), (tau2 * tau).sum(), (tau2 * tau2).sum(), y.sum(),
                               (tau * y).sum(), (tau2 * y).sum()])
        n, s1, s2, s3, s4, sy, s1y, s2y = self.S
        if self.heading and self.he[0]:
            out.update(heading_error_mean=self.he[1] / self.he[0], heading_error_max=self.he[2])
        fit = None
        if n >= 3 and not self.heading:  # in heading mode yaw follows the setpoint: no rate of turn
            try:
                fit = np.linalg.solve(np.array([[n, s1, s2], [s1, s2, s3], [s2, s3, s4]]), np.array([sy, s1y, s2y]))
            except np.linalg.LinAlgError:  # every point at one time (arrays given to summarize()): no rate
                pass
        if fit is not None:
            _, rate, c = fit
            T = self.t1 - self.t0
            change = abs(2.0 * c * T)  # yaw rate at the window's end minus at its start
            if change <= LINEARITY * abs(rate) + LINEARITY_FLOOR:
                out["mean_yaw_rate"] = float(rate)
                out["yaw_accelerating"] = False
            else:
                out["yaw_accelerating"] = True
                out["yaw_rate_start"] = float(rate - c * T)
                out["yaw_rate_end"] = float(rate + c * T)
        if self.nH:  # (counted only when F > 0)
            R = 2.0 * self.H["roll"] / self.nH
            P = 2.0 * self.H["pitch"] / self.nH
            A1, A2 = abs(R), abs(P)
            phase = float(np.angle(P / R)) if A1 > 0 and A2 > 0 else 0.0
            out.update(wriggle_frequency=self.F, roll_amplitude=A1, pitch_amplitude=A2, phase=phase,
                       predicted_yaw_rate=kinematic_yaw_rate(A1, A2, self.F, phase),
                       second_order_yaw_rate=second_order_yaw_rate(A1, A2, self.F, phase))
        if self.pos0 is not None:
            out["max_position_error"] = self.drift
        return out


def summarize(system, time, series, stop_time=None, step=None):
    """The same summary for arrays already in memory ({"rigid_body.yaw": array, ...} at every
    communication point), e.g. an independent reference integration."""
    cols = list(series)
    stop_time = float(time[-1]) if stop_time is None else stop_time
    step = step or system.step
    s = Summary(system, cols, stop_time, step, float(time[0]) if len(time) else None)
    s.add(np.column_stack([np.asarray(time)] + [np.asarray(series[c]) for c in cols]))
    return s.result()


def describe(summary, deg=DEG_PER_RAD):
    """Lines for a person, angles in degrees, each with its window."""
    s = summary
    lines = []
    t0, t1 = s.get("window", (math.nan, math.nan))
    if "incomplete" in s:
        a, b = s["covered"] or (math.nan, math.nan)
        lines.append(f"no summary of t = {t0:g} .. {t1:g} s: the run {s['incomplete']}")
        if "max_position_error" in s:
            lines.append(f"largest distance from the start: {s['max_position_error'] * 1e3:.3f} mm "
                         f"(over t = {a:g} .. {b:g} s, what the run covered)")
        return lines
    if "mean_yaw_rate" in s:
        lines.append(f"mean yaw rate {s['mean_yaw_rate'] * deg:+.3f} deg/s over t = {t0:g} .. {t1:g} s "
                     f"(yaw grows linearly there)")
    elif s.get("yaw_accelerating"):
        a, b = s["yaw_rate_start"], s["yaw_rate_end"]
        how = ("reversing" if a * b < 0 else "spinning up" if abs(b) > abs(a) else "slowing down")
        lines.append(f"yaw rate changing over t = {t0:g} .. {t1:g} s, no mean rate: from {a * deg:+.3g} to "
                     f"{b * deg:+.3g} deg/s ({how})")
    if "heading_error_mean" in s:
        lines.append(f"heading mode: heading error over the last {HEADING_TAIL:g} s: mean "
                     f"{s['heading_error_mean'] * deg:+.2f} deg, largest {s['heading_error_max'] * deg:.2f} deg")
    if "roll_amplitude" in s:
        lines.append(f"roll / pitch amplitude at {s['wriggle_frequency']:g} Hz: {s['roll_amplitude'] * deg:.3f} / "
                     f"{s['pitch_amplitude'] * deg:.3f} deg, pitch leading roll by {s['phase'] * deg:+.1f} deg")
        lines.append(f"kinematic prediction for them: {s['predicted_yaw_rate'] * deg:+.3f} deg/s "
                     f"(second order: {s['second_order_yaw_rate'] * deg:+.3f})")
    if "max_position_error" in s:
        lines.append(f"largest distance from the start: {s['max_position_error'] * 1e3:.3f} mm (whole run)")
    return lines


class WriggleSummary(Observer):
    """The summary as an observer of a run: it reads summary_variables() at every point and
    puts the summary into ``result.summary`` when the run ends."""

    def __init__(self):
        self.stats = None

    def variables(self, master):
        return summary_variables(master.system)

    def start(self, master):
        self.stats = Summary(master.system, summary_variables(master.system), master.stop_time, master.step,
                             master.start_time)

    def observe(self, time, values):
        self.stats.add(np.column_stack([time, values]))

    def finish(self, result):
        result.summary = self.stats.result(None if result.completed else f"ended early: {result.error}")


def yaw_rate(summary):
    """The summary's mean yaw rate, or (when yaw accelerates) the rate at the window's end."""
    if "mean_yaw_rate" in summary:
        return summary["mean_yaw_rate"]
    return summary.get("yaw_rate_end", math.nan)


def has_wriggle(system):
    """Whether the system wriggles: it has a wriggle generator (a controller with
    ``wriggle_start_time``). A system that does not (a controller of one's own, the wings alone)
    has no wriggle summary."""
    return _has(system, "controller.wriggle_start_time")


def run(system, csv=None, keep=True, progress=None, summary=True, observers=(), **kw):
    """The engine's run (wriggle.orchestrator.run, keyword arguments as its Master's, ``metrics``
    among them) with the wriggle summary in ``result.summary`` where the system wriggles (unless
    ``summary`` is False)."""
    wriggles = summary and has_wriggle(system)
    return _master.run(system, csv=csv, keep=keep, progress=progress,
                       observers=([WriggleSummary()] if wriggles else []) + list(observers), **kw)

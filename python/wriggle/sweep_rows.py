"""What a sweep of this project's systems reports per run: the wriggle summary in the units a
reader expects (deg, deg/s, mm), the net turn, and in heading mode the heading error once a
step has settled; and the seed axis of a Monte Carlo, RigidBody's disturbance seed. The
sweep itself (grids, seeds, the pool, Dask, the CSV) is the engine's (wriggle.orchestrator.sweep).
"""
from __future__ import annotations

import math

import numpy as np

from . import derivations  # noqa: F401 (registers the rules the shipped systems' SSPs name, for the workers)
from wriggle.orchestrator import sweep as sw
from wriggle.orchestrator.shipping import pack
from wriggle.orchestrator.units import DEG_PER_RAD

SEED_PARAMETER = "rigid_body.disturbance_seed"
SUMMARY = ("mean_yaw_rate_deg_s", "yaw_rate_start_deg_s", "yaw_rate_end_deg_s", "roll_amplitude_deg",
           "pitch_amplitude_deg", "phase_deg", "predicted_yaw_rate_deg_s", "max_position_error_mm",
           "net_yaw_change_deg", "max_heading_error_deg", "rms_heading_error_deg")
# Heading mode (controller.mode = heading): the heading error is judged from this long after the
# heading loop starts (controller.wriggle_start_time), once a step has settled.
HOLD_AFTER = 2.5  # s


class SummaryRow:
    """A sweep's task: one run of the system, measured by the wriggle summary (where the system
    wriggles: SUMMARY's names) and by ``metrics`` (wriggle.orchestrator.metrics, parsed), under
    their names. Picklable, so that the pool's and Dask's workers run it."""

    def __init__(self, hold_after=HOLD_AFTER, metrics=(), wriggle=True):
        self.hold_after = hold_after
        self.metrics = tuple(metrics)
        self.wriggle = wriggle
        self.columns = (SUMMARY if wriggle else ()) + tuple(m.name for m in self.metrics)

    def __call__(self, system, stop_time, step):
        from wriggle.orchestrator.measured import Measured
        from wriggle.orchestrator.metrics import FunctionMetric

        from .analysis import run, summary_variables, wriggle_window

        functions = any(isinstance(m, FunctionMetric) for m in self.metrics)
        if not self.wriggle:
            return Measured(self.metrics)(system, stop_time, step)
        variables = summary_variables(system)  # the body's attitude and position, the heading error
        heading = "controller.heading_error" in variables
        r = run(system, stop_time=stop_time, step=step, variables=None if functions else variables,
                output_interval=None if functions else 1e-3, keep="rigid_body.yaw" in variables, progress=False,
                metrics=self.metrics)
        if not r.completed:
            raise sw.RunFailed(r.error)
        # the wriggle's start; the run's where the system has no controller (a body alone)
        window = wriggle_window(system, stop_time if stop_time is not None else system.stop_time)
        start = window[0] if window is not None else system.start_time
        s = r.summary  # wriggle.analysis: the same numbers as wriggle run
        row = {}
        for key, name, scale in (("mean_yaw_rate", "mean_yaw_rate_deg_s", DEG_PER_RAD),
                                 ("yaw_rate_start", "yaw_rate_start_deg_s", DEG_PER_RAD),
                                 ("yaw_rate_end", "yaw_rate_end_deg_s", DEG_PER_RAD),
                                 ("roll_amplitude", "roll_amplitude_deg", DEG_PER_RAD),
                                 ("pitch_amplitude", "pitch_amplitude_deg", DEG_PER_RAD),
                                 ("phase", "phase_deg", DEG_PER_RAD),
                                 ("predicted_yaw_rate", "predicted_yaw_rate_deg_s", DEG_PER_RAD),
                                 ("max_position_error", "max_position_error_mm", 1e3)):
            row[name] = float(s.get(key, math.nan)) * scale
        if "rigid_body.yaw" in variables:  # (kept in memory for this; a completed run has rows)
            yaw = r["rigid_body.yaw"]
            k0 = int(np.searchsorted(r.time, start - 1e-12))
            row["net_yaw_change_deg"] = float(yaw[-1] - yaw[min(k0, len(yaw) - 1)]) * DEG_PER_RAD
            if heading:
                held = r.time >= start + self.hold_after - 1e-12
                e = r["controller.heading_error"][held]
                if len(e):
                    row["max_heading_error_deg"] = float(np.max(np.abs(e))) * DEG_PER_RAD
                    row["rms_heading_error_deg"] = float(np.sqrt(np.mean(e * e))) * DEG_PER_RAD
        row.update(r.metrics)
        return row


def system_bytes(system):
    """The system as a sweep ships it to its workers (wriggle.orchestrator.shipping): a zipped
    SSP with its FMUs, and its Python components' sources."""
    return pack(system)


def sweep(system, grids=(), seeds=0, stop_time=None, step=None, hold_after=HOLD_AFTER, explicit=None, metrics=(),
          seed_key=SEED_PARAMETER):
    """A Sweep of ``system`` reporting the summary row (where the system wriggles), the
    system's own metrics and ``metrics`` (texts or parsed), with ``seeds`` seeds of ``seed_key`` (the disturbance's)."""
    from wriggle.orchestrator.metrics import parse_all

    from .analysis import has_wriggle

    task = SummaryRow(hold_after, parse_all(list(system.metrics) + list(metrics), system), wriggle=has_wriggle(system))
    return sw.Sweep(system_bytes(system), task, grids=list(grids), seeds=seeds,
                    seed_key=seed_key, stop_time=stop_time, step=step, explicit=explicit)

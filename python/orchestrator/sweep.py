"""Parameter sweeps and Monte Carlo: the Cartesian product of parameter grids (and random
seeds), each point a full co-simulation through the master, summarised per run into one CSV.

Engines: ``serial``; ``pool`` (default), a local process pool over all cores; ``dask``, a Dask
distributed cluster (``dask="tcp://host:8786"``, or ``dask="local"`` for a LocalCluster). The
system travels to the workers as one zipped SSP with its FMUs inside (bytes), so no worker
needs the project's files or a shared file system; every engine runs the same function on the
same bytes, so the per-run numbers are identical whichever ran them.
"""
from __future__ import annotations

import csv
import hashlib
import itertools
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .system import SystemError

DEG = 180.0 / math.pi
SEED_PARAMETER = "rigid_body.disturbance_seed"
SUMMARY = ("mean_yaw_rate_deg_s", "yaw_rate_start_deg_s", "yaw_rate_end_deg_s", "roll_amplitude_deg",
           "pitch_amplitude_deg", "phase_deg", "predicted_yaw_rate_deg_s", "max_position_error_mm")


def parse_grid(text):
    """'inst.var=1,2,3' or 'inst.var=start:stop:count' (count points, both ends included)."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or "." not in key or not spec:
        raise SystemError(f"--grid {text!r}: expected <instance>.<variable>=v1,v2,... or =start:stop:count")
    try:
        if ":" in spec:
            a, b, n = spec.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            values = list(np.linspace(float(a), float(b), n)) if n > 1 else [float(a)]
        else:
            values = [float(v) for v in spec.split(",") if v.strip()]
    except ValueError:
        raise SystemError(f"--grid {text!r}: values must be numbers, or start:stop:count with a whole count") from None
    if not values:
        raise SystemError(f"--grid {text!r}: no values")
    return key, [float(v) for v in values]


@dataclass
class Sweep:
    system_bytes: bytes                      # the system as a zipped SSP with its FMUs
    grids: list = field(default_factory=list)  # [(key, [values])]
    seeds: int = 0                           # 0: no seed axis; N: seeds 1..N
    fixed: dict = field(default_factory=dict)  # {key: value} applied to every run
    stop_time: float = None
    step: float = None
    explicit: list = None                    # points given directly ([{key: value}]), instead of grids

    def points(self):
        if self.explicit is not None:
            return [dict(p) for p in self.explicit]
        axes = [values for _, values in self.grids]
        keys = [k for k, _ in self.grids]
        seeds = range(1, self.seeds + 1) if self.seeds else [None]
        out = []
        for combo in itertools.product(*axes) if axes else [()]:
            for seed in seeds:
                p = dict(zip(keys, combo))
                if seed is not None:
                    p[SEED_PARAMETER] = seed
                out.append(p)
        return out


# ---------------------------------------------------------------- one run (on any worker)

_CACHE = {}  # digest -> path of the extracted system on this worker


def _system_from_bytes(data):
    """A fresh System from the SSP bytes; extracted once per worker process."""
    from .ssp import read_ssd, safe_extract

    digest = hashlib.sha256(data).hexdigest()[:16]
    ssd = _CACHE.get(digest)
    if ssd is None:
        folder = Path(tempfile.mkdtemp(prefix=f"wriggle-sweep-{digest}-"))
        (folder / "system.ssp").write_bytes(data)
        safe_extract(folder / "system.ssp", folder / "x")
        ssd = _CACHE[digest] = folder / "x" / "SystemStructure.ssd"
    return read_ssd(ssd)


def run_point(data, params, fixed, stop_time, step):
    """One co-simulation; a summary row. Never raises: a failure is a row with its error."""
    row = {"status": "ok", "error": ""}
    try:
        from .master import run

        system = _system_from_bytes(data)
        for key, value in {**fixed, **params}.items():
            system.set(key, value)
        variables = [v for v in ("rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.pos_x",
                                 "rigid_body.pos_y", "rigid_body.pos_z") if v.partition(".")[0] in system.components]
        r = run(system, stop_time=stop_time, step=step, variables=variables, output_interval=1e-3, keep=False,
                progress=False)
        if not r.completed:  # a run that stopped has no summary to report: its numbers would be partial
            row["status"], row["error"] = "failed", r.error
            return {**row, **{k: math.nan for k in SUMMARY}}
        s = r.summary  # the master's (wriggle.orchestrator.analysis): the same numbers as wriggle run
        for key, name, scale in (("mean_yaw_rate", "mean_yaw_rate_deg_s", DEG),
                                 ("yaw_rate_start", "yaw_rate_start_deg_s", DEG),
                                 ("yaw_rate_end", "yaw_rate_end_deg_s", DEG),
                                 ("roll_amplitude", "roll_amplitude_deg", DEG), ("pitch_amplitude", "pitch_amplitude_deg", DEG),
                                 ("phase", "phase_deg", DEG), ("predicted_yaw_rate", "predicted_yaw_rate_deg_s", DEG),
                                 ("max_position_error", "max_position_error_mm", 1e3)):
            row[name] = float(s.get(key, math.nan)) * scale
    except Exception as exc:  # recorded, the sweep goes on
        row["status"], row["error"] = "failed", f"{type(exc).__name__}: {exc}".splitlines()[0]
    for k in SUMMARY:
        row.setdefault(k, math.nan)
    return row


# ---------------------------------------------------------------- engines

def execute(sweep, engine="pool", workers=None, dask=None, progress=True):
    """Runs every point; returns the rows (dicts: the point's parameters, then the summary)."""
    points = sweep.points()
    args = (sweep.fixed, sweep.stop_time, sweep.step)
    bar = _Bar(len(points), progress)
    rows = [None] * len(points)
    if engine == "serial":
        for k, p in enumerate(points):
            rows[k] = run_point(sweep.system_bytes, p, *args)
            bar.tick()
    elif engine == "pool":
        from concurrent.futures import ProcessPoolExecutor, as_completed

        n = workers or os.cpu_count() or 1
        with ProcessPoolExecutor(max_workers=n) as ex:
            futures = {ex.submit(run_point, sweep.system_bytes, p, *args): k for k, p in enumerate(points)}
            for f in as_completed(futures):
                rows[futures[f]] = f.result()
                bar.tick()
    elif engine == "dask":
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        if dask in (None, "local"):
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(dask)
        try:
            data = client.scatter(sweep.system_bytes, broadcast=True)  # the FMUs travel once per worker
            futures = [client.submit(run_point, data, p, *args, pure=False) for p in points]
            index = {f.key: k for k, f in enumerate(futures)}
            for f in as_completed(futures):
                rows[index[f.key]] = f.result()
                bar.tick()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        raise SystemError(f"unknown sweep engine {engine!r}; choose serial, pool or dask")
    bar.done()
    return [{**p, **r} for p, r in zip(points, rows)]


def write_csv(rows, path, keys):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = ["run"] + keys + list(SUMMARY) + ["status", "error"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for k, r in enumerate(rows):
            w.writerow([k] + [repr(float(r[c])) if isinstance(r.get(c), (float, np.floating)) else r.get(c, "")
                              for c in columns[1:]])
    return path


def plot(rows, keys, path, quantity="mean_yaw_rate_deg_s"):
    """One swept axis: the quantity against it (mean and spread over seeds); two: a heat map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = [k for k in keys if k != SEED_PARAMETER]
    ok = [r for r in rows if r["status"] == "ok"]
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    if len(axes) == 1:
        xs = sorted({r[axes[0]] for r in ok})
        for q, style in ((quantity, "o-"), ("max_position_error_mm", "s--")):
            m = [np.mean([r[q] for r in ok if r[axes[0]] == x]) for x in xs]
            sd = [np.std([r[q] for r in ok if r[axes[0]] == x]) for x in xs]
            target = ax if q == quantity else ax.twinx()
            target.errorbar(xs, m, yerr=sd, fmt=style, capsize=3, label=q, color="k" if q == quantity else "tab:red")
            target.set_ylabel(q)
        ax.set_xlabel(axes[0])
    elif len(axes) == 2:
        xs, ys = sorted({r[axes[0]] for r in ok}), sorted({r[axes[1]] for r in ok})
        z = np.full((len(ys), len(xs)), np.nan)
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                v = [r[quantity] for r in ok if r[axes[0]] == x and r[axes[1]] == y]
                if v:
                    z[j, i] = np.mean(v)
        im = ax.pcolormesh(xs, ys, z, shading="nearest", cmap="RdBu_r")
        fig.colorbar(im, ax=ax, label=quantity)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1])
    else:
        ax.text(0.5, 0.5, f"{len(axes)} swept axes: see the CSV", ha="center")
    ax.set_title(f"{len(rows)} runs, {len(rows) - len(ok)} failed")
    fig.savefig(path, dpi=110)
    plt.close(fig)


class _Bar:
    def __init__(self, total, enabled):
        self.total, self.enabled, self.done_n = total, enabled, 0
        self.start = time.perf_counter()

    def tick(self):
        self.done_n += 1
        if not self.enabled:
            return
        el = time.perf_counter() - self.start
        eta = el / self.done_n * (self.total - self.done_n)
        bar = "#" * int(30 * self.done_n / self.total)
        sys.stderr.write(f"\r  [{bar:<30s}] {self.done_n}/{self.total} runs, {el:6.1f} s, about {eta:6.1f} s left ")
        sys.stderr.flush()

    def done(self):
        if self.enabled:
            sys.stderr.write("\n")

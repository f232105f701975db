"""Figures of results files: the units a reader sees, ``wriggle plot`` and ``wriggle animate``.

Inside, everything is SI (rad, rad/s, N m, m). On an axis, angles are in degrees and rates in
deg/s, torques in uN m, forces in mN, positions in mm, so that the numbers read like the
paper's. The units of a CSV's columns are not in the file: they come from the modelDescription
of the shipped FMU that has the column's variable (``unit_of``).
"""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from wriggle.orchestrator.files import written_beside
from wriggle.orchestrator.units import DEG_PER_RAD, display_unit, variable_unit
from .registry import INSTANCE_OF
from .sweep_rows import SEED_PARAMETER as _SEED  # the seed axis of a sweep


@lru_cache(maxsize=None)
def save_figure(fig, path, dpi=110):
    """Saves a matplotlib figure atomically (beside it, then renamed), noting a replaced file,
    and closes it. The format follows the suffix (.png, .pdf, .svg)."""
    import matplotlib.pyplot as plt

    try:
        with written_beside(path) as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        plt.close(fig)
    return Path(path)


def _finite_mean(values):
    """The mean of the finite values, nan for none (numpy's nanmean warns on an empty slice)."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.mean()) if a.size else math.nan


def _finite_std(values):
    """The standard deviation of the finite values, nan for none."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.std()) if a.size else math.nan


def _shipped_units():
    """{variable name: {model identifier: unit}} of every shipped FMU."""
    from fmpy import read_model_description

    from .registry import available_fmus, fmu_path
    out = {}
    for name in available_fmus():
        md = read_model_description(str(fmu_path(name)), validate=False)
        for v in md.modelVariables:
            if v.type == "Real":
                out.setdefault(v.name, {})[name] = variable_unit(v)
    return out


def unit_of(column, units=None):
    """The SI unit of a results column: from ``units`` (a RunResult's) if it has it, else from
    the shipped FMU that the instance name stands for (rigid_body: RigidBody, ...), else from
    any shipped FMU with a variable of that name; None if unknown."""
    if units and column in units:
        return units[column]
    inst, _, var = column.partition(".")
    candidates = _shipped_units().get(var, {})
    for model, unit in candidates.items():
        if INSTANCE_OF.get(model) == inst:
            return unit
    found = set(candidates.values())
    return found.pop() if len(found) == 1 else None


def display(column, units=None):
    """(factor, label) for plotting a column: y * factor on an axis labelled label, e.g.
    ('rigid_body.yaw') -> (57.29..., 'rigid_body.yaw (deg)')."""
    unit = unit_of(column, units)
    if unit is None:
        return 1.0, column
    if unit == "":
        return 1.0, f"{column} (1)"
    factor, shown = display_unit(unit)
    return factor, f"{column} ({shown})"


DEFAULT_PLOT = ["rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw", "rigid_body.yaw_rate", "rigid_body.pos_x",
                "rigid_body.pos_y", "rigid_body.pos_z"]


def plot_columns(result, names, path, title):
    """One panel per column against time, in display units, sharing the time axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(names), 1, figsize=(8, 1.55 * len(names) + 0.9), sharex=True, squeeze=False,
                             constrained_layout=True)
    for ax, name in zip(axes[:, 0], names):
        factor, label = display(name, result.units)
        ax.plot(result.time, result[name] * factor, lw=1.0)
        inst, _, var = _plain(label).partition(".")
        ax.set_ylabel(f"{var}\n[{inst}]" if var else inst, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(_plain(title), fontsize=10)
    return save_figure(fig, path)


def _plain(text):
    """A user's text (a file or column name, a title) as matplotlib shows it literally: a '$'
    would start its math mode."""
    return str(text).replace("$", r"\$")


# ---------------------------------------------------------------- sweeps


QUANTITY_LABELS = {"mean_yaw_rate_deg_s": "mean yaw rate (deg/s)", "max_position_error_mm": "largest position error (mm)"}


def _heat_map(fig, ax, rows, axes, quantity, xaxis, yaxis):
    """Two swept axes as a heat map of one cell per grid point, on the grid's own values (an
    uneven grid is drawn as even cells labelled with the values run, never as cells spanning
    values that were not); a blank cell says why: the run failed, or it has no steady rate."""
    from matplotlib.colors import TwoSlopeNorm

    (fx, xlabel), (fy, ylabel) = xaxis, yaxis
    xs, ys = sorted({r[axes[0]] for r in rows}), sorted({r[axes[1]] for r in rows})
    z = np.full((len(ys), len(xs)), np.nan)
    why = {}
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            here = [r for r in rows if r[axes[0]] == x and r[axes[1]] == y]
            v = [r[quantity] for r in here if r["status"] == "ok"]
            if v and np.isfinite(v).any():
                z[j, i] = _finite_mean(v)
            else:
                why[j, i] = "failed" if here and not v else ("no rate" if here else "not run")
    top = np.nanmax(np.abs(z)) if np.isfinite(z).any() else 1.0
    top = top if top > 0 else 1.0
    im = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, z, cmap="RdBu_r",
                       norm=TwoSlopeNorm(vcenter=0.0, vmin=-top, vmax=top))
    fig.colorbar(im, ax=ax, label=QUANTITY_LABELS.get(quantity, quantity))
    small = len(xs) * len(ys) <= 144  # small grids: the value in each cell, to read rather than guess
    for j in range(len(ys)):
        for i in range(len(xs)):
            if np.isfinite(z[j, i]) and small:
                ax.text(i, j, f"{z[j, i]:.3g}", ha="center", va="center", fontsize=7,
                        color="w" if abs(z[j, i]) > 0.6 * top else "k")
            elif (j, i) in why and small:
                ax.text(i, j, why[j, i], ha="center", va="center", fontsize=6, color="0.4")
    for axis_set, values, f in ((ax.set_xticks, xs, fx), (ax.set_yticks, ys, fy)):
        every = max(1, int(np.ceil(len(values) / 12)))
        ticks = list(range(0, len(values), every))
        axis_set(ticks, [f"{values[k] * f:.4g}" for k in ticks])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if why and not small:
        ax.set_title(f"{len(why)} blank cells: failed runs or no steady rate (see the CSV)", fontsize=8)


def sweep_figure(rows, keys, path, quantity="mean_yaw_rate_deg_s", axis=None, title=None,
                 second="max_position_error_mm", seed_key=_SEED):
    """One swept axis: the quantity against it (mean and spread over seeds, the seeds being
    ``seed_key``'s values), with ``second`` (if any) on a second axis; two: a heat map of the
    quantity on a diverging colormap centred on zero (signed quantities: blue one way, red the
    other). ``axis``: {key: (factor, label)} to show a swept value in display units (rad as deg:
    wriggle.figures.display); ``title`` says what ran."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axis = axis or {}

    def shown(key):
        return axis.get(key, (1.0, key))

    axes = [k for k in keys if k != seed_key]
    ok = [r for r in rows if r["status"] == "ok"]
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    if len(axes) == 1:
        f, xlabel = shown(axes[0])
        xs = sorted({r[axes[0]] for r in ok})
        handles = []
        for q, style in ((quantity, "o-"), (second, "s--"))[:2 if second else 1]:
            m = [_finite_mean([r[q] for r in ok if r[axes[0]] == x]) for x in xs]
            sd = [_finite_std([r[q] for r in ok if r[axes[0]] == x]) for x in xs]
            target = ax if q == quantity else ax.twinx()
            color = "k" if q == quantity else "tab:red"
            h = target.errorbar(np.array(xs) * f, m, yerr=sd, fmt=style, capsize=3, color=color,
                                label=QUANTITY_LABELS.get(q, q) + (" (mean +- sd over seeds)" if seed_key in keys
                                                                   else ""))
            target.set_ylabel(QUANTITY_LABELS.get(q, q), color=color)
            handles.append(h)
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        ax.legend(handles=handles, fontsize=8, loc="best", framealpha=0.85)
    elif len(axes) == 2:
        (fx, xlabel), (fy, ylabel) = shown(axes[0]), shown(axes[1])
        _heat_map(fig, ax, rows, axes, quantity, (fx, xlabel), (fy, ylabel))
    else:
        ax.text(0.5, 0.5, f"{len(axes)} swept axes: see the CSV", ha="center")
    failed = len(rows) - len(ok)
    ax.set_title((title + "\n" if title else "") + f"{len(rows)} runs" + (f", {failed} failed" if failed else ""),
                 fontsize=10)
    save_figure(fig, path, dpi=110)


def sweep_axes(system, keys):
    """{key: (factor, label)} of swept keys in display units, from the system's FMUs' units."""

    out = {}
    for key in keys:
        if key == _SEED:
            continue
        inst, _, var = key.partition(".")
        factor, shown = display_unit(variable_unit(system.component(inst).variable(var)))
        out[key] = (factor, f"{key} ({shown})" if shown else key)
    return out



# ---------------------------------------------------------------- the animation

# a schematic RoboBee (m, body frame: x forward, y left, z up; wing roots above the CM)
BODY_BOTTOM, ROOT_HEIGHT, WING_LENGTH, ROOT_HALF_SPAN = -9e-3, 7e-3, 15e-3, 1.5e-3
HOVER_STROKE = 55 / DEG_PER_RAD   # rad: the stroke amplitude drawn where the file has no controller.Phi


def rotation(result, k):
    """Body-to-world rotation at row k: from the quaternion columns if the file has them, else
    from roll, pitch, yaw (Z-Y-X)."""
    cols = ("rigid_body.q_w", "rigid_body.q_x", "rigid_body.q_y", "rigid_body.q_z")
    if all(c in result.columns for c in cols):
        w, x, y, z = (result[c][k] for c in cols)
        n = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
        w, x, y, z = w / n, x / n, y / n, z / n
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    r, p, yw = (result[f"rigid_body.{n}"][k] if f"rigid_body.{n}" in result.columns else 0.0
                for n in ("roll", "pitch", "yaw"))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(yw), math.sin(yw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _stroke_fans(result, k):
    """The two wings' swept areas at row k, body frame: phi = Phi_m + (Phi +- Phi_delta / 2) cos."""
    def col(name, default):
        key = f"controller.{name}"
        return result[key][k] if key in result.columns else default

    Phi, d, m = col("Phi", HOVER_STROKE), col("Phi_delta", 0.0), col("Phi_m", 0.0)
    fans = []
    for side, amp in ((1, Phi + d / 2), (-1, Phi - d / 2)):
        phis = m + np.linspace(-amp, amp, 15)
        root = np.array([0.0, side * ROOT_HALF_SPAN, ROOT_HEIGHT])
        tips = [root + WING_LENGTH * np.array([math.sin(f), side * math.cos(f), 0.0]) for f in phis]
        fans.append(np.array([root] + tips))
    return fans


MAX_FRAMES = 1200  # an animation's frames (at 64 dpi, about 0.17 MB each while the GIF is built)


def animate(result, path, title="", fps=10, duration=8.0, dpi=64):
    """An animation of a run: the robot (body, heading mark, the wings' stroke areas) turning in
    3-D beside its roll, pitch and yaw traces with a time cursor. ``duration``: seconds of
    animation (the run is slowed or sped up to fit), ``fps`` frames per second. .gif (Pillow)
    or .mp4 (ffmpeg, where present). Returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{path}: an animation is .gif or .mp4")
    if suffix == ".mp4" and not animation.FFMpegWriter.isAvailable():
        raise ValueError(f"{path}: writing .mp4 needs ffmpeg, which is not installed here; write a .gif")
    for c in ("rigid_body.roll", "rigid_body.pitch", "rigid_body.yaw"):
        if c not in result.columns:
            raise ValueError(f"the results have no column {c}: animate needs the body's attitude "
                             f"(rigid_body.roll, .pitch, .yaw; record them with --variables)")
    t = result.time
    nframes = max(2, int(round(duration * fps)))
    if nframes > MAX_FRAMES:
        raise ValueError(f"{duration:g} s at {fps:g} frames/s is {nframes} frames, more than {MAX_FRAMES} (each is held "
                         f"in memory until the file is written); shorten --duration or lower --fps")
    rows = np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], nframes)).clip(0, len(t) - 1))

    fig = plt.figure(figsize=(9.6, 4.4), dpi=dpi)
    ax3 = fig.add_axes([0.0, 0.02, 0.42, 0.86], projection="3d")
    axa = fig.add_axes([0.52, 0.56, 0.45, 0.34])
    axy = fig.add_axes([0.52, 0.12, 0.45, 0.34], sharex=axa)
    roll, pitch, yaw = (result[f"rigid_body.{n}"] * DEG_PER_RAD for n in ("roll", "pitch", "yaw"))
    axa.plot(t, roll, color="tab:red", lw=1, label="roll")
    axa.plot(t, pitch, color="tab:green", lw=1, label="pitch")
    axa.set_ylabel("attitude (deg)", fontsize=8)
    axa.legend(fontsize=7, loc="upper left", ncol=2, framealpha=0.8)
    axy.plot(t, yaw, color="k", lw=1.2)
    axy.set_ylabel("yaw (deg)", fontsize=8)
    axy.set_xlabel("time (s)", fontsize=8)
    for ax in (axa, axy):
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
    plt.setp(axa.get_xticklabels(), visible=False)
    cursors = [ax.axvline(t[0], color="tab:blue", lw=1) for ax in (axa, axy)]

    span = 25.0  # mm: the 3-D box around the robot, which stays at the box's centre
    body_line, = ax3.plot([], [], [], color="0.2", lw=4, solid_capstyle="round")
    nose, = ax3.plot([], [], [], color="tab:orange", lw=2.5)
    shadow, = ax3.plot([], [], [], color="tab:orange", lw=1, alpha=0.5)
    fans = [Poly3DCollection([np.zeros((3, 3))], alpha=0.4, facecolor=c, edgecolor="none") for c in ("tab:blue",
                                                                                                  "tab:purple")]
    for f in fans:
        ax3.add_collection3d(f)
    label = ax3.text2D(0.02, 0.95, "", transform=ax3.transAxes, fontsize=8)
    ax3.set_xlim(-span / 2, span / 2)
    ax3.set_ylim(-span / 2, span / 2)
    ax3.set_zlim(-span / 2, span / 2)
    ax3.set_xlabel("x (mm)", fontsize=7)
    ax3.set_ylabel("y (mm)", fontsize=7)
    ax3.set_zlabel("z (mm)", fontsize=7)
    ax3.tick_params(labelsize=6)
    ax3.view_init(elev=22, azim=-60)
    fig.suptitle(title or "wriggle-steering", fontsize=9)

    def world(R, pts):
        return (np.atleast_2d(pts) @ R.T) * 1e3  # mm, about the CM

    def draw(j):
        k = rows[j]
        R = rotation(result, k)
        b = world(R, [[0, 0, BODY_BOTTOM], [0, 0, ROOT_HEIGHT]])
        body_line.set_data_3d(b[:, 0], b[:, 1], b[:, 2])
        n = world(R, [[0, 0, 2e-3], [8e-3, 0, 2e-3]])
        nose.set_data_3d(n[:, 0], n[:, 1], n[:, 2])
        shadow.set_data_3d(n[:, 0] - n[0, 0], n[:, 1] - n[0, 1], [-span / 2] * 2)
        for f, fan in zip(fans, _stroke_fans(result, k)):
            w = world(R, fan)
            f.set_verts([np.vstack([w[0], w[i], w[i + 1]]) for i in range(1, len(w) - 1)])
        for c in cursors:
            c.set_xdata([t[k], t[k]])
        label.set_text(f"t = {t[k]:.3f} s   yaw {yaw[k]:+.1f} deg")
        return [body_line, nose, shadow, label, *fans, *cursors]

    from wriggle.orchestrator.files import written_beside

    try:
        with written_beside(path) as tmp:
            if suffix == ".gif":
                _write_gif(fig, draw, len(rows), fps, tmp)
            else:
                animation.FuncAnimation(fig, draw, frames=len(rows), blit=False).save(
                    tmp, writer=animation.FFMpegWriter(fps=fps), dpi=dpi)
    finally:
        plt.close(fig)
    return path


def _write_gif(fig, draw, n, fps, path, colors=48):
    """Frames rendered one by one, on one palette of ``colors`` (taken from the middle frame)
    without dithering, so that Pillow stores only what changes between frames: a few hundred
    KiB rather than megabytes."""
    from PIL import Image

    def render(j):
        draw(j)
        fig.canvas.draw()
        return Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())

    # each frame is kept only as its palette indices (one byte a pixel), never as RGB
    palette = render(n // 2).quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
    frames = [render(j).quantize(palette=palette, dither=Image.Dither.NONE) for j in range(n)]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(round(1000 / fps)), loop=0,
                   optimize=True, disposal=1)


def plot_attitude_and_yaw(path, runs, title):
    """Roll and pitch over the first 0.25 s and yaw over the run, one colour per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    for label, r in runs.items():
        k = r.time <= 0.25
        line, = a.plot(r.time[k], r["rigid_body.roll"][k] * DEG_PER_RAD, label=f"{label} roll")
        a.plot(r.time[k], r["rigid_body.pitch"][k] * DEG_PER_RAD, "--", color=line.get_color(), label=f"{label} pitch")
        b.plot(r.time, r["rigid_body.yaw"] * DEG_PER_RAD, color=line.get_color(), label=label)
    a.set_xlabel("time (s)")
    a.set_ylabel("roll (solid), pitch (dashed) (deg)")
    a.legend(fontsize=7)
    b.set_xlabel("time (s)")
    b.set_ylabel("yaw (deg)")
    b.legend(fontsize=8)
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    save_figure(fig, path, dpi=110)

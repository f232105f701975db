"""Commands on results files: ``plot`` and ``animate``."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from wriggle.errors import WriggleError
from .common import finite, output_file, variables_of


def read_results(path):
    """A results file (.csv, .mat in the Dymola result format, .parquet: result_files.read) as a
    RunResult; WriggleError naming what is wrong with it."""
    from wriggle.orchestrator import result_files
    from wriggle.orchestrator.errors import CosimError

    try:
        return result_files.read(path)
    except CosimError as exc:
        raise WriggleError(str(exc)) from None


def columns(result, args, default):
    """--variables as full column names (short names resolved), or the default ones present."""
    names = variables_of(args)
    if not names:
        names = [c for c in default if c in result.columns] or result.columns[:6]
    out = []
    for n in names:
        try:
            out.append(result.column_name(n))
        except KeyError as exc:
            raise WriggleError(f"{result.csv}: {exc.args[0]}") from None
    return out


def cmd_plot(args):
    """wriggle plot: a figure of columns of a results CSV, in degrees, deg/s, uN m, mN and mm."""
    from .. import figures
    csv = Path(args.csv)
    result = read_results(csv)
    names = columns(result, args, figures.DEFAULT_PLOT)
    if not names:
        raise WriggleError(f"{csv}: no column to plot (it holds only time); a results CSV has time, then "
                           f"<instance>.<variable> columns")
    texts = [n for n in names if np.asarray(result[n]).dtype.kind not in "biuf"]
    if texts:
        numeric = [c for c in result.columns if np.asarray(result[c]).dtype.kind in "biuf"]
        raise WriggleError(f"{csv}: column {', '.join(texts)} holds text, not numbers, and has no plot; plot "
                           f"number columns: --variables {','.join(numeric[:4]) or '(none in this file)'}")
    out = output_file(args.out or csv.with_suffix(".png"), [csv])
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise WriggleError(f"--out {out}: a figure file ends in .png, .pdf or .svg")
    figures.plot_columns(result, names, out, args.title or f"{csv.name}: t = {result.time[0]:g} .. "
                                                         f"{result.time[-1]:g} s, {len(result.time)} rows")
    print(f"wrote {out}")
    return 0


def cmd_animate(args):
    """wriggle animate: the robot turning, beside its attitude and yaw, from a results CSV."""
    from .. import figures
    csv = Path(args.csv)
    result = read_results(csv)
    out = output_file(args.out or csv.with_suffix(".gif"), [csv])
    if args.start_time is not None or args.stop_time is not None:
        lo = -math.inf if args.start_time is None else args.start_time
        hi = math.inf if args.stop_time is None else args.stop_time
        keep = (result.time >= lo - 1e-12) & (result.time <= hi + 1e-12)
        if keep.sum() < 2:
            raise WriggleError(f"--start-time/--stop-time: fewer than two rows of {csv} lie in {lo:g} .. {hi:g} s")
        result.time, result.data = result.time[keep], result.data[keep]
    if args.duration <= 0 or args.fps < 1:
        raise WriggleError("--duration must be positive and --fps at least 1")
    try:
        figures.animate(result, out, title=args.title or csv.name, fps=args.fps, duration=args.duration)
    except ValueError as exc:
        raise WriggleError(str(exc)) from None
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB, {args.duration:g} s at {args.fps} frames/s for "
          f"t = {result.time[0]:g} .. {result.time[-1]:g} s)")
    return 0


def add(sub):
    """The commands on results files, on the subparsers ``sub``."""
    p = sub.add_parser("plot", help="PNG of a results file (.csv, .mat, .parquet)")
    p.add_argument("csv", metavar="results", help="a results file: a CSV (time, then <instance>.<variable> columns), a "
                                                  ".mat in the Dymola result format (this project's or a Modelica "
                                                  "tool's), or a .parquet")
    p.add_argument("--variables", help="comma-separated columns, full or short names (yaw for rigid_body.yaw where "
                                       "unambiguous; default: the body's attitude, yaw rate and position)")
    p.add_argument("--out", help="figure path, .png, .pdf or .svg (default: next to the CSV, .png)")
    p.add_argument("--title", help="the figure's title (default: the file, its time span and rows)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("animate", help="an animation of the robot turning, from a results CSV (.gif, or .mp4 "
                                       "with ffmpeg)")
    p.add_argument("csv", help="a results CSV with rigid_body.roll, .pitch and .yaw (the quaternion and the "
                               "controller's Phi, Phi_delta, Phi_m are drawn where present)")
    p.add_argument("--out", help="the animation, .gif or .mp4 (default: next to the CSV, .gif)")
    p.add_argument("--start-time", type=finite, help="s: the first time shown (default: the file's first)")
    p.add_argument("--stop-time", type=finite, help="s: the last time shown (default: the file's last)")
    p.add_argument("--duration", type=finite, default=8.0,
                   help="s of animation; the run is slowed or sped up to fit (default: %(default)s)")
    p.add_argument("--fps", type=int, default=10, help="frames per second (default: %(default)s)")
    p.add_argument("--title", help="the title (default: the file's name)")
    p.set_defaults(func=cmd_animate)

"""A Python component's cost per step: the flight-commands system (controller -> drive ->
wing_aero -> rigid_body) with its controller place taken by the shipped FlightController FMU,
by a Python component that does nothing in its step (the overhead alone: the compiled loop's
three calls into Python per step, setting twelve inputs and reading three outputs), by
examples/pd_controller.py's PD controller as a Python component, and by the same class built
with pythonfmu. Writes docs/generated/bench/PYTHON_COMPONENT.md.

    .venv/bin/python bench/python_component.py [--seconds 2] [--repeats 5]

Wall time is the step loop's (after initialization), the median of the repeats, all in this
one process; the overhead is a controller's time per step beyond the shipped FMU's."""
import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from run import timed_run  # (bench/run.py, beside this script)

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "pd_controller.py"
STEP = 1e-4


def wall(controller, seconds):
    from wriggle.orchestrator.master import Master
    from wriggle.systems import shipped

    s = shipped("flight-commands")
    if controller is not None:
        s.swap("controller", controller)
    return timed_run(Master(s, stop_time=seconds, variables=["rigid_body.yaw"], output_interval=1e-3))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "bench" / "PYTHON_COMPONENT.md"))
    args = ap.parse_args(argv)
    from wriggle.orchestrator.python_components import load_class

    pd = load_class(f"{EXAMPLE}:PDController")
    # the PD controller's variables, a step that does nothing: what the master's calls cost
    idle = type("Idle", (), {**{g: dict(getattr(pd, g)) for g in ("inputs", "outputs", "parameters")},
                             "step": lambda self, t, h: None})
    cases = [("shipped FlightController FMU (C++)", None), ("Python component, empty step", idle),
             ("Python component, examples/pd_controller.py", f"{EXAMPLE}:PDController")]
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        try:
            from pythonfmu.builder import FmuBuilder

            fmu = FmuBuilder.build_FMU(ROOT / "examples" / "pd_controller_fmu.py", project_files=[EXAMPLE], dest=tmp)
            cases.append(("pythonfmu FMU of the same class", fmu))
        except ImportError:
            print("pythonfmu is not installed: its row is left out", file=sys.stderr)
        n = int(round(args.seconds / STEP))
        times = {}
        for _ in range(args.repeats):  # interleaved, so that the machine's load falls on every case alike
            for label, controller in cases:
                times.setdefault(label, []).append(wall(controller, args.seconds))
    base = statistics.median(times[cases[0][0]]) / n
    lines = ["# A Python component's cost per step", "",
             f"`.venv/bin/python bench/python_component.py --seconds {args.seconds:g} --repeats {args.repeats}` on "
             f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
             f"{time.strftime('%Y-%m-%d')} (load average {load:.1f} when it started): flight-commands for "
             f"{args.seconds:g} s ({n} steps of 0.1 ms), the controller place taken by each in turn; the step loop's "
             "wall time, median of the repeats, interleaved in one process. Overhead: the time per step beyond the "
             "shipped FMU's.", "",
             "| controller | wall (s) | us per step | overhead (us per step) |", "|---|---|---|---|"]
    for label, _ in cases:
        w = statistics.median(times[label])
        lines.append(f"| {label} | {w:.3f} | {1e6 * w / n:.2f} | {1e6 * (w / n - base):.2f} |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

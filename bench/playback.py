"""Input playback against the number of signal samples: the heading system for a fixed time
with a setpoint signal of N samples played into controller.yaw_setpoint, on the compiled loop
and on the tests' Python loop; the stepping is the same for every N, so what grows with N is
the playback. Writes docs/generated/bench/PLAYBACK.md.

    .venv/bin/python bench/playback.py [--seconds 8] [--samples 10000,20000,40000,80000]
"""
import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the Python loop is a test oracle


def wall(engine, seconds, n):
    from oracles import run
    from wriggle.systems import shipped

    step = seconds / n
    signal = [(k * step, 1e-3 * (k % 7)) for k in range(n)]
    t = time.perf_counter()
    r = run(shipped("heading"), engine=engine, stop_time=seconds, inputs={"controller.yaw_setpoint": signal},
            progress=False, summary=False, keep=False)
    assert r.completed, r.error
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--samples", default="10000,20000,40000,80000")
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "bench" / "PLAYBACK.md"))
    args = ap.parse_args(argv)
    sizes = [int(x) for x in args.samples.split(",")]
    load = os.getloadavg()[0]
    rows = []
    for n in sizes:
        k, p = wall("kernel", args.seconds, n), wall("python", args.seconds, n)
        rows.append((n, k, p))
        print(f"  {n:7d} samples: kernel {k:6.2f} s, python loop {p:6.2f} s", flush=True)
    n0, k0, p0 = rows[0]
    lines = ["# Input playback", "",
             f"`python bench/playback.py --seconds {args.seconds:g} --samples {args.samples}` on "
             f"{platform.machine()}, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d')}: the heading system for "
             f"{args.seconds:g} s with a setpoint signal of N samples, wall time of the whole run (the stepping is the "
             f"same for every N; load average {load:.1f} when it started). Linear playback: the time grows by a "
             "constant per sample; quadratic: by N squared.",
             "", "| samples | compiled loop (s) | ratio to the first | Python loop (s) | ratio to the first |",
             "|---|---|---|---|---|"]
    lines += [f"| {n} | {k:.2f} | {k / k0:.2f} | {p:.2f} | {p / p0:.2f} |" for n, k, p in rows]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Records the headline runs' results to tests/data/baseline.json, which
tests/robot/test_baseline.py compares every later build with, bit for bit.

    .venv/bin/python tools/record_baseline.py

Each run is a system of the catalogue (wriggle.catalogue) over its default experiment, and
the paper's left turn and two quasi-steady turns (TURNS), every Real output recorded every
1 ms; the file keeps, per column, a SHA-256 of its float64 values and its last value, and the
run's summary. Re-record only when a
change of the results is intended, and say why in the commit.
"""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "data" / "baseline.json"


def runs():
    """{label: a function that gives the run's RunResult (with its summary)}: every system of
    the catalogue over its default experiment, and the paper's left turn and two quasi-steady
    turns (TURNS)."""
    from wriggle import catalogue
    from wriggle.analysis import run
    from wriggle.systems import shipped

    def system(name, **settings):
        def make():
            s = shipped(name)
            for key, value in settings.items():
                s.set(key, value)
            return run(s, output_interval=1e-3, progress=False)
        return make

    out = {name: system(name) for name in catalogue.NAMES}
    for label, (name, phase) in TURNS.items():
        out[label] = system(name, **{"controller.wriggle_phase": phase})
    return out


# the turns recorded beside the catalogue's default runs: label -> (system, wriggle_phase)
TURNS = {"flight-test left turn": ("flight-test", "-90deg"),
         "flight quasi-steady right turn": ("flight-quasi-steady", "90deg"),
         "flight-test quasi-steady left turn": ("flight-test-quasi-steady", "-90deg")}


def digest(values):
    return hashlib.sha256(np.ascontiguousarray(values, dtype="<f8").tobytes()).hexdigest()[:24]


def record(result):
    """The stored form of one RunResult."""
    return {"rows": int(result.rows), "steps": int(result.steps), "completed": bool(result.completed),
            "time": digest(result.time),
            "columns": {c: {"sha256": digest(result.data[:, j]), "last": repr(float(result.data[-1, j]))}
                        for j, c in enumerate(result.columns)
                        if result.types.get(c, "float64") in ("float64", "float32")},  # the Real outputs
            "summary": {k: (repr(float(v)) if isinstance(v, float) else v) for k, v in result.summary.items()
                        if not isinstance(v, tuple)}}


def main():
    out = {}
    for label, make in runs().items():
        print(f"  {label}", file=sys.stderr, flush=True)
        out[label] = record(make())
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

"""The headline runs against the results recorded in tests/data/baseline.json
(tools/record_baseline.py): every system of the catalogue over its default experiment, the
paper's left turn and two quasi-steady turns, every Real output every 1 ms, bit for bit; the
summary to 1e-12 of each value (its sums are formed over blocks of the run, whose bounds the
recorded runs did not fix)."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("record_baseline", ROOT / "tools" / "record_baseline.py")
record_baseline = importlib.util.module_from_spec(spec)
spec.loader.exec_module(record_baseline)
BASELINE = json.loads((ROOT / "tests" / "data" / "baseline.json").read_text())
RUNS = record_baseline.runs()


def test_every_system_of_the_catalogue_is_recorded_and_every_recorded_run_is_run():
    from wriggle import catalogue

    assert sorted(RUNS) == sorted(BASELINE)
    assert set(catalogue.NAMES) <= set(RUNS) and len(RUNS) == len(catalogue.NAMES) + len(record_baseline.TURNS)


@pytest.mark.parametrize("name", sorted(BASELINE))
def test_the_catalogue_names_metrics_its_runs_report(name):
    """Each entry's metrics are figures of its recorded run's summary."""
    from wriggle import catalogue

    if name in catalogue.ENTRIES:
        assert set(catalogue.ENTRIES[name].metrics) <= set(BASELINE[name]["summary"])


@pytest.mark.parametrize("label", sorted(BASELINE))
def test_the_headline_runs_give_the_recorded_results_bit_for_bit(label):
    want = BASELINE[label]
    r = RUNS[label]()
    got = record_baseline.record(r)
    assert got["rows"] == want["rows"] and got["steps"] == want["steps"] and got["completed"]
    assert got["time"] == want["time"]
    assert sorted(got["columns"]) == sorted(want["columns"])
    differ = [c for c in want["columns"] if got["columns"][c] != want["columns"][c]]
    assert not differ, f"columns not bit for bit: {differ[:5]} (last values {[got['columns'][c] for c in differ[:2]]} " \
                       f"against {[want['columns'][c] for c in differ[:2]]})"
    # the comparison sees a run that moves: some outputs vary over it
    assert np.ptp(r.data, axis=0).max() > 0
    assert set(got["summary"]) == set(want["summary"])
    for k, v in want["summary"].items():
        if isinstance(v, str):
            assert float(got["summary"][k]) == pytest.approx(float(v), rel=1e-12, abs=1e-300), k
        else:
            assert got["summary"][k] == v, k

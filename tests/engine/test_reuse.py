"""Set-up once per process: FMUs kept between runs and reset (reuse.Kept) give the bits of fresh
instances, whatever the previous run set or how it ended; a sweep's workers receive the system
once and set it up once, with the rows of runs that each set up their own."""
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

from wriggle import sweep_rows
from wriggle.orchestrator import sweep as sw
from wriggle.orchestrator.master import Master, MasterError
from wriggle.orchestrator.reuse import Kept, active
from wriggle.systems import shipped


def _noisy(seed, **settings):
    s = shipped("heading")
    s.set("rigid_body.disturbance_torque_std", 5e-8)
    s.set("rigid_body.disturbance_seed", seed)
    for k, v in settings.items():
        s.set(k.replace("__", "."), v)
    return s


def _run(system, stop=0.3):
    m = Master(system, stop_time=stop)
    try:
        return m.run()
    finally:
        m.close()


def test_kept_instances_give_the_bits_of_fresh_ones_whatever_the_run_before_set():
    """Three runs on the same kept FMUs: a seed and a setting in the first that the second does
    not make (the reset must bring back the FMU's own start values, not keep the first run's),
    then the first again. Each equals the same run on fresh instances, every column bit for bit,
    and the columns move (the disturbance, the heading step)."""
    runs = [dict(seed=1, controller__yaw_setpoint=0.4), dict(seed=2), dict(seed=1, controller__yaw_setpoint=0.4)]
    fresh = [_run(_noisy(**r)) for r in runs]
    with Kept() as kept, kept.active():
        assert active() is kept
        again = [_run(_noisy(**r)) for r in runs]
        assert (kept.instantiated, kept.reused) == (4, 8)  # four components, made once
    assert active() is None
    for a, b in zip(fresh, again):
        assert a.completed and b.completed
        assert a.data.tobytes() == b.data.tobytes()
    assert not np.array_equal(fresh[0].data, fresh[1].data)  # the seed and the setpoint matter
    yaw = fresh[0]["rigid_body.yaw"]
    assert np.ptp(yaw) > 1e-3


def test_the_instances_of_a_failed_run_are_freed_not_kept():
    """A run that fails mid-run (an FMU refuses its state) gives its instances back unclean:
    they are freed, the next run instantiates again and gives the bits of a fresh run."""
    s = shipped("kinematics")
    s.set("controller.wriggle_start_time", 0.05)
    bad = shipped("kinematics")
    bad.set("controller.wriggle_start_time", 0.05)
    bad.set("rigid_body.J1", 1e-15)
    fresh = _run(s, 0.1)
    with Kept() as kept, kept.active():
        r = _run(bad, 0.1)
        assert not r.completed and "failed at t = 0.05" in r.error
        made = kept.instantiated
        again = _run(s, 0.1)
        assert kept.instantiated == 2 * made and kept.reused == 0
        third = _run(s, 0.1)
        assert kept.reused == made
    assert again.data.tobytes() == fresh.data.tobytes() == third.data.tobytes()


class _Handle:
    """An instance as Kept sees it: reset, free, whether a call failed."""

    def __init__(self, comp, failed=False, reset_fails=False):
        self.comp, self.failed, self.reset_fails, self.freed, self.resets = comp, failed, reset_fails, False, 0

    def reset(self):
        self.resets += 1
        if self.reset_fails:
            raise RuntimeError("fmi2Reset failed")

    def free(self):
        self.freed = True

    def again(self, comp, start):
        self.comp = comp
        return self


def test_an_instance_is_kept_only_if_its_run_was_clean_no_call_failed_and_it_resets():
    comp = shipped("kinematics").components["rigid_body"]
    with Kept() as kept:
        kept.directory(comp.fmu, "rigid_body")  # (a Kept with files: it is open)
        handles = [_Handle(comp), _Handle(comp), _Handle(comp, failed=True), _Handle(comp, reset_fails=True)]
        kept.give(handles[0], clean=True)
        kept.give(handles[1], clean=False)
        kept.give(handles[2], clean=True)
        kept.give(handles[3], clean=True)
        assert [h.freed for h in handles] == [False, True, True, True]
        assert handles[0].resets == 1 and handles[1].resets == 0
        assert kept.take(comp, 0.0, lambda folder: None) is handles[0]
        assert kept.take(comp, 0.0, lambda folder: "new") == "new"  # none idle: a new one
        kept.give(handles[0], clean=True)
    assert handles[0].freed  # closing frees the idle ones
    late = _Handle(comp)
    kept.give(late, clean=True)  # a closed Kept keeps nothing
    assert late.freed


def test_closing_a_kept_removes_its_files(tmp_path):
    with Kept(dir=tmp_path) as kept, kept.active():
        _run(shipped("kinematics"), 0.01)
        assert any(tmp_path.iterdir())
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def noisy_sweep():
    s = shipped("stroke-averaged")
    s.set("rigid_body.disturbance_torque_std", 5e-8)
    return sweep_rows.sweep(s, grids=[("controller.wriggle_frequency", [5.0, 12.0, 20.0])], seeds=2, stop_time=0.3)


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["serial", "pool"])
def test_a_sweep_set_up_once_gives_the_rows_of_runs_set_up_each(noisy_sweep, engine, tmp_path, monkeypatch):
    """The same six runs (seeds and frequencies differ) with the FMUs set up once per process
    and with a set-up per run: identical rows, numbers that differ between the points, and
    nothing left in the temporary directory."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    once = sw.execute(noisy_sweep, engine=engine, workers=2, progress=False)
    each = sw.execute(noisy_sweep, engine=engine, workers=2, progress=False, setup_once=False)
    assert [r["status"] for r in once] == ["ok"] * 6
    assert repr(once) == repr(each)  # every number, bit for bit (repr is exact; NaNs compare as text)
    assert len({r["roll_amplitude_deg"] for r in once}) == 6
    assert list(Path(tmp_path).iterdir()) == []


def test_a_worker_keeps_one_system_and_the_points_settings_do_not_stay_in_it(noisy_sweep):
    """In a process, run_point with the system's digest loads it once (the bytes are not needed
    again); each point runs on a copy, so the loaded system keeps its own values; a second
    system's digest replaces the first and removes its files."""
    import copy

    key = sw.digest(noisy_sweep.system_bytes)
    p = noisy_sweep.points()
    args = (noisy_sweep.fixed, 0.05, None, noisy_sweep.task)
    try:
        a = sw.run_point(noisy_sweep.system_bytes, p[0], *args, setup_key=key)
        loaded = sw._WORKER["loaded"]
        before = copy.deepcopy(loaded[2].parameters)
        b = sw.run_point(None, p[5], *args, setup_key=key)
        assert sw._WORKER["loaded"] is loaded and loaded[2].parameters == before
        assert repr(sw.run_point(None, p[0], *args, setup_key=key)) == repr(a) != repr(b)  # (NaNs compared as text)
        other = sweep_rows.sweep(shipped("kinematics"), stop_time=0.05)
        assert sw.run_point(other.system_bytes, {}, *args, setup_key=sw.digest(other.system_bytes))["status"] == "ok"
        assert sw._WORKER["loaded"] is not loaded and not os.path.exists(loaded[1].path)
    finally:
        sw.release()
    assert sw._WORKER["loaded"] is None

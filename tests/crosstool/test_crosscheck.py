"""Cross-tool agreement over every shipped system's whole default experiment, wriggle
included: this master against libcosim, Ecos (where libtbb12 is installed) and each component
replayed alone under fmusim, the Modelica Association's reference FMU simulator. Agreement
is every compared signal within 1e-9 of its range (the reason is in crosscheck.py's
docstring); and a comparison that cannot show anything (a window before the wriggle, signals
that do not move) is refused rather than passed.

fmusim is built by ../shared/tools/fmusim/build.sh (make test and CI build it); without it
these tests fail, unless WRIGGLE_ALLOW_NO_FMUSIM=1 is set, where they skip."""
import os

import numpy as np
import pytest

from wriggle.analysis import run, wriggle_effect
from wriggle.orchestrator import crosscheck as cc
from wriggle.systems import SHIPPED, shipped

from helpers import cli

pytestmark = pytest.mark.slow  # whole experiments on four engines

HAVE_FMUSIM = cc.find_fmusim() is not None


def need_fmusim():
    if not HAVE_FMUSIM:
        if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") == "1":
            pytest.skip("fmusim not built (../shared/tools/fmusim/build.sh)")
        pytest.fail("fmusim not found: run ../shared/tools/fmusim/build.sh (make test does) or set WRIGGLE_FMUSIM")


def _system(name):
    if name == "flight, quasi-steady wings and piezo drive":
        from wriggle import flight

        return flight.system("defaults", aero="quasi-steady")
    return shipped(name)


@pytest.mark.parametrize("name", sorted(SHIPPED) + ["flight, quasi-steady wings and piezo drive"])
def test_every_engine_agrees_over_the_whole_default_experiment(name):
    need_fmusim()
    s = _system(name)
    results = cc.crosscheck(s, effect=wriggle_effect(s, s.stop_time))
    engines = {c.engine.split()[0] for c in results}
    assert "libcosim" in engines
    assert {c.engine.split()[0] for c in results} >= set(s.components)  # one fmusim replay each
    if cc.ecos_available():
        assert "Ecos" in engines
    for c in results:
        assert c.window == (s.start_time, s.stop_time)
        assert c.refusal is None, f"{c.engine}: {c.refusal}"
        assert c.agrees, c.report()
        # what the experiment is about moves in the window: the body's attitude wherever it is
        # compared (the refusal checks it during the wriggle), something everywhere else
        attitude = [j for j, col in enumerate(c.columns) if col.split(".")[-1] in ("roll", "pitch", "yaw")]
        assert all(c.span[j] > 0 for j in attitude) and np.any(c.span > 0), c.report(all_rows=True)


@pytest.fixture(scope="module")
def short_flight():
    s = shipped("flight")
    return s, run(s, stop_time=0.5, algorithm="jacobi", variables=cc.connected_outputs(s), progress=False)


def test_a_window_before_the_wriggle_is_refused(short_flight):
    """0.5 s of flight, before the wriggle starts at 1 s. Roll and yaw are exactly zero there;
    whatever two engines do, that window cannot show agreement."""
    s, r = short_flight
    c = cc.Comparison("self", (0.0, 0.5), r.time, r.columns, r.data, r.data.copy(), effect=wriggle_effect(s, 0.5))
    assert c.refusal and "before the wriggle starts" in c.refusal
    assert not c.agrees


def test_signals_still_during_the_effect_are_refused():
    """A window that reaches the effect but whose signals of it do not move there: refused,
    naming them, even where other signals move (and the same signals moving are accepted)."""
    t = np.linspace(0, 1, 101)
    still = np.column_stack([np.zeros_like(t), np.sin(t)])  # a.roll is 0, a.u moves
    effect = cc.Effect("the wriggle", 0.5, 1.0, ("roll", "pitch", "yaw"))
    c = cc.Comparison("self", (0.0, 1.0), t, ["a.roll", "a.u"], still, still.copy(), effect=effect)
    assert c.refusal == "roll, pitch, yaw are constant during the wriggle" and not c.agrees
    moving = np.column_stack([np.where(t > 0.6, t, 0.0), np.sin(t)])
    c = cc.Comparison("self", (0.0, 1.0), t, ["a.roll", "a.u"], moving, moving.copy(), effect=effect)
    assert c.refusal is None and c.agrees


def test_constant_signals_are_refused():
    t = np.linspace(0, 1, 11)
    y = np.ones((11, 2))
    c = cc.Comparison("self", (0.0, 1.0), t, ["a.x", "a.y"], y, y.copy())
    assert c.refusal == "every compared signal is constant over the window" and not c.agrees


def test_the_comparison_sees_a_one_step_coupling_difference(short_flight, monkeypatch):
    """What would the check show if an engine were wrong? Gauss-Seidel instead of Jacobi on our
    side (the wing then sees the controller's output one step earlier) must disagree."""
    s, _ = short_flight
    s.stop_time = 1.5  # into the wriggle
    orig = cc._ours
    monkeypatch.setattr(cc, "_ours", lambda system, stop, step, variables, record="transferred":
                        run(system, stop_time=stop, step=step, variables=variables, progress=False, summary=False))
    c = cc.against_libcosim(s, effect=wriggle_effect(s, s.stop_time))
    assert c.refusal is None
    assert not c.agrees and c.worst > 1e-6
    monkeypatch.setattr(cc, "_ours", orig)


def test_a_replay_with_a_wrong_parameter_disagrees():
    """fmusim replays with the system's parameters; a body replayed with another roll inertia must not
    reproduce the recorded motion."""
    need_fmusim()
    s = shipped("kinematics")
    good = cc.replay_fmusim(s, stop_time=0.05)
    assert all(c.agrees for c in good)
    real = cc._ours
    s2 = shipped("kinematics")
    s2.set("rigid_body.J1", 2 * s2.parameters["rigid_body"]["J1"])

    def ours_with_other_body(system, stop, step, variables, record="transferred"):
        return real(s2, stop, step, variables, record)

    cc._ours = ours_with_other_body
    try:
        bad = cc.replay_fmusim(s, stop_time=0.05)
    finally:
        cc._ours = real
    body = next(c for c in bad if c.engine.startswith("rigid_body"))
    assert not body.agrees


def test_crosscheck_command_passes_on_a_system_and_refuses_a_short_window():
    need_fmusim()
    p = cli("crosscheck", "stroke-averaged")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "agreement: yes" in p.stdout and "alone under fmusim" in p.stdout
    p = cli("crosscheck", "flight", "--stop-time", "0.5", "--engines", "libcosim")
    assert p.returncode == 1
    assert "NOT SHOWN" in p.stdout and "before the wriggle starts at 1 s" in p.stdout

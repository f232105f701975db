"""Fig. 7 at hover (wriggle.hover, wriggle.stroke_frequency): the open-loop flapping body
started on the wingbeat's periodic motion with its thrust trimmed stays where it started, and
the yaw rates are what each row says they are."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from wriggle import hover, stroke_frequency
from wriggle.orchestrator.errors import CosimError

DEG = 180 / math.pi


class _Plant:
    """A stand-in for a system whose height at the end of a 3 s run is linear in the thrust:
    ``offset`` at ``hover_thrust``, rising ``slope`` m per unit (0.7: the paper-method system's,
    measured)."""

    def __init__(self, hover_thrust, slope=0.7, offset=0.0):
        self.name, self.stop_time, self.start_time, self.step = "plant", 3.0, 0.0, 1e-4
        self.hover_thrust, self.slope, self.offset, self.values = hover_thrust, slope, offset, {}

    def set(self, key, value):
        self.values[key] = value

    def run(self, _system):
        t = np.linspace(0.0, self.stop_time, 301)
        z = self.offset + self.slope * (self.values.get(hover.THRUST, 1.0) - self.hover_thrust) * (t / self.stop_time)
        return SimpleNamespace(completed=True, error=None, time=t, columns={hover.HEIGHT: z})


def _result(plant):
    return lambda system: _Columns(plant.run(system))


class _Columns:
    def __init__(self, r):
        self.completed, self.error, self.time, self.columns = r.completed, r.error, r.time, r.columns

    def __getitem__(self, key):
        return self.columns[key]


def test_the_thrust_trim_finds_the_hover_thrust_of_a_linear_plant():
    plant = _Plant(0.9744)
    x, _, history = hover.trim(plant, _result(plant))
    assert x == pytest.approx(0.9744, abs=hover.TOLERANCE / 0.7)
    assert abs(history[-1][1]) < hover.TOLERANCE and len(history) <= 3
    assert plant.values[hover.THRUST] == x


def test_a_thrust_trim_that_cannot_hover_says_so_in_one_line():
    plant = _Plant(1.0, slope=0.0, offset=0.05)  # the body climbs whatever the thrust
    with pytest.raises(CosimError) as e:
        hover.trim(plant, _result(plant))
    assert "plant" in str(e.value) and hover.THRUST in str(e.value) and "\n" not in str(e.value)


def test_a_periodic_start_needs_whole_wingbeats_in_whole_steps():
    plant = _Plant(1.0)
    with pytest.raises(CosimError, match="whole wingbeats in whole steps"):
        hover.periodic_start(plant, _result(plant), flapping_frequency=130.0)


def test_the_height_at_the_end_averages_the_last_wingbeats():
    t = np.arange(0, 3.0001, 1e-4)
    z = 2e-3 + 1e-3 * np.sin(2 * np.pi * 120 * t)
    assert hover.height_at_end(t, z) == pytest.approx(2e-3, abs=1e-9)


@pytest.fixture(scope="module")
def paper15():
    return stroke_frequency.at_hover("paper", 15.0)


@pytest.mark.slow
def test_the_paper_method_body_hovers_at_15_deg_and_would_not_without_the_start_or_the_trim(paper15):
    """At hover the body stays within a millimetre over the 3 s (measured 0.33 mm). The same
    system from rest with the trimmed thrust wanders by centimetres (the start's kick, taken up
    by the body's slow mode), and with the periodic start but the weight's thrust it climbs."""
    from wriggle.analysis import run

    v = paper15
    assert v["completed"] and v["max_distance"] < 1e-3
    z = v["result"]["rigid_body.pos_z"]
    assert abs(hover.height_at_end(v["result"].time, z)) < hover.TOLERANCE
    s = v["system"]
    for k in (*hover.WING_START, *hover.BODY_START, hover.YAW_START):
        s.set(k, 0.0)
    from_rest = run(s, progress=False)
    assert from_rest.summary["max_position_error"] > 10e-3
    s = stroke_frequency.system("paper", 15.0)
    for k, x in v["settings"].items():
        s.set(k, x)
    s.set(hover.THRUST, 1.0)
    untrimmed = run(s, progress=False)
    assert abs(hover.height_at_end(untrimmed.time, untrimmed["rigid_body.pos_z"])) > 10e-3


@pytest.mark.slow
def test_the_shipped_system_carries_its_hover_at_its_own_settings(tmp_path):
    """`wriggle run stroke-frequency` as shipped (15 deg) is the trimmed run: the start and the
    thrust it carries are a fresh trim's at its settings (`python -m wriggle.hover`, which writes them into the catalogue's stroke-frequency-hover.ssv), and it stays
    within 0.5 mm of its start over its 3 s (measured 0.33 mm); `wriggle run` says when a change
    leaves that hover."""
    from helpers import cli
    from wriggle.analysis import run
    from wriggle import catalogue
    from wriggle.systems import shipped

    fresh, _ = hover.of_shipped("stroke-frequency")
    carried = {k: float(v) for k, v in catalogue.settings(catalogue.entry("stroke-frequency").carries_hover["parameters"])}
    assert carried == pytest.approx(fresh, rel=1e-12, abs=1e-15)
    r = run(shipped("stroke-frequency"), progress=False)
    assert r.completed and r.summary["max_position_error"] < 0.5e-3
    for change, noted in ((["--set", "controller.deviation_amplitude=0"], True), ([], False)):
        p = cli("run", "stroke-frequency", *change, "--stop-time", "0.01", "--out", str(tmp_path / "run.csv"))
        assert p.returncode == 0 and ("not trimmed to hover" in p.stdout) == noted, p.stdout


@pytest.mark.slow
def test_the_paper_methods_yaw_rates_are_what_their_rows_say(paper15):
    """Body-axis omega_z is the gyroscopic term (J1 - J2) <w_x w_y> / c of the recorded rates
    (within 1 %; measured 0.14 %), and the heading's rate less it is the wriggle of the 120 Hz
    rocking, the kinematic model for its achieved amplitudes and phase within 10 % (measured
    -0.231 against -0.242 deg/s). Both parts are real (above 0.1 deg/s) and of opposite signs."""
    v = paper15
    assert v["body_yaw_rate"] == pytest.approx(v["gyroscopic"], rel=0.01)
    assert v["wriggle_part"] == pytest.approx(v["predicted"], rel=0.10)
    assert abs(v["body_yaw_rate"]) * DEG > 0.1 and abs(v["wriggle_part"]) * DEG > 0.1
    assert v["body_yaw_rate"] * v["wriggle_part"] < 0
    assert v["yaw_rate"] == pytest.approx(v["body_yaw_rate"] + v["wriggle_part"], rel=1e-12)


def test_the_wings_yaw_couple_with_the_body_held_is_not_monotonic_and_changes_sign():
    """The oval stroke's mean yaw torque at hover's stroke (the weight's thrust), body held:
    strongest near 7.5 deg (measured -9.1e-8 N m), -1.7e-8 N m at 15 deg, positive at 17.5 deg."""
    c = {th: stroke_frequency.wings_couple(th, 1.0) for th in (2.5, 7.5, 15.0, 17.5)}
    assert c[7.5] < c[2.5] < 0 and c[7.5] < c[15.0] < 0 < c[17.5]
    assert c[15.0] == pytest.approx(-1.7e-8, rel=0.05)

"""The frequency response of any system by sine dwell on one of its unconnected inputs
(orchestrator/sine_dwell.py), against a closed form: a first-order lag stepped exactly under
held inputs; an output that does not respond is a gain of 0, and what cannot carry a sine is
refused in one line."""
import math

import numpy as np
import pytest

from helpers import cli
from wriggle.orchestrator import CosimError
from wriggle.orchestrator.sine_dwell import response
from wriggle.orchestrator.system import System

TAU, H = 0.05, 1e-3  # s


class Lag:
    """y' = (u - y) / TAU, stepped exactly for an input held over the step."""

    inputs = {"u": 0.0}
    outputs = {"y": 0.0, "still": 1.0}

    def step(self, t, h):
        self.y += (1.0 - math.exp(-h / TAU)) * (self.u - self.y)


class Source:
    outputs = {"level": 2.0}

    def step(self, t, h):
        pass


def lag():
    s = System("lag", step=H, stop_time=1.0)
    s.add("lag", Lag)
    return s


@pytest.mark.parametrize("f", [1.0, 3.0, 8.0])
def test_the_gain_of_a_first_order_lag_is_its_closed_form(f):
    """1 / (1 + i w TAU) within 1 % in gain and 1 deg in phase (the held input's half-step
    delay is 0.18 deg at 1 Hz, 1.4 deg at 8 Hz, so the phase is held to the half-step too)."""
    (got_f, gains), = response(lag(), "lag.u", ["lag.y"], [f], 0.5)
    want = 1.0 / (1.0 + 1j * 2 * math.pi * f * TAU) * np.exp(-1j * 2 * math.pi * f * H / 2)
    assert got_f == f
    assert abs(gains["lag.y"]) == pytest.approx(abs(want), rel=0.01)
    assert math.degrees(np.angle(gains["lag.y"] / want)) == pytest.approx(0.0, abs=1.0)


def test_an_output_that_does_not_respond_is_a_gain_of_zero():
    (_, gains), = response(lag(), "lag.u", ["lag.still", "lag.y"], [5.0], 0.5)
    assert gains["lag.still"] == 0j and abs(gains["lag.y"]) > 0.1


def test_what_cannot_carry_a_sine_is_refused_in_one_line():
    s = lag()
    s.add("src", Source)
    s.connect("src", "level", "lag", "u")
    with pytest.raises(CosimError, match=r"lag.u is connected \(from src.level\)"):
        response(s, "lag.u", ["lag.y"], [5.0], 0.5)
    with pytest.raises(CosimError, match="a output, not an input"):
        response(lag(), "lag.y", ["lag.y"], [5.0], 0.5)
    with pytest.raises(CosimError, match="has no variable 'nope'"):
        response(lag(), "lag.u", ["lag.nope"], [5.0], 0.5)
    with pytest.raises(CosimError, match="amplitude 0.0"):
        response(lag(), "lag.u", ["lag.y"], [5.0], 0.0)
    with pytest.raises(CosimError, match="below 50 Hz"):
        response(lag(), "lag.u", ["lag.y"], [80.0], 0.5)


@pytest.mark.slow
def test_the_command_line_measures_any_input_and_writes_its_files_with_a_zero_gain(tmp_path):
    p = cli("response", "heading", "--input", "controller.yaw_setpoint", "--amplitude", "5deg", "--output",
            "rigid_body.yaw,rigid_body.pos_z", "--frequencies", "5", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert "controller.yaw_setpoint -> rigid_body.yaw" in p.stdout
    rows = (tmp_path / "response.csv").read_text().splitlines()
    assert rows[0].startswith("frequency_Hz,controller.yaw_setpoint -> rigid_body.yaw gain") and len(rows) == 2
    assert (tmp_path / "bode.png").stat().st_size > 0
    p = cli("response", "flight-test", "--pair", "wriggle:roll=rigid_body.disturbance_x", "--frequencies", "10",
            "--out", str(tmp_path / "zero"))
    assert p.returncode == 0, p.stderr
    assert "no response at any measured frequency (gain 0; phase undefined)" in p.stdout
    assert (tmp_path / "zero" / "response.csv").read_text().splitlines()[1] == "10.0,0.0,"
    assert (tmp_path / "zero" / "bode.png").is_file()

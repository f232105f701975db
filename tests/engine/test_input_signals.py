"""Input signals as the loop plays them (input_file.Signal, plan.py, the compiled loop's ramps),
against values written here: a continuous signal interpolated linearly between its rows, the
same bits as va + w (vb - va); its first value held before its first row and its last after
its last; of two rows at one time the later taken from that time on (a jump); a held signal
stepping at the first point at or after each row's time."""
import numpy as np

from wriggle.orchestrator.input_file import Signal
from wriggle.orchestrator.master import run
from wriggle.orchestrator.system import System

H = 1e-3


class Sink:
    inputs = {"u": 0.0}
    outputs = {"seen": 0.0}

    def step(self, t, h):
        self.seen = self.u


def played(signal, stop_time=0.03):
    s = System("sink", step=H, stop_time=stop_time)
    s.add("sink", Sink)
    r = run(s, inputs={"sink.u": signal}, variables=["sink.u"])
    assert r.completed, r.error
    return r.time, r["sink.u"]


def test_a_continuous_signal_ramps_between_rows_holds_outside_them_and_jumps_where_two_rows_share_a_time():
    ta, tb = 0.0045, 0.01
    t, u = played(Signal([ta, tb, tb, 0.02], [0.5, 1.0, 3.0, 5.0], continuous=True))
    i = np.round(t / H).astype(int)
    before, ramp = i * H < ta, (i * H >= ta) & (i < 10)
    assert np.all(u[before] == 0.5)  # the first value, held (not extrapolated)
    w = (t[ramp] - ta) / (tb - ta)
    assert np.array_equal(u[ramp], 0.5 + w * (1.0 - 0.5))
    assert u[i == 10][0] == 3.0  # the later of the two rows at 0.01 s, from that point on
    after = (i > 10) & (i < 20)
    w = (t[after] - tb) / (0.02 - tb)
    assert np.array_equal(u[after], 3.0 + w * (5.0 - 3.0))
    assert np.all(u[i >= 20] == 5.0)  # the last value, held
    assert np.ptp(u) == 4.5  # (the compared signal moves)


def test_a_held_signal_steps_at_the_first_point_at_or_after_each_rows_time():
    t, u = played(Signal([0.0, 0.0042, 0.01, 0.01], [1.0, 2.0, 7.0, 9.0], continuous=False))
    i = np.round(t / H).astype(int)
    assert np.all(u[i < 5] == 1.0) and np.all(u[(i >= 5) & (i < 10)] == 2.0) and np.all(u[i >= 10] == 9.0)

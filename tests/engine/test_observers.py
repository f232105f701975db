"""Observers see every communication point once, in blocks aligned to the grid, whatever the
master's block size or how a caller splits the run: a per-block sum is the same bits every time."""
import numpy as np
import pytest

from wriggle.orchestrator import Master
from wriggle.orchestrator.observers import CHUNK, Feed, Observer
from wriggle.systems import shipped

STOP = 1.3  # 13001 points: three whole blocks and a part, the wriggle moving from 1 s on
VARIABLES = ["controller.phi_left", "rigid_body.yaw"]  # flapping from 0 s, yaw from 1 s


class Blocks(Observer):
    """Keeps each block's first point, length and a per-block float sum, as a summary would."""

    def __init__(self):
        self.blocks, self.started, self.finished, self.times = [], 0, None, []

    def variables(self, master):
        return VARIABLES

    def start(self, master):
        self.started += 1

    def observe(self, time, values):
        self.blocks.append((float(time[0]), len(time), float(np.sum(values[:, 0])), float(np.sum(values[:, 1]))))
        self.times.append(time.copy())

    def finish(self, result):
        self.finished = (result.completed, result.steps)


def _run(pieces=(STOP,), block=2048):
    s = shipped("flight")
    s.stop_time = STOP
    obs = Blocks()
    m = Master(s, observers=[obs])
    try:
        m.start(keep=False, block=block)
        for t in pieces:
            m.step_until(t)
        m.result()
    finally:
        m.close()
    return obs


@pytest.fixture(scope="module")
def reference():
    return _run()


def test_every_point_is_seen_once_in_blocks_aligned_to_the_grid(reference):
    obs = reference
    n = round(STOP / 1e-4) + 1
    assert obs.started == 1 and obs.finished == (True, n - 1)
    times = np.concatenate(obs.times)
    assert len(times) == n
    np.testing.assert_allclose(times, np.arange(n) * 1e-4, atol=1e-12)
    assert [b[1] for b in obs.blocks] == [CHUNK] * (n // CHUNK) + [n % CHUNK]
    # the summed signals move inside the blocks compared: flapping in every block, yaw in the last
    assert len({b[2] for b in obs.blocks}) == len(obs.blocks)
    assert obs.blocks[-1][3] != 0.0


@pytest.mark.parametrize("block", [7, 1000, 5000])
def test_the_blocks_do_not_depend_on_the_masters_block_size(reference, block):
    assert _run(block=block).blocks == reference.blocks


def test_the_blocks_do_not_depend_on_how_step_until_splits_the_run(reference):
    pieces = (0.0001, 0.0123, 0.4096, 0.4097, 0.8191, 1.0, 1.2345, STOP)
    assert _run(pieces=pieces).blocks == reference.blocks


def test_feed_delivers_the_same_blocks_for_any_split_of_its_rows():
    rng = np.random.default_rng(3)
    n, first = 3 * CHUNK + 123, 5 * CHUNK - 17  # a start inside a chunk: the first block is short
    rows = np.column_stack([np.arange(first, first + n) * 1e-4, rng.standard_normal((n, 2))])

    def blocks(cuts):
        got = []

        class Keep(Observer):
            def observe(self, time, values):
                got.append((time.copy(), values.copy()))
        feed = Feed([(Keep(), ["b"])], ["a", "b"])
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            feed.add(rows[lo:hi], first + lo)
        feed.flush()
        return got

    whole = blocks([0, n])
    starts = [round(t[0] / 1e-4) for t, _ in whole]
    assert starts[0] == first and all(s % CHUNK == 0 for s in starts[1:])
    assert [len(t) for t, _ in whole] == [17, CHUNK, CHUNK, CHUNK, 123 - 17]
    for _ in range(5):
        cuts = sorted({0, n, *rng.integers(1, n, size=rng.integers(1, 40)).tolist()})
        split = blocks(cuts)
        assert len(split) == len(whole)
        for (t1, v1), (t2, v2) in zip(split, whole):
            np.testing.assert_array_equal(t1, t2)
            np.testing.assert_array_equal(v1, v2)
            lo = round(t1[0] / 1e-4) - first
            np.testing.assert_array_equal(v1[:, 0], rows[lo:lo + len(t1), 2])

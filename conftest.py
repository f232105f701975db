"""Shared test fixtures: the shipped FMUs, and inputs that exercise each one.

The FMUs under test are the installed ones (``wriggle.fmu_path``), built by ``pip install .``
from this tree (``make test`` does both).
"""
import pytest

import wriggle
from wriggle.orchestrator.fmu import Fmu
from wriggle.registry import ENTRIES, MODELS

# Per FMU (fmus/registry.json's "exercise"): parameters set before initialization and input
# values that make its state move, for the FMU-independent tests of the FMI layer.
EXERCISE_PARAMETERS = {e.model: e.exercise_parameters for e in ENTRIES if e.exercise_parameters}
EXERCISE_INPUTS = {e.model: e.exercise_inputs for e in ENTRIES}


def shipped_fmus():
    """The registry's FMUs; every one must be installed."""
    missing = [m for m in MODELS if m not in wriggle.available_fmus()]
    if missing:
        raise RuntimeError(f"FMUs not installed: {', '.join(missing)}; build the package first (make test does)")
    return list(MODELS)


@pytest.fixture(params=shipped_fmus())
def fmu_name(request):
    return request.param


@pytest.fixture
def open_fmu():
    """open_fmu(name, **kw) -> Fmu, closed after the test."""
    opened = []

    def _open(name, **kw):
        f = Fmu(wriggle.fmu_path(name), **kw)
        opened.append(f)
        return f

    yield _open
    for f in opened:
        f.close()


def exercised(open_fmu, name, steps=0, h=1e-4, **kw):
    """An initialized FMU with EXERCISE_PARAMETERS and EXERCISE_INPUTS set before initialization
    (as the Python module's tests set them: a model whose initial state samples its inputs,
    the Sensors' history, then starts from the same values), stepped ``steps`` times."""
    f = open_fmu(name, **kw)
    f.initialize(**EXERCISE_PARAMETERS.get(name, {}), **EXERCISE_INPUTS.get(name, {}))
    for _ in range(steps):
        f.step(h)
    return f

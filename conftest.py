"""Shared test fixtures: the shipped FMUs, and inputs that exercise each one.

The FMUs under test are the installed ones (``wriggle.fmu_path``), built by ``pip install .``
from this tree (``make test`` does both).
"""
import pytest

import wriggle
from wriggle.orchestrator.fmu import Fmu

# Per FMU: input values that make its state move (used by the FMU-independent tests of the
# FMI layer, e.g. state round trips). A new FMU adds its entry here.
EXERCISE_INPUTS = {
    "RigidBody": {"torque_x": 2e-7, "torque_y": -1e-7, "torque_z": 3e-8, "force_z": 9e-4, "force_x": 1e-5},
    # wings at rest (inputs held constant are then consistent with the model's Taylor
    # extrapolation of the stroke within a step); the pitch swings from EXERCISE_PARAMETERS
    "WingAeroQuasiSteady": {"phi_left": 0.1, "theta_left": 0.05, "phi_right": -0.2, "theta_right": 0.1},
    "WingAeroStrokeAveraged": {"Phi": 0.55, "Phi_delta": 0.1, "Phi_m": -0.05},
    # a tilted, drifting, rotating body: every loop of the flight mode acts
    # noisy, sampled and delayed (EXERCISE_PARAMETERS): the history and the gyro's bias move
    "Sensors": {"true_roll": 0.1, "true_pitch": -0.05, "true_yaw": 0.3, "true_omega_z": 0.5, "true_pos_x": 0.002,
                "true_vel_y": 0.01},
    "FlightController": {"roll": 0.05, "pitch": -0.03, "yaw": 0.4, "omega_x": 1.0, "omega_y": -0.5,
                         "omega_z": 0.2, "pos_x": 0.003, "pos_y": -0.002, "pos_z": 0.001, "vel_x": 0.01},
}

# Per FMU: parameters set before initialization by the same tests.
EXERCISE_PARAMETERS = {
    "WingAeroQuasiSteady": {"psi0_left": 0.6, "psi0_right": -0.4},
    "Sensors": {"mocap_period": 2e-4, "mocap_latency": 4e-4, "angle_noise": 0.01, "position_noise": 1e-4,
                "gyro_period": 1e-4, "gyro_noise": 0.01, "gyro_bias_walk": 1e-3},
}


def shipped_fmus():
    names = wriggle.available_fmus()
    if not names:
        raise RuntimeError("no FMUs installed: build the package first (make test does)")
    return names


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

"""The rules by which the shipped systems derive parameters from others (Derivation, in the
engine's sense), registered by name when this module is imported: the SSPs this project
writes name them, so whatever reads those SSPs (the CLI, a sweep's workers) imports this
module first."""
from __future__ import annotations

import math

from wriggle.orchestrator.system import Derivation, register_derivation

ZERO_MEAN_WRIGGLE_START = "zero-mean-wriggle-start"
WING_ROOT_AT_BODY = "wing-root-at-body"


def _zero_mean_start(value):
    """The kinematic wriggle's zero-mean solution for the controller's torque mode, eq. (1)
    with tau = T0 [s sin(w t), sin(w t + delta)] on an isotropic body wriggling from t = 0:
    w(0) = -[s T0 / (J1 w), T0 cos(delta) / (J2 w)], pitch(0) = -T0 sin(delta) / (J2 w^2), so
    that rates and angles oscillate about zero (Fig. 3) instead of drifting. A wriggle that
    starts later starts from rest."""
    F = float(value("controller.wriggle_frequency"))
    w = 2 * math.pi * F
    T0 = float(value("controller.wriggle_torque_amplitude"))
    sc = float(value("controller.wriggle_roll_torque_scale"))
    d = float(value("controller.wriggle_phase")) + float(value("controller.wriggle_phase_offset"))
    J1, J2 = float(value("rigid_body.J1")), float(value("rigid_body.J2"))
    if w <= 0 or float(value("controller.wriggle_start_time")) > 0.0:
        # no wriggle, or one that starts later: the body starts at rest (a state at the wriggle's
        # start cannot be set from here)
        return {"rigid_body.omega0_x": 0.0, "rigid_body.omega0_y": 0.0, "rigid_body.pitch0": 0.0}
    return {"rigid_body.omega0_x": -sc * T0 / (J1 * w), "rigid_body.omega0_y": -T0 * math.cos(d) / (J2 * w),
            "rigid_body.pitch0": -T0 * math.sin(d) / (J2 * w * w)}


for _rule in (
    Derivation(ZERO_MEAN_WRIGGLE_START,
               ("controller.wriggle_frequency", "controller.wriggle_torque_amplitude",
                "controller.wriggle_roll_torque_scale", "controller.wriggle_phase", "controller.wriggle_phase_offset",
                "controller.wriggle_start_time", "rigid_body.J1", "rigid_body.J2"),
               ("rigid_body.omega0_x", "rigid_body.omega0_y", "rigid_body.pitch0"), _zero_mean_start,
               _zero_mean_start.__doc__),
    Derivation(WING_ROOT_AT_BODY, ("rigid_body.r_w_z",), ("wing_aero.root_z",),
               lambda value: {"wing_aero.root_z": float(value("rigid_body.r_w_z"))},
               "the wings' root height above the CM is the body's r_w_z (one geometry, two models; "
               "skipped where the wing model has no root_z)"),
):
    register_derivation(_rule)

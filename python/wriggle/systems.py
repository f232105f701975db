"""The shipped systems built from the catalogue (wriggle.catalogue: one entry and its SSP
parameter sets per system): the wirings its entries name, each of which only connects
components, and ``shipped(name)``, a fresh copy of one; every command and study starts from
these.

The closed-loop systems wire ``controller -> wing_aero -> rigid_body -> controller`` (the port
groups of fmus/registry.json); the heading systems put ``sensors`` between the body and the
controller."""
from __future__ import annotations

from . import catalogue
from .derivations import WING_ROOT_AT_BODY
from wriggle.errors import WriggleError
from wriggle.orchestrator.errors import alternatives
from wriggle.orchestrator.ssp import apply_parameter_set
from wriggle.orchestrator.system import System
from .registry import FMI_VERSIONS, PORTS, fmu_path

BODY_STATE = PORTS["body_state"]    # the body's attitude, rates, position and velocity (to the controller)
KINEMATICS = PORTS["kinematics"]    # the wing kinematics (controller to wings)
LOADS = PORTS["loads"]              # the wings' forces and torques on the body
BODY_MOTION = PORTS["body_motion"]  # the body's rates and velocity that the wings feel
# the command level: a control law's outputs -> the drive's inputs
COMMANDS = {"thrust_cmd": "thrust_command", "torque_cmd_x": "torque_command_x", "torque_cmd_y": "torque_command_y"}


def _closed_loop(s, fmus, coupled=False):
    """controller -> wing_aero -> rigid_body -> controller; coupled: the wings also feel the
    body's motion (rigid_body's rates, velocity and accelerations to wing_aero)."""
    for name in ("controller", "wing_aero", "rigid_body"):
        s.add(name, fmus[name])
    s.connect_all("controller", "wing_aero", KINEMATICS)
    s.connect_all("wing_aero", "rigid_body", LOADS)
    s.connect_all("rigid_body", "controller", BODY_STATE)
    if coupled:
        s.connect_all("rigid_body", "wing_aero", BODY_MOTION)
    s.add_derivation(WING_ROOT_AT_BODY)


def _with_sensors(s, fmus):
    """Puts the ``sensors`` component (a pass-through until its parameters say otherwise)
    between rigid_body and controller: rigid_body -> sensors -> controller."""
    s.connections = [k for k in s.connections if not (k.src == "rigid_body" and k.dst == "controller")]
    s.add("sensors", fmus["sensors"])
    for name in BODY_STATE:
        s.connect("rigid_body", name, "sensors", f"true_{name}")
        s.connect("sensors", name, "controller", name)


def _torque_on_body(s, fmus):
    """controller's roll and pitch torques straight onto the body, the body's state back."""
    s.add("controller", fmus["controller"])
    s.add("rigid_body", fmus["rigid_body"])
    s.connect("controller", "torque_cmd_x", "rigid_body", "torque_x")
    s.connect("controller", "torque_cmd_y", "rigid_body", "torque_y")
    s.connect_all("rigid_body", "controller", BODY_STATE)


def _wings_alone(s, fmus):
    """controller -> wing_aero, the wings on a body at rest."""
    s.add("controller", fmus["controller"])
    s.add("wing_aero", fmus["wing_aero"])
    s.connect_all("controller", "wing_aero", KINEMATICS)


def _commands(s, fmus):
    """controller -> drive -> wing_aero -> rigid_body -> controller, the wings feeling the body:
    the control law's thrust and torque commands (COMMANDS) into the drive's inputs."""
    _closed_loop(s, fmus, coupled=True)
    s.connections = [k for k in s.connections if k.src != "controller"]
    s.add("drive", fmus["drive"])
    for src, dst in COMMANDS.items():
        s.connect("controller", src, "drive", dst)
    s.connect_all("drive", "wing_aero", KINEMATICS)
    # the drive is a FlightController, whose body-state inputs its drive mode does not read: fed
    # the body's state, they are no open inputs of the plant exported without the controller
    s.connect_all("rigid_body", "drive", BODY_STATE)


def _coupled(s, fmus):
    _closed_loop(s, fmus, coupled=True)


def _coupled_sensed(s, fmus):
    _closed_loop(s, fmus, coupled=True)
    _with_sensors(s, fmus)


# The wirings the catalogue's entries name: each only adds and connects components.
WIRINGS = {"torque-on-body": _torque_on_body, "wings-alone": _wings_alone, "closed-loop": _closed_loop,
           "closed-loop-coupled": _coupled, "closed-loop-coupled-sensed": _coupled_sensed, "commands": _commands}


def build(entry, fmi_version=2):
    """The system of a catalogue entry: its wiring of its FMUs, its parameter sets in order, its
    calibrated values, its derivations and its stop time."""
    from ._models import calibration

    wiring = WIRINGS.get(entry.wiring)
    if wiring is None:
        raise WriggleError(f"system {entry.name}: no wiring {entry.wiring!r}; {alternatives(entry.wiring, WIRINGS, 'wirings')}")
    s = System(entry.name, description=entry.description, stop_time=entry.stop_time)
    wiring(s, {inst: fmu_path(model, fmi_version) for inst, model in entry.fmus.items()})
    for out in entry.disconnect:
        inst, _, var = out.partition(".")
        kept = [k for k in s.connections if not (k.src == inst and k.src_var == var)]
        if len(kept) == len(s.connections):
            raise WriggleError(f"system {entry.name}: disconnect {out}: the wiring {entry.wiring} does not connect it")
        s.connections = kept
    for f in entry.parameters:
        apply_parameter_set(s, catalogue.path(f))
    for key, constant in entry.calibrated.items():
        s.set(key, calibration[constant])
    for rule in entry.derivations:
        s.add_derivation(rule)
    s.stop_time = entry.stop_time
    s.metrics = [m for m in entry.metrics if ":" in m]  # named metrics; the others are the wriggle summary's
    return s


SHIPPED = catalogue.SHIPPED  # the shipped systems' names; catalogue.NAMES adds the variants


def shipped(name, fmi_version=2):
    """A fresh copy of a system of the catalogue by name (a shipped system or a variant).
    ``fmi_version=3``: the same system of the FMI 3.0 FMUs (the same models and numbers)."""
    if fmi_version not in FMI_VERSIONS:
        raise WriggleError(f"FMI version {fmi_version!r}: the shipped FMUs are FMI 2 and FMI 3")
    s = build(catalogue.entry(name), fmi_version)
    s.mark_described()
    return s


def use_fmi_version(system, fmi_version, components=None):
    """Swaps the shipped FMUs of ``components`` (default: all) for their FMI ``fmi_version``
    versions, keeping connections and parameters; a component of another FMU is refused."""
    if fmi_version not in FMI_VERSIONS:
        raise WriggleError(f"FMI version {fmi_version!r}: the shipped FMUs are FMI 2 and FMI 3")
    for name in components or list(system.components):
        comp = system.component(name)
        try:
            shipped_as = {fmu_path(comp.fmu.stem, v).resolve() for v in FMI_VERSIONS}
        except FileNotFoundError:
            shipped_as = set()
        if comp.fmu.resolve() not in shipped_as:
            raise WriggleError(f"component {name}: {comp.fmu} is not a shipped FMU, so it has no FMI "
                               f"{fmi_version} version here")
        system.swap(name, fmu_path(comp.fmu.stem, fmi_version))
    return system

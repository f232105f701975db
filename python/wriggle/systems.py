"""The shipped systems: the paper's experiments as co-simulation systems of this project's
FMUs, their tuned settings (each with its source) and the rules that derive parameters from
others. ``shipped(name)`` gives a fresh copy of one (``SHIPPED`` lists them); every command and
study starts from these.

The closed-loop systems wire ``controller -> wing_aero -> rigid_body -> controller`` (the port
groups of fmus/registry.json); the heading systems put ``sensors`` between the body and the
controller."""
from __future__ import annotations

import math

from .derivations import WING_ROOT_AT_BODY, ZERO_MEAN_WRIGGLE_START
from wriggle.orchestrator.errors import WriggleError
from wriggle.orchestrator.system import System
from wriggle.orchestrator.units import RAD_PER_DEG
from .registry import FMI_VERSIONS, PORTS, fmu_path

BODY_STATE = PORTS["body_state"]    # the body's attitude, rates, position and velocity (to the controller)
KINEMATICS = PORTS["kinematics"]    # the wing kinematics (controller to wings)
LOADS = PORTS["loads"]              # the wings' forces and torques on the body
BODY_MOTION = PORTS["body_motion"]  # the body's rates and velocity that the wings feel
# the command level: a control law's outputs -> the drive's inputs
COMMANDS = {"thrust_cmd": "thrust_command", "torque_cmd_x": "torque_command_x", "torque_cmd_y": "torque_command_y"}


def _first_paragraph(doc):
    return " ".join(doc.split("\n\n")[0].split())





def _three(name, aero, description, coupled=False):
    """controller -> wing_aero -> rigid_body -> controller. coupled: the wings also feel the
    body's motion (rigid_body's rates and velocity to wing_aero), and since they then supply the
    damping, the body's own stand-ins for it are zero (RigidBody.b_w, eq. (8)'s drag, and
    yaw_damping): nothing is counted twice."""
    s = System(name, description=description)
    s.add("controller", fmu_path("FlightController"))
    s.add("wing_aero", fmu_path(aero))
    s.add("rigid_body", fmu_path("RigidBody"))
    s.connect_all("controller", "wing_aero", KINEMATICS)
    s.connect_all("wing_aero", "rigid_body", LOADS)
    s.connect_all("rigid_body", "controller", BODY_STATE)
    if coupled:
        s.connect_all("rigid_body", "wing_aero", BODY_MOTION)
        s.set("rigid_body.b_w", 0.0)
        s.set("rigid_body.yaw_damping", 0.0)
    s.add_derivation(WING_ROOT_AT_BODY)
    return s


def kinematics():
    """Sec. II, Fig. 3: the kinematic model (isotropic inertia, no drag, no gravity) driven by the
    torque of eq. (1) from the controller's torque mode, 1000 deg/s at F = 120 Hz, delta = 90 deg,
    0.5 s (60 cycles).

    Any isotropic J = j I makes w x (J w) vanish, so it is the paper's J = I model with the torque
    scaled by j; j = J1 of Table I keeps the torques physical. The body starts on the zero-mean
    solution (derived: rigid_body.omega0_x, omega0_y and pitch0 follow wriggle_frequency,
    wriggle_phase, wriggle_torque_amplitude and wriggle_roll_torque_scale)."""
    F, W, delta, j = 120.0, 1000 * RAD_PER_DEG, 90 * RAD_PER_DEG, 1.42e-9
    s = System("kinematics", description=_first_paragraph(kinematics.__doc__), stop_time=0.5)
    s.add("controller", fmu_path("FlightController"))
    s.add("rigid_body", fmu_path("RigidBody"))
    s.connect("controller", "torque_cmd_x", "rigid_body", "torque_x")
    s.connect("controller", "torque_cmd_y", "rigid_body", "torque_y")
    s.connect_all("rigid_body", "controller", BODY_STATE)
    for k, v in dict(mode=1, k_d=0.0, torque_limit=1e-3, wriggle_frequency=F, wriggle_phase=delta,
                     wriggle_torque_amplitude=j * W * 2 * math.pi * F).items():
        s.set(f"controller.{k}", v)
    for k, v in dict(J1=j, J2=j, J3=j, b_w=0.0, g=0.0).items():
        s.set(f"rigid_body.{k}", v)
    s.add_derivation(ZERO_MEAN_WRIGGLE_START)
    return s


def wingbeat():
    """Sec. III, Figs. 5-6: the quasi-steady wings alone under the controller's flapping mode at
    the hover amplitude (eq. (6) inverted for the weight), flat stroke; 12 wingbeats at 120 Hz
    from rest (the passive pitch settles in about 9). Oval strokes: --set
    controller.deviation_amplitude=<rad>."""
    s = System("wingbeat", description=_first_paragraph(wingbeat.__doc__), stop_time=0.1)
    s.add("controller", fmu_path("FlightController"))
    s.add("wing_aero", fmu_path("WingAeroQuasiSteady"))
    s.connect_all("controller", "wing_aero", KINEMATICS)
    s.set("controller.mode", 2)
    return s


def stroke_frequency():
    """Sec. IV-A, Fig. 7: wriggling at the flapping frequency, oval deviation 15 deg, quasi-steady
    wings, the damping -k_d w through the kinematics (stroke_frequency.METHODS["torque"] applies
    it to the body, as the paper writes it), 3 s, at hover. As in the paper, the
    body is driven by the wings' roll and pitch torques (the torques its Fig. 5 plots): the
    wings' yaw torque is not connected, and yaw is damped by the wings' flapping counter-torque
    (rigid_body.yaw_damping, the estimate of fmus/wing_aero/calibration.md; the paper's body has
    none and this model's oval stroke adds a mean yaw torque of its own, which would otherwise
    run away).

    It carries its hover (STROKE_FREQUENCY_HOVER: a start on the wingbeat's periodic motion and
    the trimmed controller.flapping_thrust, wriggle.hover); a run with other settings is not at
    hover, and ``wriggle run`` says so; ``wriggle reproduce`` trims every run of its own."""
    from ._models import calibration

    s = _three("stroke-frequency", "WingAeroQuasiSteady", _first_paragraph(stroke_frequency.__doc__))
    s.connections = [k for k in s.connections if not (k.src == "wing_aero" and k.src_var == "torque_z")]
    s.set("controller.mode", 2)
    s.set("controller.deviation_amplitude", 15 * RAD_PER_DEG)
    s.set("rigid_body.yaw_damping", calibration["yaw_damping"])
    for key, value in STROKE_FREQUENCY_HOVER.items():
        s.set(key, value)
    s.stop_time = 3.0
    return s


# N m s/rad [paper, Sec. IV: "an additional feedback torque was added to the simulation,
# tau_c = -k_d w", on the body]
PAPER_K_D = 1.5e-7

# The stroke-frequency system's hover at its own settings (wriggle.hover.hover: the wings' pitch
# and the body's start on the periodic wingbeat, the thrust for which the body neither climbs nor
# sinks): measured by `python -m wriggle.hover stroke-frequency`, held to a fresh trim by
# tests/robot/test_hover.py.
STROKE_FREQUENCY_HOVER = {
    'controller.flapping_thrust': 0.9975857844788261,
    'wing_aero.psi0_left': -0.4852978294829181,
    'wing_aero.dpsi0_left': -454.84688193603176,
    'wing_aero.psi0_right': -0.29620344750977723,
    'wing_aero.dpsi0_right': -876.8418792842318,
    'rigid_body.roll0': 0.0016645756596925748,
    'rigid_body.pitch0': 0.003260017087847033,
    'rigid_body.omega0_x': -1.9996728036020421,
    'rigid_body.omega0_y': -13.548533547974845,
    'rigid_body.vel0_x': -0.03981711038100261,
    'rigid_body.vel0_y': 0.00506202688548368,
    'rigid_body.vel0_z': -0.007576574570061265,
    'rigid_body.omega0_z': 0.019919788937175505,
}
CARRIES_HOVER = {"stroke-frequency": "wriggle reproduce --part fig7"}  # and what re-trims it


def stroke_averaged():
    """Sec. IV-B, Fig. 8: stroke-averaged torques of eq. (1), T0 = 0.5 uN m at F = 10 Hz, through
    eq. (6), and the paper's simulation feedback torque tau_c = -k_d w, k_d = 1.5e-7 N m s/rad,
    on all three axes of the body (rigid_body.k_d; the controller adds none), 3 s."""
    s = _three("stroke-averaged", "WingAeroStrokeAveraged", _first_paragraph(stroke_averaged.__doc__))
    s.set("controller.mode", 1)
    s.set("controller.k_d", 0.0)
    s.set("controller.wriggle_frequency", 10.0)
    s.set("controller.wriggle_torque_amplitude", 0.5e-6)
    s.set("rigid_body.k_d", PAPER_K_D)
    s.stop_time = 3.0
    return s


def flight():
    """Sec. V, Fig. 9 with the shipped defaults: closed-loop flight (Fuller 2014 gains), 10 deg
    roll and pitch setpoint oscillations at 10 Hz from 1 s to 4 s, pitch leading by 90 deg
    (right turn), stroke-averaged wings that feel the body (their damping of its rates and
    velocity replaces the body's eq. (8) drag, b_w = 0), ideal drive. Quasi-steady wings:
    --swap wing_aero=WingAeroQuasiSteady --set controller.actuator=piezo."""
    s = _three("flight", "WingAeroStrokeAveraged", _first_paragraph(flight.__doc__), coupled=True)
    s.set("controller.mode", 3)
    s.set("controller.wriggle_start_time", 1.0)
    s.set("controller.wriggle_stop_time", 4.0)
    s.stop_time = 4.5
    return s


def flight_commands():
    """Sec. V, Fig. 9 at the command level: the flight system with its control law and its drive
    as two components, controller -> drive -> wing_aero -> rigid_body -> controller. The
    controller (FlightController, flight mode) reads the body's state and commands thrust and
    roll and pitch torques (thrust_cmd, torque_cmd_x, torque_cmd_y); the drive (FlightController,
    drive mode) turns them into wing kinematics by eq. (6) inverted, the stroke and the piezo
    drive. A controller of one's own takes the controller place with those inputs and outputs
    (--swap controller=<its FMU>). The drive samples the commands one control period after the
    controller gives them."""
    s = _three("flight-commands", "WingAeroStrokeAveraged", _first_paragraph(flight_commands.__doc__), coupled=True)
    s.connections = [k for k in s.connections if k.src != "controller"]
    s.add("drive", fmu_path("FlightController"))
    for src, dst in COMMANDS.items():
        s.connect("controller", src, "drive", dst)
    s.connect_all("drive", "wing_aero", KINEMATICS)
    s.set("controller.mode", 3)
    s.set("drive.mode", 5)
    s.set("controller.wriggle_start_time", 1.0)
    s.set("controller.wriggle_stop_time", 4.0)
    s.stop_time = 4.5
    return s


# The flight-test configuration's estimates (documented in flight_test()'s docstring).
FLIGHT_TEST_KD_ATTITUDE = 6.4e-8     # N m s/rad
FLIGHT_TEST_ROLL_RATE_SCALE = 0.15   # the wings' own roll damping adds to it
# Measured: the phase the two attitude loops add between the setpoints and the achieved
# angles at 10 Hz in this configuration, undone (`wriggle flight` prints the achieved phase;
# tests/robot/test_reproduce.py checks that the turns stay within 2 deg of +-90).
FLIGHT_TEST_PHASE_OFFSET_RAD = -38.77 * RAD_PER_DEG
# The same configuration with the quasi-steady wings and the piezo drive (wriggle.flight.system
# with aero="quasi-steady"): the roll rate loop needs its full gain there (x 0.15 drifts 0.8 m
# from hover: the drive's second-order lag with the blade-element wings leaves the lowered roll
# loop unstable), and its loops add another phase at 10 Hz; measured the same way.
FLIGHT_TEST_QS_SETTINGS = {"controller.kd_attitude": 5.5e-8, "controller.roll_rate_gain_scale": 1.0,
                           "controller.wriggle_phase_offset": -9.7 * RAD_PER_DEG}


def flight_test():
    """Sec. V, Figs. 9-10, the configuration standing in for the paper's flight tests: the flight
    system (stroke-averaged wings that feel the body, so the wings' flapping counter-torque
    damps yaw and nothing is hand-set) with attitude rate gains lowered so that the loop has
    the robot's resonance near 10 Hz, roll more than pitch (kd_attitude 6.4e-8 N m s/rad,
    roll_rate_gain_scale 0.15; estimates): 10 deg setpoints give about 20 deg of roll and 10
    of pitch. controller.wriggle_phase_offset compensates the phase the two loops add at 10 Hz
    (-38.77 deg, measured), so that wriggle_phase = +90 deg (right turn, the default) or -90 deg
    (left) is achieved."""
    s = flight()
    s.name = "flight-test"
    s.description = _first_paragraph(flight_test.__doc__)
    s.set("controller.kd_attitude", FLIGHT_TEST_KD_ATTITUDE)
    s.set("controller.roll_rate_gain_scale", FLIGHT_TEST_ROLL_RATE_SCALE)
    s.set("controller.wriggle_phase_offset", FLIGHT_TEST_PHASE_OFFSET_RAD)
    return s


# The mean yaw rates of the full wriggle (10 deg setpoints at 10 Hz) in the flight-test
# configuration, the heading loop's rate limit and its map from rate to wriggle amplitude.
# Measured, the mean of |left| and |right|: `wriggle flight --configuration flight-test` (stroke-
# averaged wings: +109.6 / -109.6 deg/s) and the same with `--aero quasi-steady` (+71.0 / -71.0).
# The robot configuration's likewise: `wriggle flight --configuration robot` (+85.3 / -91.8 deg/s).
ROBOT_RATE_MAX_DEG_S = 88.5
HEADING_RATE_MAX = {"stroke-averaged": 109.6 * RAD_PER_DEG, "quasi-steady": 71.0 * RAD_PER_DEG,
                    "robot": ROBOT_RATE_MAX_DEG_S * RAD_PER_DEG}
HEADING_STEP = 90 * RAD_PER_DEG      # the shipped heading systems' step: +90 deg ...
HEADING_START = 0.5          # s: ... after half a second of hover


# Realistic sensing for the heading systems' Sensors component (estimates for a motion-capture
# arena and a MEMS rate gyro, fmus/sensors/README.md); the shipped default is ideal (a pass-through).
REALISTIC_SENSING = {"sensors.mocap_period": 2e-3, "sensors.mocap_latency": 2e-3, "sensors.angle_noise": 0.5 * RAD_PER_DEG,
                     "sensors.position_noise": 1e-4, "sensors.velocity_noise": 5e-3, "sensors.gyro_period": 1e-3,
                     "sensors.gyro_noise": 0.01, "sensors.gyro_bias_walk": 1e-3}
# The paper's robot had no sensor on board: its flights read the cameras alone (Sec. V). The
# same motion capture, with the body rates from the cameras' attitude, differenced between
# samples and low-passed at 20 Hz [est: passes the 10 Hz wriggle (17 deg of lag there), takes
# the wingbeat's 120 Hz rocking down 6x and the differenced camera noise (6 rad/s rms raw) to
# about 2 rad/s].
MOTION_CAPTURE_SENSING = {**{k: v for k, v in REALISTIC_SENSING.items() if not k.startswith("sensors.gyro")},
                          "sensors.rate_source": 2, "sensors.rate_filter_frequency": 20.0}
# Every parameter of the Sensors model that its pass-through needs at zero (all but the seed);
# each preset of SENSING sets them all, so one applied over another leaves nothing of the first.
IDEAL_SENSING = {**{k: 0.0 for k in REALISTIC_SENSING}, **{f"sensors.gyro_bias0_{a}": 0.0 for a in "xyz"},
                 "sensors.rate_source": 1, "sensors.rate_filter_frequency": 0.0}
SENSING = {name: {**IDEAL_SENSING, **preset} for name, preset in
           (("ideal", {}), ("realistic", REALISTIC_SENSING), ("motion-capture", MOTION_CAPTURE_SENSING))}


def with_sensors(s):
    """Puts a Sensors component (instance ``sensors``, a pass-through until its parameters say
    otherwise) between rigid_body and controller: rigid_body -> sensors -> controller."""
    s.connections = [k for k in s.connections if not (k.src == "rigid_body" and k.dst == "controller")]
    s.add("sensors", fmu_path("Sensors"))
    for name in BODY_STATE:
        s.connect("rigid_body", name, "sensors", f"true_{name}")
        s.connect("sensors", name, "controller", name)
    return s


def _heading(s, aero):
    if "sensors" not in s.components:
        with_sensors(s)
    s.set("controller.mode", 4)
    s.set("controller.yaw_setpoint", HEADING_STEP)
    s.set("controller.heading_rate_max", HEADING_RATE_MAX[aero])
    s.set("controller.wriggle_start_time", HEADING_START)
    s.set("controller.wriggle_stop_time", 1e6)
    s.stop_time = 4.0
    return s


def heading():
    """Heading regulation: the flight-test configuration (stroke-averaged wings that feel the
    body) with the controller in heading mode: after 0.5 s of hover the heading loop turns the
    robot to yaw_setpoint (+90 deg) by wriggling, and holds it (controller.heading_*; an input,
    so a master or a script can move it in time). The controller reads the body through a
    Sensors component, ideal by default (REALISTIC_SENSING: motion capture and a gyro)."""
    s = flight_test()
    s.name = "heading"
    s.description = _first_paragraph(heading.__doc__)
    return _heading(s, "stroke-averaged")


def heading_quasi_steady():
    """Heading regulation with the quasi-steady wings and the piezo drive: the heading system with
    wing_aero = WingAeroQuasiSteady, controller.actuator = piezo and the flight-test gains of the
    quasi-steady wings (FLIGHT_TEST_QS_SETTINGS)."""
    s = flight_test()
    s.name = "heading-quasi-steady"
    s.description = _first_paragraph(heading_quasi_steady.__doc__)
    s.swap("wing_aero", fmu_path("WingAeroQuasiSteady"))
    s.set("controller.actuator", 2)
    for key, value in FLIGHT_TEST_QS_SETTINGS.items():
        s.set(key, value)
    return _heading(s, "quasi-steady")


# The robot configuration: the paper's flights as its robot flew them, with nothing hand-set to
# make the resonance. Quasi-steady wings with their mass on the body (wing_inertia included),
# the piezo drive of the paper's ref. [20], the cameras alone (MOTION_CAPTURE_SENSING) and the
# published controller structure with one rate gain for both axes. The loop's resonance near
# 10 Hz follows from the rate filter's and the cameras' lag and the drive: roll acts through
# the stroke amplitude, whose envelope the resonant drive passes with a lag, pitch through
# the stroke's mean, which it passes nearly at once; with an ideal drive the same gains make
# pitch the larger (measured: tests/robot/test_robot_flight.py).
ROBOT_SETTINGS = {
    "controller.actuator": 2,
    "wing_aero.wing_inertia": 2,
    # N m s/rad [est: with the 20 Hz rate filter and the 4 ms of camera lag, it places the
    # attitude loop's resonance at the wriggle's 10 Hz; with the Fuller 2014 gain 2e-7 a
    # filter of 8 Hz gives 20.6 deg of roll but 7.8 of pitch and a heading that never settles,
    # 7 Hz 39 deg with the turn reversed (measured in a scan of the filter)]
    "controller.kd_attitude": 9e-8,
    # N m [the kinematic limits bind instead: Phi_delta_max at the hover amplitude gives 3.7e-6
    # of roll torque, which 20 deg of roll at 10 Hz needs ~2e-6 of]
    "controller.torque_limit": 4e-6,
    # Measured: the phase the loops add between the setpoints and the achieved angles at 10 Hz,
    # undone (`wriggle flight --configuration robot` prints the achieved phase).
    "controller.wriggle_phase_offset": -52.0 * RAD_PER_DEG,
}


def flight_robot():
    """Sec. V, Figs. 9-10, as the paper's robot flew: the flight system with quasi-steady wings
    whose mass acts on the body, the piezo drive, the controller reading motion capture alone
    (500 Hz, 2 ms latency, noise; body rates from the differenced attitude, low-passed at
    20 Hz) and one rate gain for roll and pitch (kd_attitude 9e-8 N m s/rad, est.). The
    resonance near 10 Hz that makes roll larger than pitch follows from that loop: its lags
    and the drive, which passes the stroke amplitude's changes (roll) later than the stroke's
    mean (pitch). wriggle.systems.ROBOT_SETTINGS and MOTION_CAPTURE_SENSING give each
    setting's source."""
    s = flight()
    s.name = "flight-robot"
    s.description = _first_paragraph(flight_robot.__doc__)
    s.swap("wing_aero", fmu_path("WingAeroQuasiSteady"))
    with_sensors(s)
    for key, value in {**ROBOT_SETTINGS, **MOTION_CAPTURE_SENSING}.items():
        s.set(key, value)
    return s


def heading_robot():
    """Heading regulation as the paper's robot would fly it: the flight-robot system
    (quasi-steady wings with their mass, piezo drive, motion capture alone) with the controller
    in heading mode, turning to yaw_setpoint (+90 deg) after 0.5 s of hover and holding it."""
    s = flight_robot()
    s.name = "heading-robot"
    s.description = _first_paragraph(heading_robot.__doc__)
    _heading(s, "robot")
    return s


SHIPPED = {"kinematics": kinematics, "wingbeat": wingbeat, "stroke-frequency": stroke_frequency,
           "stroke-averaged": stroke_averaged, "flight": flight, "flight-test": flight_test, "heading": heading,
           "heading-quasi-steady": heading_quasi_steady, "flight-robot": flight_robot, "heading-robot": heading_robot,
           "flight-commands": flight_commands}


def shipped(name, fmi_version=2):
    """A fresh copy of a shipped system by name (SHIPPED lists them); build_<name> in this module.
    ``fmi_version=3``: the same system of the FMI 3.0 FMUs (the same models and numbers)."""
    f = SHIPPED.get(name)
    if f is None:
        raise WriggleError(f"no shipped system {name!r}; shipped: {', '.join(SHIPPED)}")
    s = f()
    if fmi_version != 2:
        use_fmi_version(s, fmi_version)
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

"""A co-simulation system as data: components (FMU instances), connections between their
ports, parameter values, and the default experiment. Built in code, read from SSP, written to
SSP; checked against the FMUs' model descriptions so that a wrong name fails early with a
message naming the thing and what would be right."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path


DEG = math.pi / 180.0


class WriggleError(ValueError):
    """A system, connection, parameter, swap, file or option that does not fit: the message names
    the thing and what would be right. (Named so as not to shadow Python's builtin SystemError.)"""


@dataclass
class Component:
    name: str
    fmu: Path

    def __post_init__(self):
        self.fmu = Path(self.fmu)
        self._md = None

    @property
    def md(self):
        """The FMU's model description (fmpy), read once."""
        if self._md is None:
            if not self.fmu.is_file():
                raise WriggleError(f"component {self.name}: FMU file not found: {self.fmu}")
            try:
                from .fmu import read_md  # (here: fmu imports files, which imports this module)

                self._md = read_md(self.fmu)
            except Exception as exc:
                raise WriggleError(f"component {self.name}: {self.fmu} is not a readable FMU ({exc})") from None
            if self._md.coSimulation is None:
                raise WriggleError(f"component {self.name}: {self.fmu.name} is not a co-simulation FMU")
        return self._md

    @property
    def variables(self):
        """{name: fmpy ScalarVariable} of the FMU."""
        return {v.name: v for v in self.md.modelVariables}

    def variable(self, name, what="variable"):
        """The named variable; WriggleError naming the ones there are if it does not exist."""
        v = self.variables.get(name)
        if v is None:
            raise WriggleError(f"{self.name} ({self.fmu.name}) has no {what} {name!r}; it has: "
                              + ", ".join(sorted(self.variables)))
        return v

    @property
    def choices(self):
        """{variable: {name: value}}: the named values of Integer variables, from the FMU's
        wriggle VendorAnnotations (the portable form of an enumeration); FMI Enumeration
        variables carry theirs in their declared type instead."""
        if getattr(self, "_choices", None) is None:
            self._choices = read_choices(self.fmu)
        return self._choices

    def ports(self, causality):
        """Names of the variables of a causality (input, output, parameter)."""
        return [v.name for v in self.md.modelVariables if v.causality == causality]


@dataclass(frozen=True)
class Connection:
    src: str
    src_var: str
    dst: str
    dst_var: str

    def __str__(self):
        return f"{self.src}.{self.src_var} -> {self.dst}.{self.dst_var}"


@dataclass
class System:
    name: str
    components: dict = field(default_factory=dict)    # name -> Component, in insertion order
    connections: list = field(default_factory=list)   # [Connection]
    parameters: dict = field(default_factory=dict)    # name -> {variable: value}
    start_time: float = 0.0
    stop_time: float = 1.0
    step: float = 1e-4
    description: str = ""
    derived: list = field(default_factory=list)       # names of DERIVATIONS that apply to this system
    pinned: set = field(default_factory=set)          # derived targets the user set explicitly
    workdir: object = field(default=None, repr=False, compare=False)  # a loaded .ssp's extracted files

    # ---- building
    def add(self, name, fmu):
        """Adds a component: an instance name and its FMU file."""
        if name in self.components:
            raise WriggleError(f"duplicate instance name {name!r}")
        if not name or not name.replace("_", "").isalnum():
            raise WriggleError(f"instance name {name!r} must be a non-empty identifier")
        self.components[name] = Component(name, fmu)
        self.parameters.setdefault(name, {})
        return self

    def component(self, name):
        """The named component; WriggleError naming the system's instances otherwise."""
        c = self.components.get(name)
        if c is None:
            raise WriggleError(f"unknown instance {name!r}; the system has: {', '.join(self.components)}")
        return c

    def connect(self, src, src_var, dst, dst_var=None):
        """Connects src.src_var to dst.dst_var (dst_var defaults to src_var), checked now."""
        c = Connection(src, src_var, dst, dst_var or src_var)
        self.check_connection(c)
        if any(k.dst == c.dst and k.dst_var == c.dst_var for k in self.connections):
            raise WriggleError(f"input {c.dst}.{c.dst_var} is already connected")
        self.connections.append(c)
        return self

    def connect_all(self, src, dst, names):
        """Connects each of names from src to the same name in dst."""
        for n in names:
            self.connect(src, n, dst, n)
        return self

    def set(self, key, value, _derived=False):
        """Set a start value or parameter: set("controller.wriggle_frequency", 10). Values the
        system derives from this one (its ``derived`` rules) follow; a derived value set here
        directly is pinned: the rules leave it as set."""
        inst, _, var = key.partition(".")
        if not var:
            raise WriggleError(f"{key!r}: expected <instance>.<variable>")
        comp = self.component(inst)
        v = comp.variable(var)
        if v.causality not in ("parameter", "input") or v.variability == "constant":
            raise WriggleError(f"{key}: a {v.causality} cannot be set; settable are parameters and inputs")
        self.parameters[inst][var] = coerce(v, value, key, comp.choices.get(var))
        if not _derived:
            if any(key in DERIVATIONS[d].targets for d in self.derived):
                self.pinned.add(key)
            self.derive(changed=key)
        return self

    def value(self, key):
        """The value a parameter will have: as set, else the FMU's start value."""
        inst, _, var = key.partition(".")
        if var in self.parameters.get(inst, {}):
            return self.parameters[inst][var]
        v = self.component(inst).variable(var)
        return float(v.start) if v.type == "Real" else int(float(v.start))

    def add_derivation(self, name):
        """Applies a rule of DERIVATIONS to this system (values it derives from others)."""
        if name not in DERIVATIONS:
            raise WriggleError(f"unknown derivation {name!r}; known: {', '.join(DERIVATIONS)}")
        if name not in self.derived:
            self.derived.append(name)
        self.derive()
        return self

    def derive(self, changed=None):
        """Recomputes the derived values (all, or those that depend on ``changed``)."""
        for name in self.derived:
            d = DERIVATIONS[name]
            if changed is not None and changed not in d.sources:
                continue
            if not all(k.partition(".")[0] in self.components and
                       k.partition(".")[2] in self.components[k.partition(".")[0]].variables
                       for k in d.sources + d.targets):
                continue  # the rule does not apply to these models (e.g. a swapped wing model)
            for key, value in d.compute(self.value).items():
                if key not in self.pinned:
                    self.set(key, value, _derived=True)

    def swap(self, name, fmu):
        """Replace a component's FMU, keeping its connections and parameters."""
        old = self.component(name)
        new = Component(name, fmu)
        ports = {v.name: v for v in new.md.modelVariables}
        needed = sorted({k.src_var for k in self.connections if k.src == name} |
                        {k.dst_var for k in self.connections if k.dst == name})
        missing = [p for p in needed if p not in ports]
        if missing:
            offers = ", ".join(sorted(n for n, v in ports.items() if v.causality in ("input", "output")))
            raise WriggleError(f"cannot swap {name} to {new.fmu.name}: it lacks the connected port(s) "
                              f"{', '.join(missing)}; it offers: {offers}")
        dropped = [p for p in self.parameters[name] if p not in ports]
        for p in dropped:  # parameters the new model does not have are not carried over
            del self.parameters[name][p]
        self.components[name] = new
        for k in self.connections:
            if name in (k.src, k.dst):
                self.check_connection(k)
        del old
        self.derive()
        return dropped

    # ---- checks
    def check_connection(self, c):
        """Raises WriggleError if a connection does not join an output to an input of the same type."""
        a, b = self.component(c.src), self.component(c.dst)
        va, vb = a.variable(c.src_var, "output"), b.variable(c.dst_var, "input")
        if va.causality != "output":
            raise WriggleError(f"connection {c}: {c.src}.{c.src_var} is a {va.causality}, not an output")
        if vb.causality != "input":
            what = "an output (output-to-output connection)" if vb.causality == "output" else f"a {vb.causality}"
            raise WriggleError(f"connection {c}: {c.dst}.{c.dst_var} is {what}, not an input")
        if va.type != vb.type:
            raise WriggleError(f"connection {c}: type mismatch, {va.type} to {vb.type}")

    def check(self):
        """Checks every component, connection and parameter against the FMUs; raises WriggleError."""
        if not self.components:
            raise WriggleError(f"system {self.name!r} has no components")
        for c in self.components.values():
            c.md  # noqa: B018 - reads and checks the FMU
        for k in self.connections:
            self.check_connection(k)
        check_times(self.start_time, self.stop_time, self.step)
        for inst, params in self.parameters.items():
            for var, value in params.items():
                self.component(inst).variable(var)
        return self


def check_times(start, stop, step):
    """Raises WriggleError unless start < stop and the step is positive and finite."""
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise WriggleError(f"step size must be positive and finite, got {step}")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise WriggleError(f"start and stop time must be finite, got {start} and {stop}")
    if stop < start:
        raise WriggleError(f"stop time {stop} is before start time {start}")


def read_choices(fmu):
    """The named values of an FMU's Integer variables from its modelDescription's
    ``<VendorAnnotations><Tool name="wriggle"><Choices><Choice variable=...><Item name= value=/>``
    (FMI 2; FMI 3: ``<Annotations><Annotation type="wriggle">``); {} for an FMU without them."""
    import xml.etree.ElementTree as ET
    import zipfile

    try:
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return {}
    out = {}
    tools = [*root.iterfind("VendorAnnotations/Tool[@name='wriggle']"), *root.iterfind("Annotations/Annotation[@type='wriggle']")]
    for tool in tools:
        for choice in tool.iterfind("Choices/Choice"):
            out[choice.get("variable")] = {i.get("name"): int(i.get("value")) for i in choice.iterfind("Item")}
    return out


# SI units of the model descriptions, and the units a user may write after a number instead
_BASE = {"rad": ("rad", 1.0), "deg": ("rad", math.pi / 180.0), "s": ("s", 1.0), "m": ("m", 1.0), "N": ("N", 1.0),
         "V": ("V", 1.0), "kg": ("kg", 1.0), "g": ("kg", 1e-3), "Hz": ("Hz", 1.0)}
_PREFIX = {"k": 1e3, "m": 1e-3, "u": 1e-6, "\u00b5": 1e-6, "n": 1e-9}


def _unit_factor(text):
    """'deg/s' -> (pi/180, 'rad/s'); 'uN.m' -> (1e-6, 'N.m'); 'ms' -> (1e-3, 's'). Products with
    '.', '*' or a space, one '/', exponents as digits or ^digits. ValueError if unknown."""
    text = text.strip().replace("^", "").replace("*", ".").replace(" ", ".").replace("\u00b7", ".")
    num, _, den = text.partition("/")
    factor, parts = 1.0, []
    for side, sign in ((num, 1), (den, -1)):
        if not side and sign == -1:
            continue
        for atom in side.split("."):
            if not atom:
                raise ValueError(text)
            base, exp = atom.rstrip("0123456789"), int(atom[len(atom.rstrip("0123456789")):] or 1)
            if base == "Nm":
                base = "N.m"
            if base == "N.m":
                f, si = 1.0, "N.m"
            elif base in _BASE:
                si, f = _BASE[base]
            elif len(base) > 1 and base[0] in _PREFIX and base[1:] in _BASE:
                si, f = _BASE[base[1:]][0], _PREFIX[base[0]] * _BASE[base[1:]][1]
            elif len(base) > 1 and base[0] in _PREFIX and base[1:] == "Nm":
                si, f = "N.m", _PREFIX[base[0]]
            else:
                raise ValueError(atom)
            factor *= f ** (exp * sign)
            parts.append((si, exp * sign))
    def side_text(items):
        return ".".join(u + (str(abs(e)) if abs(e) != 1 else "") for u, e in items)
    numer, denom = sorted(p for p in parts if p[1] > 0), sorted(p for p in parts if p[1] < 0)
    si = side_text(numer) or "1"
    if denom:
        si += "/" + side_text(denom)
    return factor, si


def _normal_unit(unit):
    try:
        return _unit_factor(unit)[1] if unit else "1"
    except ValueError:
        return unit


def parse_quantity(text, unit=None, key="value"):
    """A number with an optional unit, in the SI unit ``unit``: parse_quantity("10deg", "rad")
    is 0.1745..., "5deg/s" in rad/s, "2ms" in s, "0.5uN.m" in N.m. Without a suffix the number
    is taken as SI. WriggleError if the suffix is unknown or of another dimension than unit."""
    import re

    m = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)\s*(.*?)\s*", str(text))
    if not m:
        raise WriggleError(f"{key}: {text!r} is not a valid Real value (a number in SI units, or with a unit such "
                           f"as 10deg or 5deg/s)")
    x, suffix = float(m.group(1)), m.group(2)
    if not suffix:
        return x
    try:
        factor, si = _unit_factor(suffix)
    except ValueError:
        raise WriggleError(f"{key}: unknown unit {suffix!r} in {text!r}; write SI or e.g. deg, deg/s, ms, mm, uN.m"
                           ) from None
    if unit is not None and si != _normal_unit(unit):
        raise WriggleError(f"{key}: {text!r} is in {suffix}, but {key} is in {unit or 'no unit (a pure number)'}")
    return x * factor


# what a reader sees on a figure: SI unit -> (factor, displayed unit); the CSVs stay SI
DISPLAY_UNITS = {"rad": (180.0 / math.pi, "deg"), "rad/s": (180.0 / math.pi, "deg/s"),
                 "rad/s2": (180.0 / math.pi, "deg/s\u00b2"), "N.m": (1e6, "\u00b5N m"), "N": (1e3, "mN"),
                 "m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "m/s2": (1.0, "m/s\u00b2"), "s": (1.0, "s"), "V": (1.0, "V"),
                 "Hz": (1.0, "Hz")}


def display_unit(unit):
    """(factor, unit shown) for a quantity in the SI unit ``unit``: 'rad' -> (57.29..., 'deg')."""
    return DISPLAY_UNITS.get(unit, (1.0, unit.replace(".", " ")))


def variable_unit(var):
    """The unit of an fmpy variable: its own or its declared type's ('' if none)."""
    return getattr(var, "unit", None) or (getattr(var.declaredType, "unit", None) if var.declaredType else None) or ""


def coerce(var, value, key, choices=None):
    """A user's value (number or text) as the FMU variable's type. Text for a Real may carry a
    unit (10deg, 5deg/s, 2ms: converted to the variable's SI unit); text for an Integer with
    named values (``choices``, {name: value}) or an Enumeration may be the name."""
    try:
        if var.type == "Real":
            x = parse_quantity(value, variable_unit(var), key) if isinstance(value, str) else float(value)
            if not math.isfinite(x):
                raise ValueError
            return x
        if var.type == "Boolean":
            if isinstance(value, str):
                if value.lower() in ("true", "1"):
                    return True
                if value.lower() in ("false", "0"):
                    return False
                raise ValueError
            return bool(value)
        if var.type in ("Integer", "Enumeration"):
            if isinstance(value, str) and var.type == "Enumeration" and var.declaredType is not None:
                names = [item.name for item in var.declaredType.items]
                if value in names:
                    return int(var.declaredType.items[names.index(value)].value)
            if isinstance(value, str) and choices and value.strip() in choices:
                return int(choices[value.strip()])
            if isinstance(value, bool):
                raise ValueError
            if isinstance(value, str):
                n = int(value.strip(), 10)  # an integer literal; "1e20" or "2.0" are not
            elif isinstance(value, float):
                if not value.is_integer():
                    raise ValueError
                n = int(value)
            else:
                n = int(value)
            if not -2 ** 31 <= n < 2 ** 31:  # fmi2Integer is a 32-bit int: a larger one would wrap
                raise WriggleError(f"{key}: {value!r} is outside the 32-bit range of an FMI {var.type} "
                                   f"({-2 ** 31} .. {2 ** 31 - 1}); the FMU checks its own range on top")
            if var.type == "Enumeration" and var.declaredType is not None:
                if n not in [int(i.value) for i in var.declaredType.items]:
                    raise ValueError
            if choices and n not in choices.values():
                raise ValueError
            return n
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, WriggleError):  # this module's WriggleError is a ValueError: already worded
            raise
        hint = ""
        if var.type == "Enumeration" and var.declaredType is not None:
            hint = " (one of " + ", ".join(f"{i.value}={i.name}" for i in var.declaredType.items) + ")"
        elif choices:
            hint = " (one of " + ", ".join(f"{n}={v}" for v, n in choices.items()) + ")"
        raise WriggleError(f"{key}: {value!r} is not a valid {var.type} value{hint}") from None
    raise WriggleError(f"{key}: variables of type {var.type} are not supported")


# ---------------------------------------------------------------- the shipped systems

BODY_STATE = ("roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z",
              "pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z")
KINEMATICS = tuple(f"{q}_{s}" for s in ("left", "right")
                   for q in ("phi", "dphi", "ddphi", "theta", "dtheta", "ddtheta")) + ("Phi", "Phi_delta", "Phi_m")
LOADS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")


def _first_paragraph(doc):
    return " ".join(doc.split("\n\n")[0].split())


@dataclass(frozen=True)
class Derivation:
    """Parameters a system computes from others, so that they follow when a user sets the
    source (``--set``, a sweep, the API). The rule is stored by name in the SSPs this project
    writes and re-applied when they are read; other tools get the values computed for the
    configuration exported."""
    name: str
    sources: tuple
    targets: tuple
    compute: object  # callable(value) -> {target: value}; value(key) reads the system
    doc: str = ""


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


DERIVATIONS = {d.name: d for d in (
    Derivation("zero-mean-wriggle-start",
               ("controller.wriggle_frequency", "controller.wriggle_torque_amplitude",
                "controller.wriggle_roll_torque_scale", "controller.wriggle_phase", "controller.wriggle_phase_offset",
                "controller.wriggle_start_time", "rigid_body.J1", "rigid_body.J2"),
               ("rigid_body.omega0_x", "rigid_body.omega0_y", "rigid_body.pitch0"), _zero_mean_start,
               _zero_mean_start.__doc__),
    Derivation("wing-root-at-body", ("rigid_body.r_w_z",), ("wing_aero.root_z",),
               lambda value: {"wing_aero.root_z": float(value("rigid_body.r_w_z"))},
               "the wings' root height above the CM is the body's r_w_z (one geometry, two models; "
               "skipped where the wing model has no root_z)"),
)}


BODY_MOTION = ("omega_x", "omega_y", "omega_z", "vel_x", "vel_y", "vel_z")


def _three(name, aero, description, coupled=False):
    """controller -> wing_aero -> rigid_body -> controller. coupled: the wings also feel the
    body's motion (rigid_body's rates and velocity to wing_aero), and since they then supply the
    damping, the body's own stand-ins for it are zero (RigidBody.b_w, eq. (8)'s drag, and
    yaw_damping): nothing is counted twice."""
    from wriggle import fmu_path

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
    s.add_derivation("wing-root-at-body")
    return s


def kinematics():
    """Sec. II, Fig. 3: the kinematic model (isotropic inertia, no drag, no gravity) driven by the
    torque of eq. (1) from the controller's torque mode, 1000 deg/s at F = 120 Hz, delta = 90 deg,
    0.5 s (60 cycles).

    Any isotropic J = j I makes w x (J w) vanish, so it is the paper's J = I model with the torque
    scaled by j; j = J1 of Table I keeps the torques physical. The body starts on the zero-mean
    solution (derived: rigid_body.omega0_x, omega0_y and pitch0 follow wriggle_frequency,
    wriggle_phase, wriggle_torque_amplitude and wriggle_roll_torque_scale)."""
    from wriggle import fmu_path

    F, W, delta, j = 120.0, 1000 * DEG, 90 * DEG, 1.42e-9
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
    s.add_derivation("zero-mean-wriggle-start")
    return s


def wingbeat():
    """Sec. III, Figs. 5-6: the quasi-steady wings alone under the controller's flapping mode at
    the hover amplitude (eq. (6) inverted for the weight), flat stroke; 12 wingbeats at 120 Hz
    from rest (the passive pitch settles in about 9). Oval strokes: --set
    controller.deviation_amplitude=<rad>."""
    from wriggle import fmu_path

    s = System("wingbeat", description=_first_paragraph(wingbeat.__doc__), stop_time=0.1)
    s.add("controller", fmu_path("FlightController"))
    s.add("wing_aero", fmu_path("WingAeroQuasiSteady"))
    s.connect_all("controller", "wing_aero", KINEMATICS)
    s.set("controller.mode", 2)
    return s


def stroke_frequency():
    """Sec. IV-A, Fig. 7: wriggling at the flapping frequency, oval deviation 15 deg, quasi-steady
    wings, damping -k_d w through the kinematics, 3 s. As in the paper, the body is driven by the
    wings' roll and pitch torques (the torques its Fig. 5 plots): the wings' yaw torque is not
    connected, and yaw is damped by the wings' flapping counter-torque (rigid_body.yaw_damping,
    the estimate of fmus/wing_aero/calibration.md; the paper's body has none and this model's
    oval stroke adds a mean yaw torque of its own, which would otherwise run away)."""
    from wriggle import _models

    s = _three("stroke-frequency", "WingAeroQuasiSteady", _first_paragraph(stroke_frequency.__doc__))
    s.connections = [k for k in s.connections if not (k.src == "wing_aero" and k.src_var == "torque_z")]
    s.set("controller.mode", 2)
    s.set("controller.deviation_amplitude", 15 * DEG)
    s.set("rigid_body.yaw_damping", _models.calibration["yaw_damping"])
    s.stop_time = 3.0
    return s


def stroke_averaged():
    """Sec. IV-B, Fig. 8: stroke-averaged torques of eq. (1), T0 = 0.5 uN m at F = 10 Hz, through
    eq. (6), and the paper's simulation feedback torque tau_c = -k_d w, k_d = 1.5e-7 N m s/rad,
    on all three axes of the body (rigid_body.k_d; the controller adds none), 3 s."""
    s = _three("stroke-averaged", "WingAeroStrokeAveraged", _first_paragraph(stroke_averaged.__doc__))
    s.set("controller.mode", 1)
    s.set("controller.k_d", 0.0)
    s.set("controller.wriggle_frequency", 10.0)
    s.set("controller.wriggle_torque_amplitude", 0.5e-6)
    s.set("rigid_body.k_d", 1.5e-7)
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


# The flight-test configuration's estimates (documented in flight_test()'s docstring).
FLIGHT_TEST_KD_ATTITUDE = 6.4e-8     # N m s/rad
FLIGHT_TEST_ROLL_RATE_SCALE = 0.15   # the wings' own roll damping adds to it
# Measured: the phase the two attitude loops add between the setpoints and the achieved
# angles at 10 Hz in this configuration, undone (`wriggle flight` prints the achieved phase;
# tests/test_reproduce.py checks that the turns stay within 2 deg of +-90).
FLIGHT_TEST_PHASE_OFFSET_RAD = -38.77 * DEG
# The same configuration with the quasi-steady wings and the piezo drive (wriggle.flight.system
# with aero="quasi-steady"): the roll rate loop needs its full gain there (x 0.15 drifts 0.8 m
# from hover: the drive's second-order lag with the blade-element wings leaves the lowered roll
# loop unstable), and its loops add another phase at 10 Hz; measured the same way.
FLIGHT_TEST_QS_SETTINGS = {"controller.kd_attitude": 5.5e-8, "controller.roll_rate_gain_scale": 1.0,
                           "controller.wriggle_phase_offset": 5.3 * DEG}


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
# averaged wings: +112.3 / -112.3 deg/s) and the same with `--aero quasi-steady` (+85.6 / -85.8).
HEADING_RATE_MAX = {"stroke-averaged": 112.3 * DEG, "quasi-steady": 85.7 * DEG}
HEADING_STEP = 90 * DEG      # the shipped heading systems' step: +90 deg ...
HEADING_START = 0.5          # s: ... after half a second of hover


# Realistic sensing for the heading systems' Sensors component (estimates for a motion-capture
# arena and a MEMS rate gyro, fmus/sensors/README.md); the shipped default is ideal (a pass-through).
REALISTIC_SENSING = {"sensors.mocap_period": 2e-3, "sensors.mocap_latency": 2e-3, "sensors.angle_noise": 0.5 * DEG,
                     "sensors.position_noise": 1e-4, "sensors.velocity_noise": 5e-3, "sensors.gyro_period": 1e-3,
                     "sensors.gyro_noise": 0.01, "sensors.gyro_bias_walk": 1e-3}


def with_sensors(s):
    """Puts a Sensors component (instance ``sensors``, a pass-through until its parameters say
    otherwise) between rigid_body and controller: rigid_body -> sensors -> controller."""
    from wriggle import fmu_path

    s.connections = [k for k in s.connections if not (k.src == "rigid_body" and k.dst == "controller")]
    s.add("sensors", fmu_path("Sensors"))
    for name in BODY_STATE:
        s.connect("rigid_body", name, "sensors", f"true_{name}")
        s.connect("sensors", name, "controller", name)
    return s


def _heading(s, aero):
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
    from wriggle import fmu_path

    s = flight_test()
    s.name = "heading-quasi-steady"
    s.description = _first_paragraph(heading_quasi_steady.__doc__)
    s.swap("wing_aero", fmu_path("WingAeroQuasiSteady"))
    s.set("controller.actuator", 2)
    for key, value in FLIGHT_TEST_QS_SETTINGS.items():
        s.set(key, value)
    return _heading(s, "quasi-steady")


SHIPPED = {"kinematics": kinematics, "wingbeat": wingbeat, "stroke-frequency": stroke_frequency,
           "stroke-averaged": stroke_averaged, "flight": flight, "flight-test": flight_test, "heading": heading,
           "heading-quasi-steady": heading_quasi_steady}


def shipped(name, fmi_version=2):
    """A fresh copy of a shipped system by name (SHIPPED lists them); build_<name> in this module.
    ``fmi_version=3``: the same system of the FMI 3.0 FMUs (the same models and numbers)."""
    f = SHIPPED.get(name)
    if f is None:
        raise WriggleError(f"no shipped system {name!r}; shipped: {', '.join(SHIPPED)}")
    s = f()
    if fmi_version != 2:
        use_fmi_version(s, fmi_version)
    return s


def use_fmi_version(system, fmi_version, components=None):
    """Swaps the shipped FMUs of ``components`` (default: all) for their FMI ``fmi_version``
    versions, keeping connections and parameters; a component of another FMU is refused."""
    from wriggle import FMI_VERSIONS, fmu_path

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

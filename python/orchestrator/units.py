"""Units at the user's edge. Inside, every value is in the SI unit its FMU declares; a user may
write a number with a unit (``10deg``, ``5deg/s``, ``2ms``, ``0.5uN.m``), and figures show
angles in degrees, torques in uN m, forces in mN and positions in mm.

``RAD_PER_DEG`` and ``DEG_PER_RAD`` are the two directions of the degree, named so that a
product reads right: ``angle_rad = angle_deg * RAD_PER_DEG``."""
from __future__ import annotations

import math
import re

from .errors import CosimError

RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi

# SI units of the model descriptions, and the units a user may write after a number instead
_BASE = {"rad": ("rad", 1.0), "deg": ("rad", RAD_PER_DEG), "s": ("s", 1.0), "m": ("m", 1.0), "N": ("N", 1.0),
         "V": ("V", 1.0), "kg": ("kg", 1.0), "g": ("kg", 1e-3), "Hz": ("Hz", 1.0)}
_PREFIX = {"k": 1e3, "m": 1e-3, "u": 1e-6, "\u00b5": 1e-6, "n": 1e-9}


def unit_factor(text):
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


def normal_unit(unit):
    """A unit in the spelling unit_factor() gives ('1' for none); unknown units as they are."""
    try:
        return unit_factor(unit)[1] if unit else "1"
    except ValueError:
        return unit


def parse_quantity(text, unit=None, key="value"):
    """A number with an optional unit, in the SI unit ``unit``: parse_quantity("10deg", "rad")
    is 0.1745..., "5deg/s" in rad/s, "2ms" in s, "0.5uN.m" in N.m. Without a suffix the number
    is taken as SI. CosimError if the suffix is unknown or of another dimension than unit."""
    m = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)\s*(.*?)\s*", str(text))
    if not m:
        raise CosimError(f"{key}: {text!r} is not a valid Real value (a number in SI units, or with a unit such "
                         f"as 10deg or 5deg/s)")
    x, suffix = float(m.group(1)), m.group(2)
    if not suffix:
        return x
    try:
        factor, si = unit_factor(suffix)
    except ValueError:
        raise CosimError(f"{key}: unknown unit {suffix!r} in {text!r}; write SI or e.g. deg, deg/s, ms, mm, uN.m"
                         ) from None
    if unit is not None and si != normal_unit(unit):
        raise CosimError(f"{key}: {text!r} is in {suffix}, but {key} is in {unit or 'no unit (a pure number)'}")
    return x * factor


# what a reader sees on a figure: SI unit -> (factor, displayed unit); the CSVs stay SI
DISPLAY_UNITS = {"rad": (DEG_PER_RAD, "deg"), "rad/s": (DEG_PER_RAD, "deg/s"),
                 "rad/s2": (DEG_PER_RAD, "deg/s\u00b2"), "N.m": (1e6, "\u00b5N m"), "N": (1e3, "mN"),
                 "m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "m/s2": (1.0, "m/s\u00b2"), "s": (1.0, "s"), "V": (1.0, "V"),
                 "Hz": (1.0, "Hz")}


def display_unit(unit):
    """(factor, unit shown) for a quantity in the SI unit ``unit``: 'rad' -> (57.29..., 'deg')."""
    return DISPLAY_UNITS.get(unit, (1.0, unit.replace(".", " ")))


def variable_unit(var):
    """The unit of an fmpy variable: its own or its declared type's ('' if none)."""
    return getattr(var, "unit", None) or (getattr(var.declaredType, "unit", None) if var.declaredType else None) or ""

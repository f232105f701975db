"""Values of every FMI type: what kind the compiled loop moves a variable as, the shape of an
FMI 3 array, a user's value as the variable's type, and recorded cells as CSV text and as
typed arrays.

The loop (native/values.hpp) moves numeric values in 8-byte cells: a double for Float64 and
Float32, an int64 for the signed integers, Boolean, FMI 2's Integer and the Enumerations, a
uint64 for the unsigned ones; String and Binary values are kept beside the rows and a cell
holds their number. ``KINDS`` numbers the kinds as the loop does.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import CosimError
from .units import RAD_PER_DEG, parse_quantity, variable_unit

KINDS = ("float64", "float32", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "boolean",
         "string", "binary")
FLOAT, SIGNED, UNSIGNED = {0, 1}, {2, 4, 6, 8}, {3, 5, 7, 9}
BOOLEAN, STRING, BINARY = 10, 11, 12

# the variable's type (as fmu.read_md names it) -> kind, per FMI version
_KIND2 = {"Real": 0, "Integer": 6, "Enumeration": 6, "Boolean": 10, "String": 11}
_KIND3 = {"Real": 0, "Float32": 1, "Int8": 2, "UInt8": 3, "Int16": 4, "UInt16": 5, "Integer": 6, "UInt32": 7,
          "Int64": 8, "UInt64": 9, "Enumeration": 8, "Boolean": 10, "String": 11, "Binary": 12}
# the FMI functions of each kind, per version (get, set)
_CALLS2 = {0: "Real", 6: "Integer", 10: "Boolean", 11: "String"}
_CALLS3 = {0: "Float64", 1: "Float32", 2: "Int8", 3: "UInt8", 4: "Int16", 5: "UInt16", 6: "Int32", 7: "UInt32",
           8: "Int64", 9: "UInt64", 10: "Boolean", 11: "String", 12: "Binary"}
_BITS = {2: 8, 3: 8, 4: 16, 5: 16, 6: 32, 7: 32, 8: 64, 9: 64}
NOT_SUPPORTED = ("Clock",)  # need Event Mode


def kind(version, var, who=""):
    """The loop's kind of an FMI variable; a one-line CosimError for a type the master does
    not move (clocks, which need Event Mode)."""
    k = (_KIND3 if version == 3 else _KIND2).get(var.type)
    if k is None:
        raise CosimError(f"{who}{var.name} is of type {var.type}; the master moves Float, Integer, Boolean, String "
                         f"and Binary variables, not clocks (they need Event Mode, which it does not implement)")
    return k


def function_names(version):
    """{kind: (getter, setter)}: the FMI functions of every kind the version has."""
    if version == 3:
        return {k: (f"fmi3Get{n}", f"fmi3Set{n}") for k, n in _CALLS3.items()}
    return {k: (f"fmi2Get{n}", f"fmi2Set{n}") for k, n in _CALLS2.items()}


def fmpy_method(version, k, action):
    """The name of fmpy's slave method that gets or sets a kind: getReal, setFloat32, ..."""
    return action + (_CALLS3 if version == 3 else _CALLS2)[k]


def shape(comp, var, parameters=None):
    """The shape of an FMI 3 array variable (() for a scalar): each dimension a fixed size or a
    structural parameter's value, as the system sets it or its start value."""
    dims = getattr(var, "dimensions", None) or []
    out = []
    for d in dims:
        if d.start is not None:
            out.append(int(d.start))
            continue
        p = d.variable
        value = (parameters or {}).get(p.name, p.start)
        try:
            out.append(int(str(value).split()[0]))
        except (TypeError, ValueError, IndexError):
            raise CosimError(f"{comp.name}.{var.name}: its size {p.name} has no value") from None
    return tuple(out)


def size(shape_):
    return math.prod(shape_) if shape_ else 1


def element_names(name, shape_):
    """The column names of a variable's values: itself for a scalar, name[i] or name[i,j] (from
    1, row-major) for an array."""
    if not shape_:
        return [name]
    return [f"{name}[{','.join(str(i + 1) for i in idx)}]" for idx in np.ndindex(*shape_)]


# ---- a user's value as the variable's type
def declared_range(var):
    """(min, max) of a variable as its modelDescription declares them (or its declared type),
    -inf / inf where it declares none."""
    def bound(name, default):
        x = getattr(var, name, None)
        if x is None and var.declaredType is not None:
            x = getattr(var.declaredType, name, None)
        return float(x) if x is not None else default
    return bound("min", -math.inf), bound("max", math.inf)


def check_range(var, x, key, written=None):
    """x if it lies in the variable's declared range; else a one-line CosimError giving the
    range, the value as the user ``written`` it (``180deg``) beside its SI value, and, for a bare
    number given to an angle in rad, whether it would fit as degrees."""
    lo, hi = declared_range(var)
    if lo <= x <= hi:
        return x
    unit = variable_unit(var)
    shown = f" {unit}" if unit else ""
    text = str(written).strip() if written is not None else None
    bare = text is None or _is_number(text)
    value = f"{x:g}{shown}" if bare else f"{text} (= {x:g}{shown})"
    hint = ""
    if bare and unit.startswith("rad") and lo <= x * RAD_PER_DEG <= hi:
        hint = f"; {x:g} looks like degrees: write {x:g}deg"
    raise CosimError(f"{key} = {value} is outside its range [{lo:g}, {hi:g}]{shown}{hint}")


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _integer_limits(var):
    k = _KIND3.get(var.type, 6)
    bits = _BITS.get(k, 32)
    return (0, 2 ** bits - 1) if k in UNSIGNED else (-2 ** (bits - 1), 2 ** (bits - 1) - 1)


def _scalar(var, value, key, choices, check):
    t = var.type
    if t in ("Real", "Float32"):
        x = parse_quantity(value, variable_unit(var), key) if isinstance(value, str) else float(value)
        if not math.isfinite(x) or (t == "Float32" and abs(x) > float(np.finfo(np.float32).max)):
            raise ValueError
        return check_range(var, x, key, value if isinstance(value, str) else None) if check else x
    if t == "Boolean":
        if isinstance(value, str):
            if value.strip().lower() in ("true", "1"):
                return True
            if value.strip().lower() in ("false", "0"):
                return False
            raise ValueError
        return bool(value)
    if t == "String":
        if not isinstance(value, str):
            raise ValueError
        return value
    if t == "Binary":
        if isinstance(value, (bytes, bytearray)):
            return bytes(value)
        return bytes.fromhex(str(value).strip())  # FMI writes Binary values as hex
    if t in NOT_SUPPORTED:
        raise CosimError(f"{key}: a {t} variable cannot be set (clocks need Event Mode)")
    # the integers and Enumeration
    if isinstance(value, str) and t == "Enumeration" and var.declaredType is not None:
        names = [item.name for item in var.declaredType.items]
        if value.strip() in names:
            return int(var.declaredType.items[names.index(value.strip())].value)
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
    lo, hi = _integer_limits(var)
    if not lo <= n <= hi:  # a larger value would wrap in the FMU's C type
        bits = _BITS.get(_KIND3.get(t, 6), 32)
        raise CosimError(f"{key}: {value!r} is outside the {bits}-bit range of an FMI {t} ({lo} .. {hi}); the FMU "
                         f"checks its own range on top")
    if t == "Enumeration" and var.declaredType is not None:
        if n not in [int(i.value) for i in var.declaredType.items]:
            raise ValueError
    if choices and n not in choices.values():
        raise ValueError
    return int(check_range(var, n, key)) if check else n


def coerce(var, value, key, choices=None, check=True, shape_=()):
    """A user's value (number or text) as the FMU variable's type. Text for a Real may carry a
    unit (10deg, 5deg/s, 2ms: converted to the variable's SI unit); text for an Integer with
    named values (``choices``, {name: value}) or an Enumeration may be the name; a Binary value
    is bytes or hex text. An array (``shape_``) takes a sequence, or text of values separated by
    spaces or commas, of its size. With ``check``, a number outside the variable's declared
    range is refused (check_range)."""
    try:
        if shape_:
            items = value.replace(",", " ").split() if isinstance(value, str) else list(np.ravel(value))
            if len(items) != size(shape_):
                raise CosimError(f"{key}: an array of shape {shape_} takes {size(shape_)} values, got {len(items)}")
            return [_scalar(var, x.item() if hasattr(x, "item") else x, key, choices, check) for x in items]
        return _scalar(var, value, key, choices, check)
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, CosimError):  # a CosimError is a ValueError: already worded
            raise
        hint = ""
        if var.type == "Enumeration" and var.declaredType is not None:
            hint = " (one of " + ", ".join(f"{i.value}={i.name}" for i in var.declaredType.items) + ")"
        elif choices:
            hint = " (one of " + ", ".join(f"{n}={v}" for v, n in choices.items()) + ")"
        elif var.type == "Binary":
            hint = " (bytes, or hex text)"
        raise CosimError(f"{key}: {value!r} is not a valid {var.type} value{hint}") from None


# ---- recorded cells
def typed(cells, k, texts):
    """A column of 8-byte cells (float64) as the kind's values: float64, int64, uint64 or bool
    arrays; str (String) or bytes (Binary) objects from ``texts`` (the run's text values by
    number)."""
    cells = np.ascontiguousarray(cells)
    if k in FLOAT:
        return cells
    if k == BOOLEAN:
        return cells.view(np.int64) != 0
    if k in SIGNED:
        return cells.view(np.int64).copy()
    if k in UNSIGNED:
        return cells.view(np.uint64).copy()
    numbers = cells.view(np.int64)
    if k == STRING:
        return np.array([texts[j].decode("utf-8", "replace") for j in numbers], dtype=object)
    return np.array([texts[j] for j in numbers], dtype=object)


def as_float(cells, k):
    """A column as float64 (integers exactly up to 2**53, Boolean 0/1; text: NaN)."""
    if k in FLOAT:
        return cells
    if k in (STRING, BINARY):
        return np.full(len(cells), np.nan)
    return typed(cells, k, None).astype(np.float64)


EXACT_IN_DOUBLE = FLOAT | {2, 3, 4, 5, 6, 7, BOOLEAN}  # kinds whose every value a double holds exactly


def text(values, k):
    """The CSV text of a typed column: %.17g for floats (round-trips every double), integers as
    they are, Boolean as 0 / 1 (so that every numeric CSV reader takes the file), Binary as hex,
    String as it is."""
    if k in FLOAT:
        return ["%.17g" % x for x in values]
    if k == BOOLEAN:
        return ["1" if x else "0" for x in values]
    if k == BINARY:
        return [x.hex() for x in values]
    return [str(x) for x in values]

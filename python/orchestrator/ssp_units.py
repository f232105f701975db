"""What SSP 1.0 says of units and transformations, as far as this engine honours it.

Parameter values with a unit (``<ssv:Real value="5" unit="deg"/>``) are converted into the
unit the FMU declares for the parameter, through both units' base-unit definitions: the
file's ``ssc:Unit`` (in ``ssd:Units`` or the parameter set's ``ssv:Units``) and the FMU's
``UnitDefinitions`` (value in SI = factor * value + offset, the same exponents of kg, m, s, A,
K, mol, cd and rad on both sides). A connection passes values unchanged, so it is accepted
only where nothing would change them: no transformation other than the identity, and
connectors of one unit. Everything else is refused in one line, never ignored."""
from __future__ import annotations

import math

from .errors import CosimError
from .units import variable_unit

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
TRANSFORMATIONS = ("LinearTransformation", "BooleanMappingTransformation", "IntegerMappingTransformation",
                   "EnumerationMappingTransformation")


def ssp_units(parent, ns):
    """{name: (exponents, factor, offset)} of the ssc:Unit children of ``parent``'s ssd:Units or
    ssv:Units ({} for no parent or no units)."""
    out = {}
    if parent is None:
        return out
    for units in list(parent.findall("ssd:Units", ns)) + list(parent.findall("ssv:Units", ns)):
        for u in units.findall("ssc:Unit", ns):
            b = u.find("ssc:BaseUnit", ns)
            a = b.attrib if b is not None else {}
            try:
                out[u.get("name")] = (tuple(int(a.get(k, 0)) for k in BASE), float(a.get("factor", 1.0)),
                                      float(a.get("offset", 0.0)))
            except ValueError:
                raise CosimError(f"unit {u.get('name')!r}: its ssc:BaseUnit has a value that is not a number") from None
    return out


def fmu_unit(md, name):
    """(exponents, factor, offset) of an FMU's unit ``name`` from its UnitDefinitions, or None."""
    for u in md.unitDefinitions or []:
        if u.name == name and u.baseUnit is not None:
            b = u.baseUnit
            return tuple(int(getattr(b, k) or 0) for k in BASE), float(b.factor), float(b.offset)
    return None


def _spell(exps):
    return ".".join(f"{k}{e if e != 1 else ''}" for k, e in zip(BASE, exps) if e) or "1"


def convert_parameter(value, unit, units, comp, var, where):
    """``value`` (text) of parameter comp.var given in the file's ``unit``, in the FMU's unit."""
    v = comp.variable(var)
    key = f"{comp.name}.{var}"
    target = variable_unit(v)
    if unit == target:
        return value
    if v.type != "Real":
        raise CosimError(f"{where}: parameter {key} has the unit {unit!r}, but it is a {v.type}, which has no unit")
    if unit not in units:
        raise CosimError(f"{where}: parameter {key}: the unit {unit!r} is not defined in the file (an ssc:Unit in "
                         f"ssd:Units or in the parameter set's ssv:Units)")
    if not target:
        raise CosimError(f"{where}: parameter {key} is given in {unit}, but {comp.fmu.name} declares no unit for "
                         f"it: write the value without a unit")
    fmu = fmu_unit(comp.md, target)
    if fmu is None:
        raise CosimError(f"{where}: parameter {key} is given in {unit}; {comp.fmu.name}'s unit {target!r} has no "
                         f"base-unit definition to convert with: write the value in {target}")
    (e1, f1, o1), (e2, f2, o2) = units[unit], fmu
    if e1 != e2:
        raise CosimError(f"{where}: parameter {key} is given in {unit} ({_spell(e1)}), but its unit is {target} "
                         f"({_spell(e2)}): not the same quantity")
    try:
        x = float(value)
    except ValueError:
        raise CosimError(f"{where}: parameter {key}: {value!r} is not a number") from None
    return repr(((f1 * x + o1) - o2) / f2)


def finite_attribute(el, attr, default, what):
    """The finite number an attribute holds (``default`` where it is absent); CosimError
    "<what> <attr>='...' is not a finite number" otherwise."""
    text = el.get(attr)
    if text is None:
        return default
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not math.isfinite(x):
        raise CosimError(f"{what} {attr}={text!r} is not a finite number")
    return x


def check_connection(c, ns, ends, units, where):
    """Refuses a connection whose values this engine would pass unchanged where SSP changes
    them: a transformation other than the identity, or connectors of different units.
    ``ends``: [(comp, variable, connector unit or None)] for its start and its end."""
    label = f"{c.get('startElement')}.{c.get('startConnector')} -> {c.get('endElement')}.{c.get('endConnector')}"
    for name in TRANSFORMATIONS:
        for t in c.findall(f"ssc:{name}", ns):
            what = f"{where}: connection {label}: its ssc:LinearTransformation's"
            if name == "LinearTransformation" and finite_attribute(t, "factor", 1.0, what) == 1.0 \
                    and finite_attribute(t, "offset", 0.0, what) == 0.0:
                continue
            raise CosimError(f"{where}: connection {label} has an ssc:{name}, which this engine does not apply; "
                             f"connect the signals unchanged or put the conversion in a component")
    resolved = []
    for comp, var, unit in ends:
        own = variable_unit(comp.variable(var))
        name = unit or own
        if not name:
            resolved.append((name, None))
            continue
        if unit and unit != own:
            d, d_own = units.get(unit), (fmu_unit(comp.md, own) if own else None)
            if d is None or d != d_own:
                raise CosimError(f"{where}: connection {label}: the connector {comp.name}.{var} is declared in "
                                 f"{unit}, its FMU's variable is in {own or 'no unit'}; this engine does not "
                                 f"convert units: declare the connector in {own or 'no unit'}")
            resolved.append((name, d))
        else:
            resolved.append((name, units.get(name) or fmu_unit(comp.md, name)))
    (n1, d1), (n2, d2) = resolved
    if n1 and n2 and n1 != n2 and (d1 is None or d2 is None or d1 != d2):
        raise CosimError(f"{where}: connection {label} joins a connector in {n1} to one in {n2}; this engine "
                         f"passes values unchanged and does not convert units: connect connectors of one unit")

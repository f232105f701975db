"""A whole system as one FMI 2.0 co-simulation FMU (``wriggle export SYSTEM robot.fmu``), for
tools without SSP support: the robot, or the plant without its controller, as one block.

The FMU's binary (native/system_fmu.cpp, linux64 and win64) runs the master's own step loop
(native/schedule.hpp) on the FMI C API: the execution order, the links in the master's
transfer order and the start values are the system's Plan (plan.py), written to
resources/system.txt; the components travel in resources/components/<instance>/. One
fmi2DoStep of H = n h (h: the system's step) runs n of the master's steps, so the FMU stepped
at h gives the SSP run's rows bit for bit.

Its variables: every unconnected input of every component (inputs), every output (outputs)
and every parameter (parameters, with the system's values as start values), named
``<instance>.<variable>`` and typed as in the components (Enumerations as Integer).
"""
from __future__ import annotations

import hashlib
import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .errors import CosimError
from .python_components import refuse
from .values import KINDS
from .files import extract, temporary_folder, written_beside

TYPE_CODE = {"Real": "r", "Integer": "i", "Enumeration": "i", "Boolean": "b"}
PLATFORMS = {"linux64": ".so", "win64": ".dll"}


def system_binaries():
    """{platform: path} of the exported-system binary this installation ships."""
    root = Path(__file__).resolve().parent / "system_fmu" / "binaries"
    return {p: root / p / f"WriggleSystem{suffix}" for p, suffix in PLATFORMS.items()
            if (root / p / f"WriggleSystem{suffix}").is_file()}


def _model_identifier(out):
    name = re.sub(r"[^A-Za-z0-9_]", "_", Path(out).stem) or "system"
    return name if re.match(r"[A-Za-z_]", name) else "_" + name


def _number(value, kind):
    if kind == "b":
        return "true" if value else "false"
    if kind == "i":
        return str(int(value))
    return repr(float(value))


def plan(system):
    """(script lines, exported variables): the system.txt directives from the system's Plan (its
    order and links), and [(vr, name, kind, instance, variable, type, start, var)]. The system
    is initialized once first, so that one that cannot start is refused here, not in the
    importer."""
    from .master import Master
    from .plan import plan as make_plan

    system.check()
    for name, comp in system.components.items():
        if not str(comp.md.fmiVersion).startswith("2"):
            raise CosimError(f"component {name}: {comp.fmu.name} is an FMI {comp.md.fmiVersion} FMU; an exported "
                             "system is built of FMI 2.0 components (the shipped FMUs: --fmi 2)")
    m = Master(system, stop_time=system.start_time + system.step)
    try:
        m.initialize()
    finally:
        m.close()
    me = next((n for n, c in system.components.items() if not c.python and c.model_exchange), None)
    if me is not None:
        raise CosimError(f"component {me} runs as Model Exchange: an exported system FMU steps co-simulation FMUs "
                         f"only (run the system through the master, or export it as .ssp)")
    p = make_plan(system)
    odd = next((L for L in p.links if L.kind != 0), None)
    if odd is not None:
        raise CosimError(f"connection {odd.src} -> {odd.dst}: an exported system moves Float64 values between its "
                         f"components; this one moves {KINDS[odd.kind]} values (run the system through the master)")
    order = list(p.order)
    links = [(L.src, a, L.dst, b) for L in p.links for a, b in zip(L.src_vr, L.dst_vr)]
    lines = [f"step {system.step!r}"]
    for name in order:
        comp = system.components[name]
        lines.append(f"component {name} {comp.md.guid} {comp.md.coSimulation.modelIdentifier}")
    for name in order:
        comp = system.components[name]
        for var, value in system.parameters.get(name, {}).items():
            v = comp.variable(var)
            if v.type not in TYPE_CODE:
                raise CosimError(f"{name}.{var}: an exported system sets Real, Integer, Enumeration and Boolean "
                                 f"start values, not {v.type}")
            lines.append(f"start {name} {TYPE_CODE[v.type]} {v.valueReference} {float(value)!r}")
    lines += [f"link {a} {va} {b} {vb}" for a, va, b, vb in links]
    connected = {(k.dst, k.dst_var) for k in system.connections}
    exported = []
    for kind in ("input", "output", "parameter"):
        for name in order:
            comp = system.components[name]
            for v in comp.md.modelVariables:
                if v.causality != kind or v.type not in TYPE_CODE or (kind == "input" and (name, v.name) in connected):
                    continue
                start = system.value(f"{name}.{v.name}") if kind != "output" else None
                exported.append((len(exported), f"{name}.{v.name}", kind, name, v.name, TYPE_CODE[v.type], start, v))
    # a tunable parameter may be set while stepping (passed on to its component); the rest only before
    lines += [f"var {vr} {'tunable' if kind == 'parameter' and v.variability == 'tunable' else kind} {inst} "
              f"{v.valueReference} {code} {name}" for vr, name, kind, inst, _, code, _, v in exported]
    return lines, exported


def _units(system):
    """The Unit elements of the components' model descriptions, by name."""
    units = {}
    for comp in system.components.values():
        with zipfile.ZipFile(comp.fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        for u in root.iterfind("UnitDefinitions/Unit"):
            units.setdefault(u.get("name"), ET.tostring(u, encoding="unicode").strip())
    return units


def model_description(system, identifier, guid, exported):
    units = _units(system)
    used = sorted({getattr(v, "unit", None) for *_, v in exported if getattr(v, "unit", None)})
    desc = system.describe()
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(identifier)} guid="{guid}"',
           f'  description={quoteattr("A whole co-simulation system as one FMU (wriggle export): " + desc)}',
           '  generationTool="wriggle export" variableNamingConvention="flat">',
           f'  <CoSimulation modelIdentifier="{identifier}" needsExecutionTool="false"'
           ' canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0"'
           ' canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false"'
           ' canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false"'
           ' providesDirectionalDerivative="false"/>']
    if used:
        out.append("  <UnitDefinitions>")
        out += [f"    {units[u]}" for u in used if u in units]
        out.append("  </UnitDefinitions>")
    out.append(f'  <DefaultExperiment startTime="{system.start_time!r}" stopTime="{system.stop_time!r}" '
               f'stepSize="{system.step!r}"/>')
    out.append("  <ModelVariables>")
    for vr, name, kind, inst, var, code, start, v in exported:
        # what the component declares (a discrete Real stays discrete); FMI 2.0's default where it declares none
        variability = v.variability if kind == "parameter" else \
            ("discrete" if code != "r" or v.variability == "discrete" else "continuous")
        desc = f"{inst}'s {var}" + (f": {v.description}" if v.description else "")
        attrs = f'name={quoteattr(name)} valueReference="{vr}" causality="{kind}" variability="{variability}"'
        elem = {"r": "Real", "i": "Integer", "b": "Boolean"}[code]
        inner = ""
        if code == "r" and getattr(v, "unit", None) in units:
            inner += f' unit="{v.unit}"'
        if code != "b":
            for bound in ("min", "max"):
                if getattr(v, bound, None) is not None:
                    inner += f' {bound}="{_number(float(getattr(v, bound)), code)}"'
        if start is not None:
            inner += f' start="{_number(start, code)}"'
        out.append(f"    <ScalarVariable {attrs} description={quoteattr(desc)}><{elem}{inner}/></ScalarVariable>")
    out.append("  </ModelVariables>")
    outputs = [(vr, inst, var) for vr, _, kind, inst, var, *_ in exported if kind == "output"]
    deps = exported_dependencies(system, exported)
    params = [vr for vr, _, kind, *_ in exported if kind == "parameter"]

    def unknown(vr, on):
        on = sorted(on)
        kinds = " ".join("dependent" for _ in on)
        return (f'      <Unknown index="{vr + 1}" dependencies="{" ".join(str(d + 1) for d in on)}"'
                + (f' dependenciesKind="{kinds}"' if on else "") + "/>")

    out.append("  <ModelStructure>")
    if outputs:  # each output's inputs through the components' declared feedthrough and the connections
        out.append("    <Outputs>")
        out += [unknown(vr, deps[(inst, var)]) for vr, inst, var in outputs]
        out.append("    </Outputs>")
        out.append("    <InitialUnknowns>")  # Initialization Mode's knowns: those inputs and the parameters
        out += [unknown(vr, deps[(inst, var)] | set(params)) for vr, inst, var in outputs]
        out.append("    </InitialUnknowns>")
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def exported_dependencies(system, exported):
    """{(instance, output): the exported inputs' value references it depends on within a step}:
    a component output's declared direct feedthrough (every input where it declares none),
    followed back through the connections to the inputs the system leaves open."""
    open_inputs = {(inst, var): vr for vr, _, kind, inst, var, *_ in exported if kind == "input"}
    source = {(k.dst, k.dst_var): (k.src, k.src_var) for k in system.connections}
    memo = {}

    def of(inst, output):
        if (inst, output) in memo:
            return memo[(inst, output)]
        comp = system.components[inst]
        unknown = next((u for u in comp.md.outputs if u.variable.name == output), None)
        inputs = ([v.name for v in comp.md.modelVariables if v.causality == "input"]
                  if unknown is None or unknown.dependencies is None else
                  [d.name for d in unknown.dependencies if d.causality == "input"])
        found = set()
        for name in inputs:
            if (inst, name) in open_inputs:
                found.add(open_inputs[(inst, name)])
            elif (inst, name) in source:
                found |= of(*source[(inst, name)])  # no cycle: the plan refused algebraic loops
        memo[(inst, output)] = found
        return found

    return {(inst, var): of(inst, var) for _, _, kind, inst, var, *_ in exported if kind == "output"}


def without(system, names):
    """A copy of ``system`` without the components ``names`` and their connections: the plant
    without its controller, whose inputs the controller fed are then the plant's own."""
    import copy

    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CosimError(f"--omit names {', '.join(twice)} more than once; name each component once")
    missing = [n for n in names if n not in system.components]
    if missing:
        raise CosimError(f"--omit {', '.join(repr(n) for n in missing)}: no such component; the system has "
                         f"{', '.join(system.components)}")
    if len(names) >= len(system.components):
        raise CosimError("--omit: nothing would be left of the system")
    s = copy.deepcopy(system)
    for n in names:
        del s.components[n]
        s.parameters.pop(n, None)
    s.connections = [k for k in s.connections if k.src not in names and k.dst not in names]
    return s


def export_fmu(system, out, omit=()):
    """Writes ``system`` (without the components ``omit``) as one FMI 2.0 co-simulation FMU at
    ``out`` (atomically); returns its path. CosimError if a component is not FMI 2.0 or the
    binaries are not installed."""
    if omit:
        system = without(system, list(omit))
    refuse(system, "an exported system FMU")
    out = Path(out)
    if out.suffix.lower() != ".fmu":
        raise CosimError(f"{out}: an exported system FMU must end in .fmu")
    binaries = system_binaries()
    if "linux64" not in binaries:
        raise CosimError("the exported-system binary (system_fmu/ beside the engine) is not installed; rebuild with pip install .")
    lines, exported = plan(system)
    identifier = _model_identifier(out)
    script = "\n".join(lines) + "\n"
    digest = hashlib.sha256((identifier + script).encode()).hexdigest()
    guid = "{%s-%s-%s-%s-%s}" % (digest[:8], digest[8:12], digest[12:16], digest[16:20], digest[20:32])
    md = model_description(system, identifier, guid, exported)
    readme = (f"# {identifier}\n\nThe system `{system.name}` ({system.describe()}) as one FMI 2.0 "
              f"co-simulation FMU, written by `wriggle export`. It steps its {len(system.components)} components "
              f"({', '.join(f'{n}: {c.fmu.name}' for n, c in system.components.items())}) with the wriggle master's "
              f"semantics at {system.step:g} s; a communication step must be a whole number of these.\n\n"
              f"Variables: {sum(k == 'input' for _, _, k, *_ in exported)} inputs (the unconnected inputs), "
              f"{sum(k == 'output' for _, _, k, *_ in exported)} outputs and "
              f"{sum(k == 'parameter' for _, _, k, *_ in exported)} parameters, named instance.variable.\n")
    with temporary_folder("wriggle-export-") as tmp:
        comps = {}
        for name, comp in system.components.items():
            d = tmp / "components" / name
            extract(comp.fmu, d, what=f"component {name} ({comp.fmu})", skip=("sources/", "documentation/"))
            comps[name] = d
        with written_beside(out) as target:
            with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
                z.writestr("modelDescription.xml", md)
                for platform, path in binaries.items():
                    z.write(path, f"binaries/{platform}/{identifier}{PLATFORMS[platform]}")
                z.writestr("resources/system.txt", script)
                z.writestr("resources/guid.txt", guid + "\n")
                z.writestr("documentation/README.md", readme)
                for name, d in comps.items():
                    for p in sorted(d.rglob("*")):
                        if p.is_file():
                            z.write(p, f"resources/components/{name}/{p.relative_to(d).as_posix()}")
    return out


__all__ = ["export_fmu", "plan", "system_binaries"]

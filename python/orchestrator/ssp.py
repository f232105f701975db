"""SSP 1.0 (System Structure and Parameterization) for systems: read an .ssd or a zipped .ssp,
write both. What is written loads in libcosim (``CosimExecution.from_ssp_file``) unchanged:
connectors of type Real, Integer or Boolean only (libcosim refuses Enumeration connectors;
enumeration parameters are written as ssv:Integer), parameter values inline in
ssd:ParameterBindings, and the step size as libcosim's osp:FixedStepAlgorithm annotation."""
from __future__ import annotations

import io
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path, PurePosixPath

from .errors import CosimError, alternatives
from .files import extract, folder_inside, temporary_folder, write_text, written_beside
from .python_components import refuse
from .ssp_interface import read_interface, write_interface
from .ssp_units import check_connection, convert_parameter, finite_attribute, ssp_units
from .system import DERIVATIONS, System

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "wr": "urn:wriggle:ssp:1",
}
WRIGGLE_TYPE = "org.wriggle.derived"  # annotation: the system's derivation rules, by name
for prefix, uri in NS.items():
    ET.register_namespace(prefix, uri)
OSP_TYPE = "com.opensimulationplatform"
# Every component's parameters are written as a parameter set of this one name: libcosim
# applies a component's first set, Ecos applies the sets of the name passed to its init().
PARAMETER_SET = "default"
CONNECTOR_TYPES = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}


def _q(prefix, tag):
    return f"{{{NS[prefix]}}}{tag}"


# ---------------------------------------------------------------- reading

def load(path, workdir=None):
    """A System from an .ssd file or a zipped .ssp (its FMUs under resources/). A .ssp is
    extracted (bounded: files.LIMITS) into ``workdir``, or by default into a temporary folder
    that the System owns: it is removed with the System or at exit."""
    path = Path(path)
    if not path.exists():
        raise CosimError(f"system file not found: {path}")
    if path.suffix.lower() == ".ssd":
        return read_ssd(path)
    if not zipfile.is_zipfile(path):
        raise CosimError(f"{path} is neither an .ssd file nor a zip archive (.ssp)")
    owned = None
    if workdir is None:
        owned = temporary_folder("wriggle-ssp-")
        out = owned.path
    else:
        out = Path(workdir)
    try:
        extract(path, out)
        ssd = out / "SystemStructure.ssd"
        if not ssd.is_file():
            raise CosimError(f"{path} has no SystemStructure.ssd at its root")
        system = read_ssd(ssd, archive=path)
    except BaseException:
        if owned is not None:
            owned.cleanup()
        raise
    system.workdir = owned  # keeps the extracted FMUs while the System lives
    return system


def _inside(folder, ref, what, where, kind):
    """The file an SSP refers to, which must lie inside ``folder`` (the archive's root or the
    .ssd's folder): no absolute paths, URIs or ``..`` that lead out."""
    if not ref or "://" in ref or ref.startswith("file:"):
        raise CosimError(f"{where}: {what} {ref!r} is not a relative path inside the {kind}")
    p = PurePosixPath(ref.replace("\\", "/"))
    root = Path(folder).resolve()
    target = (root / Path(*p.parts)).resolve()  # (no parts: the root itself)
    if p.is_absolute() or (target != root and root not in target.parents):
        raise CosimError(f"{where}: {what} {ref!r} lies outside the {kind}; a system may only refer to "
                          f"files inside it")
    return target


SSP1 = {NS["ssd"], NS["ssc"], NS["ssv"]}  # the namespaces of SSP 1.0 this engine reads
CONNECTOR_KINDS = {"input": "input", "output": "output", "parameter": "parameter",
                   "calculatedParameter": "calculatedParameter"}  # (inout and unspecified: any causality)
VALUE_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration", "Binary")
VARIABLE_TYPES = {"Real": ("Real", "Float64", "Float32"), "Boolean": ("Boolean",), "String": ("String",),
                  "Enumeration": ("Enumeration",), "Binary": ("Binary",),
                  "Integer": ("Integer", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64")}


def _local(tag):
    return tag.rpartition("}")[2]


def _check_vocabulary(root, where):
    """Refuses an element of a namespace other than SSP 1.0's outside an annotation: a value it
    carries (an SSP 2.0 parameter set, say) would otherwise be skipped without a word."""
    def walk(el):
        for child in el:
            if not isinstance(child.tag, str):  # (comments, processing instructions)
                continue
            if _local(child.tag) == "Annotations":
                continue  # annotations are each tool's own
            ns = child.tag[1:].partition("}")[0] if child.tag.startswith("{") else ""
            if ns not in SSP1:
                raise CosimError(f"{where}: element {_local(child.tag)!r} of the namespace {ns or '(none)'!r} inside "
                                 f"{_local(el.tag)}: this engine reads SSP 1.0 (namespaces {', '.join(sorted(SSP1))}) "
                                 f"and does not skip what it does not know; write it in SSP 1.0")
            walk(child)
    walk(root)


def _only(el, allowed, where, what):
    """Refuses a child of ``el`` other than the ``allowed`` local names (annotations aside)."""
    for child in el:
        if isinstance(child.tag, str) and _local(child.tag) not in allowed + ("Annotations",):
            raise CosimError(f"{where}: {what} has an element {_local(child.tag)!r}, which this engine does not "
                             f"apply; it takes {', '.join(allowed) or 'nothing'} there")


def _check_connectors(comp_el, comp, where):
    """Each ssd:Connector of a component names a variable of its FMU, of the kind and type the
    FMU declares."""
    name = comp.name
    for k in comp_el.findall("ssd:Connectors/ssd:Connector", NS):
        var = k.get("name")
        if not var:
            raise CosimError(f"{where}: component {name}: a connector without a name")
        v = comp.variables.get(var)
        if v is None:
            ports = comp.ports("input") + comp.ports("output")
            raise CosimError(f"{where}: component {name}: connector {var!r} is no variable of {comp.fmu.name}; "
                             f"{alternatives(var, ports, 'ports')}")
        kind = k.get("kind")
        if kind in CONNECTOR_KINDS and CONNECTOR_KINDS[kind] != v.causality:
            raise CosimError(f"{where}: component {name}: connector {var} is declared kind={kind!r}, but "
                             f"{comp.fmu.name} declares it a {v.causality}")
        if kind is not None and kind not in CONNECTOR_KINDS and kind not in ("inout", "unspecified"):
            raise CosimError(f"{where}: component {name}: connector {var} has kind={kind!r}; SSP 1.0's kinds are "
                             f"{', '.join(list(CONNECTOR_KINDS) + ['inout', 'unspecified'])}")
        typ = next((t for t in k if isinstance(t.tag, str) and t.tag.startswith(f"{{{NS['ssc']}}}")), None)
        if typ is not None:
            declared = _local(typ.tag)
            if declared not in VARIABLE_TYPES:
                raise CosimError(f"{where}: component {name}: connector {var} has the type {declared!r}; SSP 1.0's "
                                 f"are {', '.join(VARIABLE_TYPES)}")
            if v.type not in VARIABLE_TYPES[declared]:
                raise CosimError(f"{where}: component {name}: connector {var} is declared {declared}, but "
                                 f"{comp.fmu.name} declares it {v.type}")


def _value_element(p, where, key):
    """The ssv:<Type> child that holds a parameter's value."""
    values = [c for c in p if isinstance(c.tag, str) and _local(c.tag) != "Annotations"]
    if not values:
        raise CosimError(f"{where}: parameter {key} has no value (an ssv:Real, ssv:Integer, ... element)")
    if len(values) != 1 or _local(values[0].tag) not in VALUE_TYPES:
        got = ", ".join(_local(c.tag) for c in values) or "nothing"
        raise CosimError(f"{where}: parameter {key} holds {got}; a parameter holds one of "
                         f"{', '.join('ssv:' + t for t in VALUE_TYPES)}")
    if values[0].get("value") is None:
        raise CosimError(f"{where}: parameter {key} has no value")
    return values[0]


def _root(path, where, prefix, tag):
    """The root element of an SSP 1.0 file, which must be <prefix>:<tag>."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise CosimError(f"{where}: not valid XML ({exc})") from None
    if root.tag != _q(prefix, tag):
        raise CosimError(f"{where}: the root element is {root.tag}, not an SSP 1.0 {prefix}:{tag}")
    return root


def _parameter_file(ssv, where):
    """The root ssv:ParameterSet of a parameter file, checked to be SSP 1.0."""
    if not ssv.is_file():
        raise CosimError(f"{where}: not found")
    pset = _root(ssv, where, "ssv", "ParameterSet")
    _check_vocabulary(pset, where)
    return pset


def _apply_parameters(s, pset, units, where, component=None):
    """Sets the values of an ssv:ParameterSet on system s: bound to ``component``, its names are
    that component's variables; bound to the system (None), they are ``<component>.<variable>``.
    A value with a unit is converted into the FMU's unit."""
    pset_units = {**units, **ssp_units(pset, NS)}
    what = f"component {component}'s parameter set" if component else "the parameter set"
    _only(pset, ("Parameters", "Units"), where, what)
    for plist in pset.findall("ssv:Parameters", NS):
        _only(plist, ("Parameter",), where, f"{what}'s ssv:Parameters")
    for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
        if component:
            inst, var = component, p.get("name")
        else:
            inst, _, var = (p.get("name") or "").partition(".")
            if not var:
                raise CosimError(f"{where}: parameter {p.get('name')!r} does not name a component's variable "
                                 f"(<component>.<variable>)")
        value_el = _value_element(p, where, f"{inst}.{var}")
        value = value_el.get("value")
        if value_el.get("unit"):
            s.component(inst).variable(var)  # (names what exists if it does not)
            value = convert_parameter(value, value_el.get("unit"), pset_units, s.component(inst), var, where)
        s.set(f"{inst}.{var}", value)


def apply_parameter_set(system, path):
    """Applies an SSP 1.0 parameter set file (.ssv) to ``system``, as a binding on the system
    would: each ssv:Parameter names ``<component>.<variable>``; values with a unit (defined in
    the file's ssv:Units) are converted into the FMU's unit. Returns the system."""
    path = Path(path)
    _apply_parameters(system, _parameter_file(path, f"parameter set {path}"), {}, f"parameter set {path.name}")
    return system


def parameter_set_entries(path):
    """The parameters of an SSP 1.0 parameter set file as [(name, value text, unit or None,
    description)], in the file's order, without applying them."""
    path = Path(path)
    pset = _parameter_file(path, f"parameter set {path}")
    return [(p.get("name"), el.get("value"), el.get("unit"), p.get("description") or "")
            for p in pset.findall("ssv:Parameters/ssv:Parameter", NS)
            for el in [_value_element(p, f"parameter set {path.name}", p.get("name"))]]


def write_parameter_set(path, values, name, about=""):
    """Writes ``values`` ({"<component>.<variable>": number or bool}) as an SSP 1.0 parameter
    set file, each Real as the shortest text that reads back to the same float, so that
    ``apply_parameter_set`` gives the same bits; ``about``: a comment at its top."""
    pset = ET.Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": name})
    plist = ET.SubElement(pset, _q("ssv", "Parameters"))
    for key, value in values.items():
        p = ET.SubElement(plist, _q("ssv", "Parameter"), {"name": key})
        if isinstance(value, bool):
            ET.SubElement(p, _q("ssv", "Boolean"), {"value": "true" if value else "false"})
        elif isinstance(value, int):
            ET.SubElement(p, _q("ssv", "Integer"), {"value": str(value)})
        else:
            ET.SubElement(p, _q("ssv", "Real"), {"value": repr(float(value))})
    if about:
        pset.insert(0, ET.Comment(f" {about} "))
    ET.indent(pset)
    write_text(path, '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(pset, encoding="unicode") + "\n")
    return Path(path)


def read_ssd(path, archive=None):
    """A System from an .ssd; every file it refers to must lie inside its folder (inside the
    archive, when ``archive`` names the .ssp it was extracted from)."""
    path = Path(path)
    where = archive or path
    kind = "archive" if archive else "folder of the .ssd"
    root = _root(path, path, "ssd", "SystemStructureDescription")
    system_el = root.find("ssd:System", NS)
    if system_el is None:
        raise CosimError(f"{path}: no ssd:System element")
    _check_vocabulary(root, where)
    _only(root, ("System", "Enumerations", "Units", "DefaultExperiment"), where, "the ssd:SystemStructureDescription")
    _only(system_el, ("Connectors", "ElementGeometry", "Elements", "Connections", "SignalDictionaries",
                      "SystemGeometry", "GraphicalElements"), where, f"the system {system_el.get('name')!r}")
    s = System(root.get("name") or system_el.get("name") or path.stem, description=system_el.get("description", ""))
    de = root.find("ssd:DefaultExperiment", NS)
    if de is not None:
        s.start_time = finite_attribute(de, "startTime", 0.0, f"{where}: DefaultExperiment")
        s.stop_time = finite_attribute(de, "stopTime", s.stop_time, f"{where}: DefaultExperiment")
        fixed = de.find(".//osp:FixedStepAlgorithm", NS)
        if fixed is not None and fixed.get("baseStepSize"):
            s.step = finite_attribute(fixed, "baseStepSize", s.step, f"{where}: FixedStepAlgorithm")
    units = ssp_units(root, NS)
    elements = system_el.find("ssd:Elements", NS)
    connector_units = {}  # (component, connector) -> the unit its ssd:Connector declares
    for comp in (elements if elements is not None else []):
        if comp.tag != _q("ssd", "Component"):
            kind_name = comp.tag.rpartition("}")[2]
            raise CosimError(f"{where}: {kind_name} {comp.get('name')!r}: this engine runs flat systems of FMU "
                             f"components only (no nested systems or signal dictionaries)")
        if comp.get("type", "application/x-fmu-sharedlibrary") != "application/x-fmu-sharedlibrary":
            raise CosimError(f"{where}: component {comp.get('name')!r} is of type {comp.get('type')!r}; this engine "
                             f"runs FMUs (application/x-fmu-sharedlibrary)")
        for k in comp.findall("ssd:Connectors/ssd:Connector", NS):
            typ = next(iter(k), None)
            if typ is not None and typ.get("unit"):
                connector_units[(comp.get("name"), k.get("name"))] = typ.get("unit")
        name, source = comp.get("name"), comp.get("source")
        if not name or not source:
            raise CosimError(f"{path}: a component lacks its name or source")
        implementation, solver = read_interface(comp, NS, where)
        if not source.lower().endswith(".fmu"):
            raise CosimError(f"{where}: component {name}: source {source!r} is not an FMU (.fmu); a system file "
                             f"names FMUs only (a Python component is named on the command line, --swap "
                             f"{name}=file.py:Class, or in code, System.swap)")
        fmu = _inside(path.parent, source, f"component {name}: source", where, kind)
        s.add(name, fmu, fmu_only=True, implementation=implementation, solver=solver)
        _check_connectors(comp, s.component(name), where)
        _only(comp, ("Connectors", "ParameterBindings", "ElementGeometry"), where, f"component {name}")
        for bindings in comp.findall("ssd:ParameterBindings", NS):
            _only(bindings, ("ParameterBinding",), where, f"component {name}'s ssd:ParameterBindings")
        for binding in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if binding.get("prefix"):
                raise CosimError(f"{where}: component {name}: a parameter binding with prefix="
                                 f"{binding.get('prefix')!r}, which this engine does not apply; name the FMU's "
                                 f"parameters in the parameter set without a prefix")
            if binding.get("type", "application/x-ssp-parameter-set") != "application/x-ssp-parameter-set":
                raise CosimError(f"{where}: component {name}: a parameter binding of type {binding.get('type')!r}; "
                                 f"this engine reads SSP parameter sets (application/x-ssp-parameter-set)")
            _only(binding, ("ParameterValues", "ParameterMapping"), where, f"component {name}'s parameter binding")
            for values in binding.findall("ssd:ParameterValues", NS):
                _only(values, ("ParameterSet",), where, f"component {name}'s ssd:ParameterValues")
            if binding.get("source"):
                ssv = _inside(path.parent, binding.get("source"), f"component {name}: parameter file", where, kind)
                pset = _parameter_file(ssv, f"{where}: parameter file {binding.get('source')}")
            else:
                pset = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
            if binding.find("ssd:ParameterMapping", NS) is not None:
                raise CosimError(f"{where}: component {name}: an ssd:ParameterMapping, which this engine does not "
                                 f"apply; name the FMU's parameters in the parameter set")
            if pset is not None:
                _apply_parameters(s, pset, units, where, name)
    for c in system_el.findall("ssd:Connections/ssd:Connection", NS):
        a, av, b, bv = c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector")
        s.connect(a, av, b, bv)
        check_connection(c, NS, [(s.component(a), av, connector_units.get((a, av))),
                                 (s.component(b), bv, connector_units.get((b, bv)))], units, where)
    for ann in system_el.findall("ssd:Annotations/ssc:Annotation", NS):
        if ann.get("type") != WRIGGLE_TYPE:
            continue
        s.pinned = {p.get("key") for p in ann.findall("wr:Pinned", NS) if p.get("key")}
        s.metrics = [m.get("text") for m in ann.findall("wr:Metric", NS) if m.get("text")]
        if s.metrics:
            declared_metrics(s, where)
        for d in ann.findall("wr:Derivation", NS):
            if d.get("name") not in DERIVATIONS:
                home = d.get("module") or "the package that wrote the file"
                raise CosimError(f"{where}: the system derives values by the rule {d.get('name')!r}, which is not "
                                 f"known in this process; it is defined in {home}: import that first")
            s.add_derivation(d.get("name"))
    s.mark_described()
    return s


def declared_metrics(system, where):
    """Checks the metrics a system file declares: named metrics over its variables, never a
    function (loading a file never imports code)."""
    from .metrics import is_function, parse_all

    for text in system.metrics:
        if is_function(text):
            raise CosimError(f"{where}: the metric {text!r} names a Python function; a system file declares metrics "
                             f"over its variables (KIND:INSTANCE.VARIABLE); a function is given with the run "
                             f"(--metric FILE.py:function)")
    try:
        parse_all(system.metrics, system)
    except CosimError as exc:
        raise CosimError(f"{where}: {exc}") from None


# ---------------------------------------------------------------- writing

def _ssd_tree(system, source_of):
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"name": system.name, "version": "1.0"})
    sys_el = ET.SubElement(root, _q("ssd", "System"), {"name": system.name})
    if system.description or system.changes():
        sys_el.set("description", system.describe())
    elements = ET.SubElement(sys_el, _q("ssd", "Elements"))
    for comp in system.components.values():
        c = ET.SubElement(elements, _q("ssd", "Component"),
                          {"name": comp.name, "source": source_of(comp), "type": "application/x-fmu-sharedlibrary"})
        conns = ET.SubElement(c, _q("ssd", "Connectors"))
        for v in comp.md.modelVariables:
            if v.causality in ("input", "output") and v.type in CONNECTOR_TYPES:
                k = ET.SubElement(conns, _q("ssd", "Connector"), {"name": v.name, "kind": v.causality})
                ET.SubElement(k, _q("ssc", CONNECTOR_TYPES[v.type]))
        params = system.parameters.get(comp.name) or {}
        if params:
            pb = ET.SubElement(ET.SubElement(c, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"))
            pset = ET.SubElement(ET.SubElement(pb, _q("ssd", "ParameterValues")), _q("ssv", "ParameterSet"),
                                 {"version": "1.0", "name": PARAMETER_SET})
            plist = ET.SubElement(pset, _q("ssv", "Parameters"))
            for name, value in params.items():
                v = comp.variable(name)
                p = ET.SubElement(plist, _q("ssv", "Parameter"), {"name": name})
                if v.type == "Real":
                    ET.SubElement(p, _q("ssv", "Real"), {"value": repr(float(value))})
                elif v.type == "Boolean":
                    ET.SubElement(p, _q("ssv", "Boolean"), {"value": "true" if value else "false"})
                else:  # Integer and Enumeration
                    ET.SubElement(p, _q("ssv", "Integer"), {"value": str(int(value))})
        write_interface(c, comp, _q)
    cons = ET.SubElement(sys_el, _q("ssd", "Connections"))
    for k in system.connections:
        ET.SubElement(cons, _q("ssd", "Connection"), {"startElement": k.src, "startConnector": k.src_var,
                                                      "endElement": k.dst, "endConnector": k.dst_var})
    if system.derived or system.metrics:
        # the values are written computed (above); the rules travel by name so that this project's
        # tools recompute them when a source is set, with the metrics the system's runs are
        # measured by (other tools ignore the annotation)
        ann = ET.SubElement(ET.SubElement(sys_el, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                            {"type": WRIGGLE_TYPE})
        for text in system.metrics:
            ET.SubElement(ann, _q("wr", "Metric"), {"text": text})
        for name in system.derived:
            ET.SubElement(ann, _q("wr", "Derivation"), {"name": name, "module": DERIVATIONS[name].compute.__module__})
        for key in sorted(system.pinned):
            ET.SubElement(ann, _q("wr", "Pinned"), {"key": key})
    de = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                       {"startTime": repr(float(system.start_time)), "stopTime": repr(float(system.stop_time))})
    ann = ET.SubElement(ET.SubElement(de, _q("ssd", "Annotations")), _q("ssc", "Annotation"), {"type": OSP_TYPE})
    alg = ET.SubElement(ann, _q("osp", "Algorithm"))
    ET.SubElement(alg, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(float(system.step))})
    ET.indent(root)
    return ET.ElementTree(root)


def write_ssd(system, path, fmu_dir=None):
    """Writes SystemStructure-style XML to ``path``; component sources are paths relative to
    the .ssd. FMUs already in the .ssd's folder (or below it) are referred to where they are;
    the others are copied into ``fmu_dir`` (default: resources/ beside the .ssd), because a
    system may only refer to files inside its folder."""
    refuse(system, "an SSP file")
    system.check()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    folder = path.parent.resolve()
    names = _file_names(system)

    def source_of(comp):
        target = comp.fmu.resolve()
        if fmu_dir is not None or folder not in target.parents:
            d = Path(fmu_dir) if fmu_dir is not None else folder_inside(path.parent, "resources")
            d.mkdir(parents=True, exist_ok=True)
            copy = d / names[target]
            if copy.resolve() != target:
                with written_beside(copy) as tmp:
                    shutil.copyfile(comp.fmu, tmp)
            target = copy.resolve()
        try:
            return target.relative_to(folder).as_posix()
        except ValueError:
            raise CosimError(f"{path}: fmu_dir {fmu_dir} is not inside the .ssd's folder {folder}") from None

    tree = _ssd_tree(system, source_of)
    with written_beside(path) as tmp:
        tree.write(tmp, encoding="UTF-8", xml_declaration=True)
    return path


def _file_names(system):
    """{resolved FMU path: file name} for the FMUs of a system: each its own name, except where
    two different files share one; those are told apart by their contents' hash
    (<stem>-<sha256 prefix>.fmu), so that no FMU stands in for another."""
    import hashlib

    paths = sorted({c.fmu.resolve() for c in system.components.values()})
    names = {}
    for p in paths:
        same = [q for q in paths if q.name == p.name]
        if len(same) == 1 or len({hashlib.sha256(q.read_bytes()).hexdigest() for q in same}) == 1:
            names[p] = p.name
        else:
            names[p] = f"{p.stem}-{hashlib.sha256(p.read_bytes()).hexdigest()[:12]}{p.suffix}"
    return names


def write_ssp(system, path):
    """A zipped .ssp: SystemStructure.ssd at the root, the FMUs under resources/."""
    refuse(system, "an SSP file")
    system.check()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = _file_names(system)
    ssd = io.BytesIO()
    _ssd_tree(system, lambda comp: f"resources/{names[comp.fmu.resolve()]}").write(ssd, encoding="UTF-8",
                                                                                   xml_declaration=True)
    with written_beside(path) as tmp, zipfile.ZipFile(tmp, "x", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd.getvalue())
        for fmu, name in sorted(set(names.items())):
            z.write(fmu, f"resources/{name}")
    return path

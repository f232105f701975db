"""A component's FMU interface in an SSP file: SSP 1.0's ``implementation`` attribute of an
ssd:Component ("any", "CoSimulation", "ModelExchange"), and a Model Exchange component's
solver as this engine's annotation of the component (other tools ignore it):

    <ssd:Component name="ball" source="resources/BouncingBall.fmu" implementation="ModelExchange">
      ...
      <ssd:Annotations>
        <ssc:Annotation type="org.wriggle.solver"><wr:Solver name="dopri5" rtol="1e-09"/></ssc:Annotation>
      </ssd:Annotations>
    </ssd:Component>"""
from __future__ import annotations

import xml.etree.ElementTree as ET

from .component import IMPLEMENTATIONS
from .errors import CosimError, alternatives

SOLVER_TYPE = "org.wriggle.solver"


def read_interface(comp_el, ns, where):
    """(implementation, Solver or None) of an ssd:Component element; CosimError naming what is
    wrong."""
    from .model_exchange import Solver

    name = comp_el.get("name")
    implementation = comp_el.get("implementation", "any")
    if implementation not in IMPLEMENTATIONS:
        raise CosimError(f"{where}: component {name} asks for implementation={implementation!r}; this engine runs "
                         f"{alternatives(implementation, IMPLEMENTATIONS, 'implementations')}")
    solver = None
    for ann in comp_el.findall("ssd:Annotations/ssc:Annotation", ns):
        if ann.get("type") == SOLVER_TYPE:
            el = ann.find("wr:Solver", ns)
            if el is None:
                raise CosimError(f"{where}: component {name}: the solver annotation has no wr:Solver element")
            solver = Solver.from_settings(el.attrib, f"{where}: component {name}")
    return implementation, solver


def write_interface(c, comp, q):
    """Sets the implementation of ssd:Component element ``c`` where the component runs as Model
    Exchange, and annotates its solver (q: the qualified-name function of the writer)."""
    if getattr(comp, "python", False) or not getattr(comp, "model_exchange", False):
        return
    c.set("implementation", "ModelExchange")
    if comp.solver is not None:
        ann = ET.SubElement(ET.SubElement(c, q("ssd", "Annotations")), q("ssc", "Annotation"), {"type": SOLVER_TYPE})
        ET.SubElement(ann, q("wr", "Solver"), {k: str(v) for k, v in comp.solver.settings().items()})

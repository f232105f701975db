"""A component of a system: an instance name and its FMU, whose model description is read once
and answers for its variables, each wrong name with the nearest right ones."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .errors import CosimError, alternatives


IMPLEMENTATIONS = ("any", "CoSimulation", "ModelExchange")  # (SSP's names of an FMU's interfaces)


@dataclass
class Component:
    """implementation: the FMU's interface the master runs (SSP's words): "any", its
    co-simulation interface if it has one, else its Model Exchange one; or the one named.
    solver: a Model Exchange component's (model_exchange.Solver; None: the default)."""

    name: str
    fmu: Path
    implementation: str = "any"
    solver: object = None
    python = False  # (a Python model's component: python_components.PythonComponent)

    def __post_init__(self):
        self.fmu = Path(self.fmu)
        self._md = None
        if self.implementation not in IMPLEMENTATIONS:
            raise CosimError(f"component {self.name}: unknown implementation {self.implementation!r}; "
                             f"{alternatives(self.implementation, IMPLEMENTATIONS, 'implementations')}")

    @property
    def model_exchange(self):
        """Whether the master runs this component's FMU through its Model Exchange interface."""
        md = self.md
        return self.implementation == "ModelExchange" or (self.implementation == "any" and md.coSimulation is None)

    @property
    def md(self):
        """The FMU's model description (fmpy), read once."""
        if self._md is None:
            if not self.fmu.is_file():
                raise CosimError(f"component {self.name}: FMU file not found: {self.fmu}")
            try:
                from .fmu import read_md

                self._md = read_md(self.fmu)
            except Exception as exc:
                raise CosimError(f"component {self.name}: {self.fmu} is not a readable FMU ({exc})") from None
            cs, me = self._md.coSimulation, self._md.modelExchange
            wanted = {"CoSimulation": cs, "ModelExchange": me}.get(self.implementation, cs or me)
            if wanted is None:
                has = [k for k, attr in (("co-simulation", "coSimulation"), ("Model Exchange", "modelExchange"),
                                         ("Scheduled Execution", "scheduledExecution"))
                       if getattr(self._md, attr, None) is not None]
                asked = {"CoSimulation": "a co-simulation", "ModelExchange": "a Model Exchange"}.get(
                    self.implementation, "a co-simulation or Model Exchange")
                raise CosimError(f"component {self.name}: {self.fmu.name} is not {asked} FMU"
                                 + (f" ({' and '.join(has)} only)" if has else "")
                                 + "; the master runs co-simulation and Model Exchange FMUs")
            if self.solver is not None and not (self.implementation == "ModelExchange" or cs is None):
                raise CosimError(f"component {self.name}: a solver is a Model Exchange component's, and "
                                 f"{self.fmu.name} runs as co-simulation; ask for implementation 'ModelExchange'")
            clocks = [v.name for v in self._md.modelVariables if v.type == "Clock"]
            if clocks:
                raise CosimError(f"component {self.name}: {self.fmu.name} has clocks ({', '.join(clocks[:3])}"
                                 f"{', ...' if len(clocks) > 3 else ''}); clocks need Event Mode, which the master "
                                 f"does not implement")
        return self._md

    @property
    def variables(self):
        """{name: fmpy ScalarVariable} of the FMU (made once, with the model description)."""
        md = self.md
        if getattr(self, "_variables", (None,))[0] is not md:
            self._variables = (md, {v.name: v for v in md.modelVariables})
        return self._variables[1]

    def variable(self, name, what="variable"):
        """The named variable; CosimError naming the ones there are if it does not exist."""
        v = self.variables.get(name)
        if v is None:
            raise CosimError(f"{self.name} ({self.fmu.name}) has no {what} {name!r}; "
                             f"{alternatives(name, sorted(self.variables), 'variables')} "
                             f"(its modelDescription.xml lists them)")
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

"""A co-simulation system as data: components (FMU instances), connections between their
ports, parameter values, the default experiment, and the rules that derive some parameters
from others. Built in code, read from SSP, written to SSP; checked against the FMUs' model
descriptions so that a wrong name fails early with a message naming the thing and what would
be right."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .component import Component, read_choices  # noqa: F401 - the system's parts, from here too
from .errors import CosimError, alternatives
from .python_components import PythonComponent, is_python_source
from .values import check_range, coerce, declared_range, shape  # noqa: F401 - the system's checks, from here too


def make_component(name, source, implementation="any", solver=None):
    """A component from its source: an FMU file (run through ``implementation``, with
    ``solver`` if Model Exchange), or a Python class (python_components.py)."""
    if not is_python_source(source):
        return Component(name, source, implementation, solver)
    if implementation != "any" or solver is not None:
        raise CosimError(f"component {name} is a Python object; implementation and solver are an FMU's")
    return PythonComponent(name, source)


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
    derived: list = field(default_factory=list)       # names of the DERIVATIONS that apply to this system
    pinned: set = field(default_factory=set)          # derived targets the user set explicitly
    metrics: list = field(default_factory=list)       # what its runs are measured by (metrics.py: named metrics' texts)
    workdir: object = field(default=None, repr=False, compare=False)  # a loaded .ssp's extracted files
    described: tuple = field(default=None, repr=False, compare=False)  # the system its description is of

    # ---- what it is
    def mark_described(self):
        """The description describes the system as it is now; describe() names what changes
        after (a swapped FMU, a setting, a connection), so that what is printed is what runs."""
        self.described = self._shape()

    def _shape(self):
        return ({n: c.md.modelName for n, c in self.components.items()},
                {n: dict(p) for n, p in self.parameters.items()}, list(self.connections))

    def changes(self):
        """What differs from the system the description was written of ([] if nothing, or if
        no description was marked): 'wing_aero is WingAeroQuasiSteady (was ...)', 'key = value'."""
        if self.described is None:
            return []
        models, params, conns = self.described
        out = []
        for n, c in self.components.items():
            if models.get(n) != c.md.modelName:
                out.append(f"{n} is {c.md.modelName}" + (f" (was {models[n]})" if n in models else " (added)"))
        out += [f"{n} removed" for n in models if n not in self.components]
        for n, p in self.parameters.items():
            for var, value in p.items():
                if params.get(n, {}).get(var, object()) != value:
                    out.append(f"{n}.{var} = {self._shown(n, var, value)}")
        added = [str(k) for k in self.connections if k not in conns]
        removed = [str(k) for k in conns if k not in self.connections]
        out += [f"connected {k}" for k in added] + [f"disconnected {k}" for k in removed]
        return out

    def _shown(self, inst, var, value):
        names = {v: k for k, v in (self.components[inst].choices.get(var) or {}).items()}
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return str(value)
        if isinstance(value, int) and value in names:
            return f"{names[value]} ({value})"
        return f"{value:g}"

    def describe(self):
        """The description, followed by what has changed since it was written."""
        text = self.description or f"the system {self.name}"
        changed = self.changes()
        return text if not changed else f"{text} Changed from that: {'; '.join(changed)}."

    # ---- building
    def add(self, name, fmu, fmu_only=False, implementation="any", solver=None):
        """Adds a component: an instance name and its FMU file (or a Python class:
        python_components.py, unless ``fmu_only``: what a system file names is an FMU, never code
        to import). implementation: the FMU's interface to run, "any" (co-simulation if it has it,
        else Model Exchange), "CoSimulation" or "ModelExchange"; solver: a Model Exchange
        component's (model_exchange.Solver)."""
        if name in self.components:
            raise CosimError(f"duplicate instance name {name!r}")
        if not name or not name.replace("_", "").isalnum():
            raise CosimError(f"instance name {name!r} must be a non-empty identifier")
        self.components[name] = (Component(name, fmu, implementation, solver) if fmu_only
                                 else make_component(name, fmu, implementation, solver))
        self.parameters.setdefault(name, {})
        return self

    def variant(self):
        """A copy to set differently: its own parameter tables, connections and derivations; the
        components (and the model descriptions they have read) shared."""
        import copy
        import dataclasses

        return dataclasses.replace(self, components=dict(self.components), connections=list(self.connections),
                                   parameters=copy.deepcopy(self.parameters), pinned=set(self.pinned), metrics=list(self.metrics),
                                   derived=list(self.derived))

    def component(self, name):
        """The named component; CosimError naming the system's instances otherwise."""
        c = self.components.get(name)
        if c is None:
            raise CosimError(f"unknown instance {name!r}; "
                             f"{alternatives(name, self.components, 'instances', limit=50)}")
        return c

    def connect(self, src, src_var, dst, dst_var=None):
        """Connects src.src_var to dst.dst_var (dst_var defaults to src_var), checked now."""
        c = Connection(src, src_var, dst, dst_var or src_var)
        self.check_connection(c)
        if any(k.dst == c.dst and k.dst_var == c.dst_var for k in self.connections):
            raise CosimError(f"input {c.dst}.{c.dst_var} is already connected")
        self.connections.append(c)
        if c.dst_var in self.parameters.get(c.dst, {}):
            self.connections.pop()
            raise CosimError(f"input {c.dst}.{c.dst_var} has a value set ({self.parameters[c.dst][c.dst_var]!r}), "
                             f"but connecting it from {c.src}.{c.src_var} sets it at every step: the value would "
                             f"have no effect; remove the value, or leave the input unconnected")
        return self

    def _refuse_connected(self, inst, var):
        """A connected input takes its source's value at every step: a value set for it would
        have no effect, so it is refused."""
        k = next((k for k in self.connections if k.dst == inst and k.dst_var == var), None)
        if k is not None:
            raise CosimError(f"{inst}.{var} is an input connected from {k.src}.{k.src_var}, which sets it at every "
                             f"step: a value given to it would have no effect; set the source's value, or "
                             f"give it a system without that connection")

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
            raise CosimError(f"{key!r}: expected <instance>.<variable>")
        comp = self.component(inst)
        v = comp.variable(var)
        if v.causality not in ("parameter", "input") or v.variability == "constant":
            raise CosimError(f"{key}: a {v.causality} cannot be set; settable are parameters and inputs")
        self._refuse_connected(inst, var)
        # a derived value is the rule's, not the user's: the FMU judges it at initialization (an
        # intermediate value while a user sets several sources is no error)
        self.parameters[inst][var] = coerce(v, value, key, comp.choices.get(var), check=not _derived,
                                            shape_=shape(comp, v, self.parameters.get(inst)))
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
        if v.type in ("Real", "Float32"):
            return float(v.start)
        if v.type in ("Integer", "Enumeration") or v.type[:3] in ("Int", "UIn"):
            return int(float(v.start))
        if v.type == "Boolean" and v.start is not None:
            return str(v.start).strip().lower() in ("true", "1")
        return v.start

    def add_derivation(self, name):
        """Applies a rule of DERIVATIONS to this system (values it derives from others)."""
        if name not in DERIVATIONS:
            raise CosimError(f"unknown derivation {name!r}; known: {', '.join(DERIVATIONS) or 'none'} (a rule is "
                             f"registered by the package that defines it: import it first)")
        if name not in self.derived:
            self.derived.append(name)
        self.derive()
        return self

    def applies(self, name):
        """Whether the derivation ``name`` applies to this system's models: every source and
        target it names is a variable of a component here (a swapped model may lack them)."""
        d = DERIVATIONS[name]
        return all(k.partition(".")[0] in self.components and
                   k.partition(".")[2] in self.components[k.partition(".")[0]].variables
                   for k in d.sources + d.targets)

    def derive(self, changed=None):
        """Recomputes the derived values (all, or those that depend on ``changed``). A rule that
        does not apply to these models (a swapped component lacks its variables) derives
        nothing, and the values it had derived are withdrawn (their FMUs' start values hold),
        unless pinned: they came from models that are no longer there."""
        for name in self.derived:
            d = DERIVATIONS[name]
            if not self.applies(name):
                for key in d.targets:
                    inst, _, var = key.partition(".")
                    if key not in self.pinned:
                        self.parameters.get(inst, {}).pop(var, None)
                continue
            if changed is not None and changed not in d.sources:
                continue
            for key, value in d.compute(self.value).items():
                if key not in self.pinned:
                    self.set(key, value, _derived=True)

    def use_solver(self, name, solver):
        """Runs a component through its FMU's Model Exchange interface with ``solver``
        (model_exchange.Solver), checked now."""
        old = self.component(name)
        if old.python:
            raise CosimError(f"component {name} is a Python object; a solver integrates a Model Exchange FMU")
        new = Component(name, old.fmu, "ModelExchange", solver)
        new.md  # noqa: B018 - reads and checks the FMU
        self.components[name] = new
        return self

    def swap(self, name, fmu):
        """Replace a component's FMU (or Python class), keeping its connections and parameters."""
        old = self.component(name)
        new = make_component(name, fmu)
        ports = {v.name: v for v in new.md.modelVariables}
        needed = sorted({k.src_var for k in self.connections if k.src == name} |
                        {k.dst_var for k in self.connections if k.dst == name})
        missing = [p for p in needed if p not in ports]
        if missing:
            offers = ", ".join(sorted(n for n, v in ports.items() if v.causality in ("input", "output")))
            raise CosimError(f"cannot swap {name} to {new.fmu.name}: it lacks the connected port(s) "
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
        """Raises CosimError if a connection does not join an output to an input of the same type."""
        a, b = self.component(c.src), self.component(c.dst)
        va, vb = a.variable(c.src_var, "output"), b.variable(c.dst_var, "input")
        if va.causality != "output":
            raise CosimError(f"connection {c}: {c.src}.{c.src_var} is a {va.causality}, not an output")
        if vb.causality != "input":
            what = "an output (output-to-output connection)" if vb.causality == "output" else f"a {vb.causality}"
            raise CosimError(f"connection {c}: {c.dst}.{c.dst_var} is {what}, not an input")
        if va.type != vb.type:
            raise CosimError(f"connection {c}: type mismatch, {va.type} to {vb.type}")

    def check(self):
        """Checks every component, connection and parameter against the FMUs; raises CosimError."""
        if not self.components:
            raise CosimError(f"system {self.name!r} has no components")
        for c in self.components.values():
            c.md  # noqa: B018 - reads and checks the FMU
        for k in self.connections:
            self.check_connection(k)
        check_times(self.start_time, self.stop_time, self.step)
        for inst, params in self.parameters.items():
            for var, value in params.items():
                self.component(inst).variable(var)
                self._refuse_connected(inst, var)
        return self


def check_times(start, stop, step):
    """Raises CosimError unless start < stop and the step is positive and finite."""
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise CosimError(f"step size must be positive and finite, got {step}")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise CosimError(f"start and stop time must be finite, got {start} and {stop}")
    if stop < start:
        raise CosimError(f"stop time {stop} is before start time {start}")


@dataclass(frozen=True)
class Derivation:
    """Parameters a system computes from others, so that they follow when a user sets the
    source (``--set``, a sweep, the API). ``compute(value)`` returns {target: value}, reading the
    system through ``value(key)``. The rule is stored by name in the SSPs this package writes
    and re-applied when they are read, so a rule must be registered (``register_derivation``)
    by the package that defines it before its systems are read; other tools get the values
    computed for the configuration exported."""
    name: str
    sources: tuple
    targets: tuple
    compute: object  # callable(value) -> {target: value}
    doc: str = ""


DERIVATIONS = {}  # name -> Derivation: the rules known in this process


def register_derivation(derivation):
    """Makes a Derivation known by its name (for System.add_derivation and SSP files); returns it."""
    known = DERIVATIONS.get(derivation.name)
    if known is not None and known != derivation:
        raise CosimError(f"a different derivation named {derivation.name!r} is registered already")
    DERIVATIONS[derivation.name] = derivation
    return derivation

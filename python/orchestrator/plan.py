"""What a run of a system will do, worked out before any FMU is loaded: the execution order
(from the FMUs' declared direct feedthrough), the links in transfer order, the recorded
columns, and the input signals on the step grid. The master hands a Plan to the compiled
loop (schedule.hpp), which executes it; the exported system FMU is written from one.

Gauss-Seidel sweeps the coupling in the order of the direct-feedthrough graph (an output that
depends on an input, per each FMU's ModelStructure): a component's inputs are set only after
the components it depends on within the step have their inputs set, so every input at t sees
its source's output at t. Where components feed each other both ways through outputs that
depend on other inputs than the ones fed back, the order is made variable by variable; a
cycle between variables is an algebraic loop and is refused, naming it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import CosimError
from .fmu import fmi_version
from .values import KINDS, NOT_SUPPORTED, coerce, element_names, kind, shape, size


def output_depends_on_inputs(comp, output_name):
    """Whether the output has direct feedthrough from any input (ModelStructure/Outputs; an
    output whose dependencies are not declared depends on everything)."""
    return bool(input_dependencies(comp, output_name))


def input_dependencies(comp, output_name):
    """The names of the inputs the output depends on within a step (ModelStructure/Outputs;
    every input where its dependencies are not declared; none for a name that is no output)."""
    for unknown in comp.md.outputs:
        if unknown.variable.name != output_name:
            continue
        deps = unknown.dependencies
        if deps is None:
            return {v.name for v in comp.md.modelVariables if v.causality == "input"}
        return {d.name for d in deps if d.causality == "input"}
    return set()


def _component_order(system):
    """Components in an order in which every component whose inputs feed another's input within
    the step comes first, or None where that graph of components has a cycle."""
    feeds = {}  # dst -> {src}: src's outputs reach dst's inputs within the step
    for k in system.connections:
        # dst's input is current at t only if its source's output is: when that output depends
        # directly on the source's inputs, the source's inputs must be set first
        if output_depends_on_inputs(system.components[k.src], k.src_var):
            feeds.setdefault(k.dst, set()).add(k.src)
    order, state = [], {}

    def visit(n):
        if state.get(n) == "done":
            return True
        if state.get(n) == "active":
            return False
        state[n] = "active"
        if not all(visit(src) for src in sorted(feeds.get(n, ()))):
            return False
        state[n] = "done"
        order.append(n)
        return True

    return order if all(visit(n) for n in system.components) else None


def transfer_order(system):
    """The connections in an order in which each is made after every connection into an input
    its source's output depends on within the step; raises CosimError naming an algebraic loop
    between variables (each output on it depends on the input before it)."""
    into = {(k.dst, k.dst_var): k for k in system.connections}
    before = {}
    for k in system.connections:
        deps = input_dependencies(system.components[k.src], k.src_var)
        before[k] = [into[(k.src, u)] for u in sorted(deps) if (k.src, u) in into]
    order, state = [], {}

    def visit(k, path):
        if state.get(k) == "done":
            return
        if state.get(k) == "active":
            flow = path[path.index(k):][::-1]  # the connections in the direction the values go
            deps = ", ".join(f"{n.src}.{n.src_var} on {c.dst}.{c.dst_var}" for c, n in zip(flow, flow[1:] + flow[:1]))
            raise CosimError(f"algebraic loop: {', '.join(str(c) for c in flow)} (within a step, {deps}: each "
                             f"output on it depends directly on the input before it)")
        state[k] = "active"
        for c in before[k]:
            visit(c, path + [k])
        state[k] = "done"
        order.append(k)

    for k in system.connections:
        visit(k, [])
    return order


def execution_order(system):
    """Components in an order in which every direct-feedthrough dependency within a step comes
    first (where the components alone admit one; otherwise the system's order, the links then
    ordered variable by variable: transfer_order); raises CosimError naming an algebraic loop
    between variables."""
    order = _component_order(system)
    if order is not None:
        return order
    transfer_order(system)  # (raises if the variables close a loop)
    return list(system.components)


@dataclass(frozen=True)
class Link:
    """The connected outputs of one kind (values.KINDS) of one source to inputs of one
    destination: one get, one set of n values (n > the references for FMI 3 arrays)."""
    src: str
    dst: str
    src_vr: tuple
    dst_vr: tuple
    kind: int = 0
    n: int = 0


@dataclass(frozen=True)
class Record:
    """Outputs of one kind of one component into columns of a recorded row (column 0 is the
    time), one column per value."""
    instance: str
    vr: tuple
    column: tuple
    kind: int = 0


@dataclass(frozen=True)
class Input:
    """A value of an input signal, set at communication point ``point`` (held until the next)."""
    point: int
    key: str
    instance: str
    vr: int
    value: object
    kind: int = 0
    ramp: tuple = None  # a float ramp from this point: (ta, va, tb, vb, until) (input_file.py)

    def value_at(self, t):
        """The value at time t (s) of a point this input covers: its ramp's, or its value."""
        if self.ramp is None:
            return self.value
        import numpy as np

        from .input_file import interpolate

        ta, va, tb, vb, _ = self.ramp
        return float(interpolate(np.array([ta, tb]), np.array([va, vb]), np.array([t]))[0][0])


@dataclass
class Plan:
    order: list                                   # instance names in execution (and step) order
    links: list = field(default_factory=list)     # [Link], in transfer order
    records: list = field(default_factory=list)   # [Record], in execution order
    inputs: list = field(default_factory=list)    # [Input], by point


def variable_kind(system, inst, var):
    """(kind, shape) of <inst>.<var>: how the loop moves it (values.kind) and its FMI 3 array
    shape (() for a scalar)."""
    comp = system.components[inst]
    v = comp.variable(var)
    return kind(fmi_version(comp.md), v, f"{inst}."), shape(comp, v, system.parameters.get(inst))


def layout(system, keys):
    """The recorded columns of the variables ``keys`` (<instance>.<variable>): their names (an
    array's values as name[i]), the kind of each, and {key: (first column, shape)}."""
    names, kinds, spans = [], [], {}
    for key in keys:
        inst, _, var = key.partition(".")
        k, shp = variable_kind(system, inst, var)
        spans[key] = (len(names), shp)
        names += element_names(key, shp)
        kinds += [k] * size(shp)
    return names, kinds, spans


def links(system, order):
    """The connections grouped by (source, destination, kind), destinations in execution order;
    where the components admit no such order (their variables do: execution_order), in
    transfer_order, consecutive connections of one source, destination and kind grouped."""
    by_component = _component_order(system) is not None
    groups = []  # [((src, dst, kind), ([src vr], [dst vr], [values]))]
    at = {}
    for k in (system.connections if by_component else transfer_order(system)):
        src, dst = system.components[k.src], system.components[k.dst]
        kind_a, shape_a = variable_kind(system, k.src, k.src_var)
        kind_b, shape_b = variable_kind(system, k.dst, k.dst_var)
        if kind_a != kind_b or shape_a != shape_b:
            raise CosimError(f"connection {k}: {KINDS[kind_a]}{list(shape_a) or ''} to "
                             f"{KINDS[kind_b]}{list(shape_b) or ''}; a connection joins values of one type and shape")
        key = (k.src, k.dst, kind_a)
        if by_component and key in at:
            g = groups[at[key]][1]
        elif not by_component and groups and groups[-1][0] == key:
            g = groups[-1][1]
        else:
            at[key] = len(groups)
            groups.append((key, g := ([], [], [0])))
        g[0].append(src.variable(k.src_var).valueReference)
        g[1].append(dst.variable(k.dst_var).valueReference)
        g[2][0] += size(shape_a)
    if by_component:
        rank = {n: i for i, n in enumerate(order)}
        groups.sort(key=lambda kv: rank[kv[0][1]])
    return [Link(s, d, tuple(a), tuple(b), kd, n[0] if n[0] != len(a) else 0) for (s, d, kd), (a, b, n) in groups]


def records(system, order, keys):
    """One batched read per component and kind of the recorded variables ``keys``
    (<instance>.<variable>), into the columns layout() gives them."""
    _, kinds, spans = layout(system, keys)
    out = []
    for name in order:
        groups = {}
        for key in keys:
            inst, _, var = key.partition(".")
            if inst != name:
                continue
            first, shp = spans[key]
            g = groups.setdefault(kinds[first], ([], []))
            g[0].append(system.components[name].variable(var).valueReference)
            g[1].extend(range(first + 1, first + 1 + size(shp)))
        out += [Record(name, tuple(vr), tuple(col), kd) for kd, (vr, col) in sorted(groups.items())]
    return out


def resolve_variables(system, variables):
    """The recorded variables: every output (None), or the given names, a short name being
    the one component's output of that name."""
    if variables is None:
        return [f"{c.name}.{v.name}" for c in system.components.values() for v in c.md.modelVariables
                if v.causality == "output" and v.type not in NOT_SUPPORTED]
    out = []
    for key in variables:
        if "." not in key:  # a short name: the one component whose output it is
            owners = [c.name for c in system.components.values()
                      if key in c.variables and c.variables[key].causality == "output"]
            if len(owners) != 1:
                raise CosimError(f"--variables {key}: " + (f"ambiguous, an output of {', '.join(owners)}; write "
                                                             f"{owners[0]}.{key} or {owners[1]}.{key}" if owners else
                                                             "no component has an output of that name; write "
                                                             "<instance>.<variable>"))
            key = f"{owners[0]}.{key}"
        inst, _, var = key.partition(".")
        system.component(inst).variable(var)
        variable_kind(system, inst, var)  # refuses a type the loop does not move
        out.append(key)
    return out


def resolve_inputs(system, inputs, origin, step, i0, i_end=2 ** 62):
    """{"<instance>.<input>": [(t, value), ...]}: signals played into unconnected scalar
    inputs of any type, held from each time on (zero-order hold; a value applies from the first
    communication point at or after its time, and from the run's first point if earlier).
    A table may also be an input file's Signal (input_file.py: interpolated or held, by the
    standard's rules), played up to point i_end. Returns [Input] by point; of two values for
    one point, the later one."""
    out = {}
    for key, table in inputs.items():
        inst, _, var = key.partition(".")
        v = system.component(inst).variable(var, "input")
        if v.causality != "input":
            raise CosimError(f"--input {key}: a signal drives an input; {key} is a {v.causality}")
        k, shp = variable_kind(system, inst, var)
        if shp:
            raise CosimError(f"--input {key}: an array input of shape {shp}; a signal drives a scalar input")
        if any(c.dst == inst and c.dst_var == var for c in system.connections):
            raise CosimError(f"--input {key}: the input is connected; a signal drives only unconnected inputs")
        if hasattr(table, "points"):  # an input file's Signal: its own rules (input_file.py)
            if table.continuous and k > 1:
                raise CosimError(f"--input-file {key}: a continuous input of type {v.type}; interpolated are Float "
                                 f"inputs")
            table = [(origin + i * step, value, i, ramp) for i, value, ramp in table.points(origin, step, i0, i_end)]
        else:
            table = [(t, value, None, None) for t, value in table]
        times = [float(t) for t, *_ in table]
        if not table or any(not math.isfinite(t) for t in times) or times != sorted(times):
            raise CosimError(f"--input {key}: the times must be finite and increasing")
        if abs(times[0] - origin) / step > 2 ** 62 or abs(times[-1] - origin) / step > 2 ** 62:
            raise CosimError(f"--input {key}: a time of {max(times, key=abs):g} s is beyond any step of this "
                             f"run's grid")
        for t, value, i, ramp in table:
            if k == 0:
                value = float(value)
                if not math.isfinite(value):
                    raise CosimError(f"--input {key}: value {value} at t = {t} is not finite")
            else:
                value = coerce(v, value, f"--input {key} at t = {t:g} s", check=False)
            if i is None:
                i = max(i0, math.ceil((float(t) - origin) / step - 1e-9))
            # the latest for a point wins
            out.setdefault(i, {})[key] = Input(i, key, inst, v.valueReference, value, k, ramp)
    return [u for i in sorted(out) for u in out[i].values()]


def plan(system, keys=(), inputs=None, origin=None, step=None, i0=0, i_end=2 ** 62):
    """The Plan of a run of ``system`` recording the variables ``keys`` (<instance>.<variable>:
    every value of an array), with input signals (see
    resolve_inputs) on the grid origin + i step from point i0."""
    order = execution_order(system)
    origin = system.start_time if origin is None else origin
    step = system.step if step is None else step
    return Plan(order, links(system, order), records(system, order, list(keys)),
                resolve_inputs(system, inputs or {}, origin, step, i0, i_end))


def link_additions(system, plan_, added, origin, step):
    """[(link index, element, first point, values)] of signals added to connected Float64 inputs:
    ``added`` = {key: (t, values)}, one value per communication point from t (on the grid
    origin + i step), added to the value the input's connection brings it (the compiled loop's
    Link additions). CosimError naming what is wrong."""
    import numpy as np

    out = []
    for key, (t_first, values) in added.items():
        inst, _, var = key.partition(".")
        v = system.component(inst).variable(var)
        if v.causality != "input" or not any(k.dst == inst and k.dst_var == var for k in system.connections):
            raise CosimError(f"a signal added to {key}: it is a{'n' if v.causality[0] in 'aeiou' else ''} "
                             f"{v.causality}{' and not connected' if v.causality == 'input' else ''}; a signal is "
                             f"added to a connected input (an unconnected one is played: inputs=)")
        # (value references are per type in FMI 2: the input's own is looked for among the Float64 links)
        found = [(j, L) for j, L in enumerate(plan_.links)
                 if L.kind == 0 and L.dst == inst and v.valueReference in L.dst_vr]
        if v.type not in ("Real", "Float64") or not found or (found[0][1].n and found[0][1].n != len(found[0][1].dst_vr)):
            raise CosimError(f"a signal added to {key}: a {v.type} input; a signal is added to a scalar Float64 one")
        j, L = found[0]
        k = (float(t_first) - origin) / step
        if abs(k - round(k)) > 1e-6:
            raise CosimError(f"a signal added to {key} starts at {t_first}, not on the step grid from {origin}")
        values = np.asarray(values, dtype=float)
        if values.ndim != 1 or not np.all(np.isfinite(values)):
            raise CosimError(f"a signal added to {key}: give one finite value per communication point")
        out.append((j, L.dst_vr.index(v.valueReference), int(round(k)), values.tolist()))
    return out

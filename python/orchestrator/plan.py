"""What a run of a system will do, worked out before any FMU is loaded: the execution order
(from the FMUs' declared direct feedthrough), the links in transfer order, the recorded
columns, and the input signals on the step grid. The master hands a Plan to the compiled
loop (schedule.hpp), which executes it; the exported system FMU is written from one.

Gauss-Seidel sweeps the coupling in the order of the direct-feedthrough graph (an output that
depends on an input, per each FMU's ModelStructure): a component's inputs are set only after
the components it depends on within the step have their inputs set, so every input at t sees
its source's output at t. A cycle in that graph is an algebraic loop and is refused, naming it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import WriggleError


def output_depends_on_inputs(comp, output_name):
    """Whether the output has direct feedthrough from any input (ModelStructure/Outputs; an
    output whose dependencies are not declared depends on everything)."""
    for unknown in comp.md.outputs:
        if unknown.variable.name != output_name:
            continue
        deps = unknown.dependencies
        if deps is None:
            return True
        return any(d.causality == "input" for d in deps)
    return False


def execution_order(system):
    """Components in an order in which every direct-feedthrough dependency within a step
    comes first; raises WriggleError naming an algebraic loop."""
    names = list(system.components)
    feeds = {}  # dst -> {src: the connection}: src's outputs reach dst's inputs within the step
    for k in system.connections:
        # dst's input is current at t only if its source's output is: when that output depends
        # directly on the source's inputs, the source's inputs must be set first
        if output_depends_on_inputs(system.components[k.src], k.src_var):
            feeds.setdefault(k.dst, {})[k.src] = k
    order, state = [], {}

    def visit(n, path):
        if state.get(n) == "done":
            return
        if state.get(n) == "active":
            loop = path[path.index(n):] + [n]
            hops = " -> ".join(f"{feeds[b][a].src}.{feeds[b][a].src_var} => {b}" for a, b in zip(loop, loop[1:]))
            raise WriggleError(f"algebraic loop: {hops} (every component on it has direct feedthrough)")
        state[n] = "active"
        for src in feeds.get(n, {}):
            visit(src, path + [n])
        state[n] = "done"
        order.append(n)

    for n in names:
        visit(n, [])
    return order


@dataclass(frozen=True)
class Link:
    """The connected outputs of one source to inputs of one destination: one get, one set."""
    src: str
    dst: str
    src_vr: tuple
    dst_vr: tuple


@dataclass(frozen=True)
class Record:
    """Outputs of one component into columns of a recorded row (column 0 is the time)."""
    instance: str
    vr: tuple
    column: tuple


@dataclass(frozen=True)
class Input:
    """A value of an input signal, set at communication point ``point`` (held until the next)."""
    point: int
    key: str
    instance: str
    vr: int
    value: float


@dataclass
class Plan:
    order: list                                   # instance names in execution (and step) order
    links: list = field(default_factory=list)     # [Link], in transfer order
    records: list = field(default_factory=list)   # [Record], in execution order
    inputs: list = field(default_factory=list)    # [Input], by point


def links(system, order):
    """The connections grouped by (source, destination), destinations in execution order."""
    groups = {}
    for k in system.connections:
        src, dst = system.components[k.src], system.components[k.dst]
        g = groups.setdefault((k.src, k.dst), ([], []))
        g[0].append(src.variable(k.src_var).valueReference)
        g[1].append(dst.variable(k.dst_var).valueReference)
    rank = {n: i for i, n in enumerate(order)}
    return [Link(s, d, tuple(a), tuple(b)) for (s, d), (a, b) in sorted(groups.items(), key=lambda kv: rank[kv[0][1]])]


def records(system, order, columns):
    """One batched read per component of the recorded ``columns`` (<instance>.<variable>)."""
    out = []
    for name in order:
        idx = [j for j, key in enumerate(columns) if key.partition(".")[0] == name]
        if idx:
            comp = system.components[name]
            out.append(Record(name, tuple(comp.variable(columns[j].partition(".")[2]).valueReference for j in idx),
                              tuple(j + 1 for j in idx)))
    return out


def resolve_variables(system, variables):
    """The recorded columns: every Real output (None), or the given names, a short name being
    the one component's output of that name."""
    if variables is None:
        return [f"{c.name}.{v.name}" for c in system.components.values() for v in c.md.modelVariables
                if v.causality == "output" and v.type == "Real"]
    out = []
    for key in variables:
        if "." not in key:  # a short name: the one component whose output it is
            owners = [c.name for c in system.components.values()
                      if key in c.variables and c.variables[key].causality == "output"]
            if len(owners) != 1:
                raise WriggleError(f"--variables {key}: " + (f"ambiguous, an output of {', '.join(owners)}; write "
                                                             f"{owners[0]}.{key} or {owners[1]}.{key}" if owners else
                                                             "no component has an output of that name; write "
                                                             "<instance>.<variable>"))
            key = f"{owners[0]}.{key}"
        inst, _, var = key.partition(".")
        v = system.component(inst).variable(var)
        if v.type != "Real":
            raise WriggleError(f"{key} is of type {v.type}; only Real variables are recorded")
        out.append(key)
    return out


def resolve_inputs(system, inputs, origin, step, i0):
    """{"<instance>.<input>": [(t, value), ...]}: signals played into unconnected Real inputs,
    held from each time on (zero-order hold; a value applies from the first communication
    point at or after its time, and from the run's first point if earlier). Returns [Input]
    by point; of two values for one point, the later one."""
    out = {}
    for key, table in inputs.items():
        inst, _, var = key.partition(".")
        v = system.component(inst).variable(var, "input")
        if v.causality != "input" or v.type != "Real":
            raise WriggleError(f"--input {key}: a signal can drive a Real input; {key} is a {v.causality} of type "
                               f"{v.type}")
        if any(k.dst == inst and k.dst_var == var for k in system.connections):
            raise WriggleError(f"--input {key}: the input is connected; a signal drives only unconnected inputs")
        times = [float(t) for t, _ in table]
        if not table or any(not math.isfinite(t) for t in times) or times != sorted(times):
            raise WriggleError(f"--input {key}: the times must be finite and increasing")
        if abs(times[0] - origin) / step > 2 ** 62 or abs(times[-1] - origin) / step > 2 ** 62:
            raise WriggleError(f"--input {key}: a time of {max(times, key=abs):g} s is beyond any step of this "
                               f"run's grid")
        for t, value in table:
            value = float(value)
            if not math.isfinite(value):
                raise WriggleError(f"--input {key}: value {value} at t = {t} is not finite")
            i = max(i0, math.ceil((float(t) - origin) / step - 1e-9))
            out.setdefault(i, {})[key] = Input(i, key, inst, v.valueReference, value)  # the latest for a point wins
    return [u for i in sorted(out) for u in out[i].values()]


def plan(system, columns=(), inputs=None, origin=None, step=None, i0=0):
    """The Plan of a run of ``system`` recording ``columns``, with input signals (see
    resolve_inputs) on the grid origin + i step from point i0."""
    order = execution_order(system)
    origin = system.start_time if origin is None else origin
    step = system.step if step is None else step
    return Plan(order, links(system, order), records(system, order, list(columns)),
                resolve_inputs(system, inputs or {}, origin, step, i0))

"""What a run is measured by: named metrics over any signal of the system, and functions of the
result. A metric has a name and gives one number in SI units (a settling time in s, an
overshoot in percent); run, sweep and Monte Carlo report it by that name, and a sweep's CSV has
a column of it.

A named metric is written ``[NAME=]KIND:VARIABLE[+VARIABLE...][@T0:T1][,band=B][,target=R]``,
over the communication points (every step, not only the rows a run writes) in the window
[T0, T1] (s; default the whole run; either end may be left out):

- ``final``: the value at the window's last point;
- ``mean``, ``rms``: the mean and the root mean square over the window's points;
- ``peak``: the largest magnitude; ``min``, ``max``;
- ``excursion``: the largest Euclidean distance of the variables (one or several, of one unit)
  from their values at the window's first point, or from ``target`` (one value for every
  variable, or one per variable separated by '/');
- ``settling``: the time from the window's start after which every point lies within ``band``
  of ``target`` (default: the final value); ``band`` absolute (in the variable's unit, or with
  a unit: 1deg) or relative to the step, ``2%`` of |target - x(T0)|; NaN when the last point is
  outside the band (never settled);
- ``overshoot``: how far the variable goes past ``target`` (default: the final value) in the
  direction of the step from x(T0), in percent of |target - x(T0)|; 0 if it never does.

Values may carry units (``band=1deg``, ``target=5mm``, ``@1:2`` in s). NAME defaults to
KIND_VARIABLE. A metric is NaN where the run did not cover its window to the end (a window
past the stop time, a run that failed or was interrupted before it).

A function metric is ``[NAME=]FILE.py:function`` (or ``module:function``): the function takes the
RunResult (``time`` and the recorded columns, ``r["rigid_body.roll"]``) and returns a number,
named NAME or the function's name.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .errors import CosimError, alternatives
from .observers import Observer
from .units import parse_quantity, variable_unit

KINDS = ("final", "mean", "rms", "peak", "min", "max", "excursion", "settling", "overshoot")
_SPEC = re.compile(r"(?:(?P<name>[A-Za-z_][\w.]*)=)?(?P<kind>[a-z]+):(?P<vars>[^@,]+)(?:@(?P<window>[^,]*))?"
                   r"(?P<options>(?:,[^,]*)*)")


@dataclass(frozen=True)
class Metric:
    """A named metric over the system's variables (see the module's docstring); SI units."""
    name: str
    kind: str
    variables: tuple            # <instance>.<variable>
    t0: float = -math.inf       # s: the window
    t1: float = math.inf
    band: float = None          # settling: absolute half-width, or with relative, a fraction of the step
    relative: bool = False
    target: tuple = None        # settling, overshoot, excursion: the reference (one value per variable)
    unit: str = ""              # of the metric's value

    def value(self, t, x):
        """The metric of the window's points: t (n,) s, x (n, k) the variables' values."""
        m = (t >= self.t0) & (t <= self.t1)
        t, x = t[m], x[m]
        if len(t) == 0:
            return math.nan
        if self.kind == "excursion":
            ref = x[0] if self.target is None else np.asarray(self.target, dtype=float)
            return float(np.max(np.linalg.norm(x - ref, axis=1)))
        y = x[:, 0]
        if self.kind == "final":
            return float(y[-1])
        if self.kind == "mean":
            return float(np.mean(y))
        if self.kind == "rms":
            return float(np.sqrt(np.mean(y * y)))
        if self.kind == "peak":
            return float(np.max(np.abs(y)))
        if self.kind == "min":
            return float(np.min(y))
        if self.kind == "max":
            return float(np.max(y))
        target = float(y[-1]) if self.target is None else float(self.target[0])
        step = target - float(y[0])
        if self.kind == "overshoot":
            if step == 0:
                return math.nan
            beyond = float(np.max((y - target) * math.copysign(1.0, step)))
            return 100.0 * max(0.0, beyond) / abs(step)
        band = self.band * abs(step) if self.relative else self.band
        outside = np.flatnonzero(np.abs(y - target) > band)
        if len(outside) == 0:
            return 0.0
        if outside[-1] == len(y) - 1:
            return math.nan  # outside the band at the last point: never settled
        return float(t[outside[-1] + 1] - t[0])


@dataclass(frozen=True)
class FunctionMetric:
    """A function of the run's result, named by ``source`` (FILE.py:function or module:function)."""
    name: str
    source: str

    def function(self):
        from .python_components import load_module

        where, _, fname = self.source.rpartition(":")
        module = load_module(where, f"metric {self.source}")
        f = getattr(module, fname, None)
        if not callable(f):
            found = sorted(n for n, v in vars(module).items() if callable(v) and not n.startswith("_"))
            raise CosimError(f"metric {self.source}: {where} has no function {fname!r}; "
                             f"{alternatives(fname, found, 'functions')}")
        return f

    def values(self, result):
        """{name: number} of this function on ``result``."""
        try:
            out = self.function()(result)
        except CosimError:
            raise
        except Exception as exc:
            raise CosimError(f"metric {self.source} failed: {type(exc).__name__}: {exc}".splitlines()[0]) from None
        if isinstance(out, bool) or not isinstance(out, (int, float, np.integer, np.floating)):
            raise CosimError(f"metric {self.source} returned {out!r}, not a number (one function gives one "
                             f"number; give several --metric for several)")
        return {self.name: float(out)}


def is_function(text):
    """Whether a metric's text names a function (FILE.py:function or module.sub:function)."""
    body = text.partition("=")[2] if re.match(r"[A-Za-z_][\w.]*=", text) else text
    head, sep, tail = body.rpartition(":")
    return bool(sep) and tail.isidentifier() and (head.endswith(".py") or
                                                  ("." in head and all(p.isidentifier() for p in head.split("."))))


def _variable(system, key, text):
    inst, _, var = key.partition(".")
    comp = system.components.get(inst)
    if comp is None or not var:
        raise CosimError(f"metric {text}: unknown variable {key!r}; write <instance>.<variable>, "
                         f"{alternatives(inst, system.components, 'instances')}")
    v = comp.variables.get(var)
    if v is None:
        raise CosimError(f"metric {text}: {inst} has no variable {var!r}; "
                         f"{alternatives(var, sorted(comp.variables), 'variables')}")
    if v.type not in ("Real", "Float64", "Float32", "Integer", "Int32", "Int64", "Boolean"):
        raise CosimError(f"metric {text}: {key} is of type {v.type}; a metric reads numbers")
    return variable_unit(v) if v.type in ("Real", "Float64", "Float32") else ""


def parse(text, system):
    """A Metric or FunctionMetric from its text, checked against ``system``; CosimError naming
    what is wrong and what would be right."""
    text = str(text).strip()
    if is_function(text):
        name, _, source = text.rpartition("=") if re.match(r"[A-Za-z_][\w.]*=", text) else ("", "", text)
        return FunctionMetric(name or source.rpartition(":")[2], source)
    m = _SPEC.fullmatch(text)
    if not m:
        raise CosimError(f"metric {text!r}: write KIND:INSTANCE.VARIABLE[@T0:T1][,band=B][,target=R] (KIND one of "
                         f"{', '.join(KINDS)}), or FILE.py:function")
    kind = m.group("kind")
    if kind not in KINDS:
        raise CosimError(f"metric {text}: unknown kind {kind!r}; {alternatives(kind, KINDS, 'kinds')}")
    keys = tuple(k.strip() for k in m.group("vars").split("+"))
    units = [_variable(system, k, text) for k in keys]
    if len(keys) > 1 and kind != "excursion":
        raise CosimError(f"metric {text}: {kind} reads one variable; only excursion takes several (a+b+c)")
    if len(set(units)) > 1:
        raise CosimError(f"metric {text}: the variables are in different units ({', '.join(units)}); "
                         f"an excursion adds them as one vector")
    unit = units[0]
    t0, t1 = -math.inf, math.inf
    if m.group("window") is not None:
        a, sep, b = m.group("window").partition(":")
        if not sep:
            raise CosimError(f"metric {text}: write the window as @T0:T1 (s; either may be left out)")
        t0 = parse_quantity(a, "s", f"metric {text}: window start") if a.strip() else t0
        t1 = parse_quantity(b, "s", f"metric {text}: window end") if b.strip() else t1
        if not t0 <= t1:
            raise CosimError(f"metric {text}: the window ends before it starts")
    options = {}
    for item in filter(None, (o.strip() for o in m.group("options").split(","))):
        key, sep, value = item.partition("=")
        if not sep or key not in ("band", "target"):
            raise CosimError(f"metric {text}: unknown option {item!r}; the options are band=B and target=R")
        options[key] = value.strip()
    band, relative, target = None, False, None
    if "band" in options:
        if kind != "settling":
            raise CosimError(f"metric {text}: band= is for settling")
        b = options["band"]
        if b.endswith("%"):
            band, relative = parse_quantity(b[:-1], "", f"metric {text}: band") / 100.0, True
        else:
            band = parse_quantity(b, unit, f"metric {text}: band")
        if not band > 0 or not math.isfinite(band):
            raise CosimError(f"metric {text}: the band must be a positive finite number")
    elif kind == "settling":
        raise CosimError(f"metric {text}: settling needs its band: ,band=0.5deg (absolute) or ,band=2% (of the step)")
    if "target" in options:
        if kind not in ("settling", "overshoot", "excursion"):
            raise CosimError(f"metric {text}: target= is for settling, overshoot and excursion")
        parts = options["target"].split("/")
        if len(parts) not in (1, len(keys)):
            raise CosimError(f"metric {text}: give one target, or one per variable ({len(keys)}) separated by '/'")
        target = tuple(parse_quantity(p, unit, f"metric {text}: target") for p in parts) * (len(keys) // len(parts))
    shown = {"settling": "s", "overshoot": "%"}.get(kind, unit)
    name = m.group("name") or f"{kind}_{'+'.join(keys)}"
    return Metric(name, kind, keys, t0, t1, band, relative, target, shown)


def parse_all(texts, system):
    """The metrics of several texts (or metrics already parsed), each once; CosimError if two
    different ones share a name."""
    out = []
    for t in texts:
        m = t if isinstance(t, (Metric, FunctionMetric)) else parse(t, system)
        if m not in out:
            out.append(m)
    names = [x.name for x in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CosimError(f"two metrics are named {twice[0]!r}; name one NAME=KIND:VARIABLE")
    return out


class Measure(Observer):
    """The named metrics as an observer of a run: it keeps their variables' values in their
    windows and puts {name: value} into ``result.metrics`` when the run ends (NaN where the run
    ended before the window's end)."""

    def __init__(self, metrics):
        self.metrics = [m for m in metrics if isinstance(m, Metric)]
        self.keys = sorted({k for m in self.metrics for k in m.variables})
        self.blocks = []
        self.t0 = min((m.t0 for m in self.metrics), default=0.0)
        self.t1 = max((m.t1 for m in self.metrics), default=0.0)

    def variables(self, master):
        return list(self.keys)

    def observe(self, time, values):
        k = (time >= self.t0) & (time <= self.t1)
        if k.any():
            self.blocks.append((time[k].copy(), values[k].copy()))

    def finish(self, result):
        t = np.concatenate([b[0] for b in self.blocks]) if self.blocks else np.empty(0)
        x = np.concatenate([b[1] for b in self.blocks]) if self.blocks else np.empty((0, len(self.keys)))
        end = t[-1] if len(t) else -math.inf
        for m in self.metrics:
            cols = [self.keys.index(k) for k in m.variables]
            # over a window the run covered to its end; a whole-run metric of a complete run
            covered = result.completed if math.isinf(m.t1) else end >= m.t1 - 1e-9 * max(1.0, abs(m.t1))
            result.metrics[m.name] = m.value(t, x[:, cols]) if covered else math.nan
        self.blocks = []


def evaluate(metrics, result):
    """Adds the function metrics' values to ``result.metrics`` (NaN for a run that did not
    complete); returns result.metrics."""
    for f in (m for m in metrics if isinstance(m, FunctionMetric)):
        if f.name in result.metrics:
            raise CosimError(f"metric {f.source}: another metric is already named {f.name!r}")
        result.metrics.update(f.values(result) if result.completed else {f.name: math.nan})
    return result.metrics


def describe(metrics, values):
    """Lines for a person: each metric's name, value and unit (SI)."""
    named = {m.name: m for m in metrics if isinstance(m, Metric)}
    lines = []
    for k, v in values.items():
        m = named.get(k)
        line = f"{k} = {v:.6g}" + (f" {m.unit}" if m is not None and m.unit else "")
        if m is not None and m.kind == "settling" and math.isnan(v):
            line += " (not settled: outside the band at the window's end)"
        lines.append(line)
    return lines

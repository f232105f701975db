"""A Python object as a component of the master, connected like an FMU, in the same schedule,
on the same time grid and into the same results.

A Python model is a class (instantiated once per run, with no arguments) that names its
Float variables with their start values and steps:

    class Gain:
        inputs = {"u": 0.0}                 # name: start value
        outputs = {"y": 0.0}
        parameters = {"k": 2.0}
        units = {"u": "rad", "y": "N.m", "k": "N.m/rad"}   # optional
        descriptions = {"k": "the gain"}                    # optional

        def initialize(self, t):   # optional: after the parameters and start values are set
            self.y = 0.0

        def step(self, t, h):      # [t, t + h]: reads the inputs, writes the outputs
            self.y = self.k * self.u

Every variable is an attribute of the object, a float (an output must hold an int or float
number: a bool, a text or an array is refused; ``step`` and ``initialize`` are plain methods,
not generators or coroutines, whose bodies would never run). The outputs are what the object
holds after its step (or its initialize), so no output depends directly on an input within a step,
as for most co-simulation FMUs: a component of this kind closes any loop. The compiled loop
calls the object through three C entry points (ctypes callbacks standing for fmi2DoStep,
fmi2GetReal and fmi2SetReal), so it runs in the same schedule as the FMUs. An exception, an
output that is not a finite number, is an FMI error with the object's own message.

A component names its class as ``path/to/file.py:Class`` (or ``module:Class``), or is the class
object itself. A sweep sends its source to its workers (shipping.py). Exporting, SSP files, FMU
states and cross-checks need FMUs: build the class as one with pythonfmu."""
from __future__ import annotations

import ctypes
import importlib
import importlib.util
import inspect
import math
import numbers
import sys
from pathlib import Path

from fmpy.model_description import CoSimulation, ModelDescription, ScalarVariable, Unknown

from .errors import CosimError
from .component import Component
from .instances import Running

_STEP = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
_VALUES = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t,
                           ctypes.POINTER(ctypes.c_double))
_OK, _ERROR = 0, 3
CAUSALITIES = ("inputs", "outputs", "parameters")


def _scalar_array(x):
    """Whether x is a numpy array of one integer or float number (shape ())."""
    return getattr(x, "shape", None) == () and getattr(getattr(x, "dtype", None), "kind", "") in "iuf" \
        and hasattr(x, "dtype")


def is_python_source(source):
    """Whether a component's source names a Python class (a class, or '<file.py or module>:Class')."""
    if isinstance(source, type):
        return True
    text = str(source)
    head, sep, tail = text.rpartition(":")
    return bool(sep) and tail.isidentifier() and (head.endswith(".py") or all(p.isidentifier() for p in head.split(".")))


def load_module(where, what):
    """The module a source's first part names: a file path ending in .py (imported once per
    process, its folder on the import path) or a module name; CosimError starting with
    ``what`` if it is missing or its import fails."""
    if where.endswith(".py"):
        path = Path(where)
        if not path.is_file():
            raise CosimError(f"{what}: file not found: {path}")
        module_name = f"_python_component_{abs(hash(str(path.resolve())))}"
        module = sys.modules.get(module_name)
        if module is None or getattr(module, "__file__", None) != str(path.resolve()):
            spec = importlib.util.spec_from_file_location(module_name, path.resolve())
            module = importlib.util.module_from_spec(spec)
            # its own modules beside it import as they would from a script: first while it loads,
            # and, for an import inside its methods, at the end of the path while it lives
            folder = str(path.resolve().parent)
            sys.path.insert(0, folder)
            try:
                spec.loader.exec_module(module)
            except Exception as exc:
                raise CosimError(f"{what}: importing {path} failed: {type(exc).__name__}: {exc}") from None
            finally:
                sys.path.remove(folder)
            if folder not in sys.path:
                sys.path.append(folder)
            sys.modules[module_name] = module
        return module
    try:
        return importlib.import_module(where)
    except Exception as exc:
        raise CosimError(f"{what}: cannot import {where} ({type(exc).__name__}: {exc})") from None


def load_class(source):
    """The class a source names; CosimError naming what is missing."""
    if isinstance(source, type):
        return source
    where, _, name = str(source).rpartition(":")
    module = load_module(where, f"Python component {source}")
    cls = getattr(module, name, None)
    if not isinstance(cls, type):
        from .errors import alternatives

        found = sorted(n for n, v in vars(module).items() if isinstance(v, type) and hasattr(v, "step"))
        raise CosimError(f"Python component {source}: {where} has no class {name!r}; "
                         f"{alternatives(name, found, 'classes with a step method')}")
    return cls


def model_description(cls, source):
    """The fmpy ModelDescription of a Python model class: Float variables, value references in
    the order inputs, outputs, parameters; outputs with no direct dependency on any input."""
    if not callable(getattr(cls, "step", None)):
        raise CosimError(f"Python component {source}: {cls.__name__} has no step(self, t, h) method")
    for method in ("step", "initialize"):
        fn = getattr(cls, method, None)
        if fn is not None and (inspect.isgeneratorfunction(fn) or inspect.iscoroutinefunction(fn)
                               or inspect.isasyncgenfunction(fn)):
            raise CosimError(f"Python component {source}: {cls.__name__}.{method} is a generator or coroutine "
                             f"function (it has yield, or is async), so calling it would run none of its body; "
                             f"write it as a plain method")
    units = dict(getattr(cls, "units", None) or {})
    texts = dict(getattr(cls, "descriptions", None) or {})
    md = ModelDescription(fmiVersion="2.0", modelName=cls.__name__, instantiationToken=f"python:{source}",
                          description=(cls.__doc__ or "").strip().split("\n")[0],
                          coSimulation=CoSimulation(modelIdentifier=cls.__name__))
    seen = {}
    for group, causality, variability in (("inputs", "input", "continuous"), ("outputs", "output", "continuous"),
                                          ("parameters", "parameter", "tunable")):
        table = getattr(cls, group, None) or {}
        if not isinstance(table, dict):
            raise CosimError(f"Python component {source}: {cls.__name__}.{group} must be a dict of name: start "
                             f"value, not {type(table).__name__}")
        for name, start in table.items():
            if not (isinstance(name, str) and name.isidentifier()):
                raise CosimError(f"Python component {source}: {group} name {name!r} is not an identifier")
            if name in seen:
                raise CosimError(f"Python component {source}: {name} is in both {seen[name]} and {group}")
            if isinstance(start, bool) or not isinstance(start, (int, float)) or not math.isfinite(start):
                raise CosimError(f"Python component {source}: {group[:-1]} {name} starts at {start!r}; a Python "
                                 f"component's variables are Float, with a finite start value")
            seen[name] = group
            v = ScalarVariable(name=name, valueReference=len(md.modelVariables), type="Real",
                               causality=causality, variability=variability,
                               initial="exact" if causality != "input" else None, start=repr(float(start)),
                               unit=units.get(name), description=texts.get(name))
            md.modelVariables.append(v)
            if causality == "output":
                md.outputs.append(Unknown(index=len(md.modelVariables), variable=v, dependencies=[]))
    unknown = sorted((set(units) | set(texts)) - set(seen))
    if unknown:
        raise CosimError(f"Python component {source}: units or descriptions of {', '.join(unknown)}, which are "
                         f"not among its inputs, outputs and parameters")
    return md


class PythonComponent(Component):
    """A component whose model is a Python class (see the module's docstring). ``fmu`` is the
    file that holds it, for messages; ``source`` names the class."""

    python = True

    def __init__(self, name, source):
        self.source = source if isinstance(source, type) else str(source)
        where = self.source.__module__ if isinstance(source, type) else str(source).rpartition(":")[0]
        super().__init__(name, Path(where))
        self._cls = None

    def __repr__(self):
        return f"PythonComponent({self.name!r}, {self.label!r})"

    @property
    def label(self):
        """The class as the component names it: file.py:Class or module:Class."""
        s = self.source
        return f"{s.__module__}:{s.__qualname__}" if isinstance(s, type) else s

    @property
    def cls(self):
        if self._cls is None:
            self._cls = load_class(self.source)
        return self._cls

    @property
    def md(self):
        if self._md is None:
            self._md = model_description(self.cls, self.label)
        return self._md

    @property
    def choices(self):
        return {}

    def __getstate__(self):  # (to a sweep's worker: the class is imported there again)
        state = dict(self.__dict__)
        if not isinstance(self.source, type):
            state["_cls"], state["_md"] = None, None
        state.pop("_variables", None)
        return state


def refuse(system, what):
    """A one-line CosimError if ``system`` has a Python component: ``what`` needs FMUs."""
    for comp in system.components.values():
        if comp.python:
            raise CosimError(f"component {comp.name} is a Python object ({comp.label}); {what} takes FMUs: build it "
                             f"as one (pythonfmu builds an FMU from a Python class)")


class PythonInstance(Running):
    """A running Python component, as the master's Instance: the object, its variables by value
    reference, and the C entry points the compiled loop calls."""

    python = True
    version = 2
    c = 0  # (the entry points are bound to this instance; the loop's instance pointer is unused)

    def __init__(self, comp, start):
        self.comp, self.name, self.failed, self.log = comp, comp.name, False, []
        self.interrupted = False  # a KeyboardInterrupt in its own code: the run is interrupted, not failed
        self.names = [v.name for v in comp.md.modelVariables]
        self.time = float(start)
        try:
            self.obj = comp.cls()
        except Exception as exc:
            raise CosimError(f"{self.name}: {comp.label}() failed: {type(exc).__name__}: {exc}") from None
        for v in comp.md.modelVariables:
            setattr(self.obj, v.name, float(v.start))
        self.fmu = self  # (what the master calls for initialization)
        self._entry = {"fmi2DoStep": _STEP(self._do_step), "fmi2GetReal": _VALUES(self._get_real),
                       "fmi2SetReal": _VALUES(self._set_real)}

    # ---- the master's side
    def address(self, name):
        fn = self._entry.get(name)
        return ctypes.cast(fn, ctypes.c_void_p).value if fn is not None else 0

    def set_value(self, var, value):
        setattr(self.obj, var.name, float(value))

    def get_value(self, var, n=1):
        return float(getattr(self.obj, var.name))

    def enterInitializationMode(self):
        pass

    def exitInitializationMode(self):
        init = getattr(self.obj, "initialize", None)
        if init is not None and self._guard(f"{type(self.obj).__name__}.initialize", init, self.time) != _OK:
            if self.interrupted:
                raise KeyboardInterrupt(f"interrupted in {self.name}'s initialize")
            raise RuntimeError(self.last_error())

    def last_error(self):
        return self.log[-1] if self.log else None

    def free(self):
        self.obj, self._entry = None, {}

    # ---- the loop's side (ctypes callbacks: they return a status, never raise)
    def _guard(self, what, fn, *args):
        try:
            returned = fn(*args)
        except BaseException as exc:  # (a callback cannot raise: the loop gets fmi2Error and this message)
            self.failed = True
            self.interrupted = isinstance(exc, KeyboardInterrupt)
            self.log.append(f"{what} raised {type(exc).__name__}: {exc}")
            del self.log[:-20]
            return _ERROR
        if inspect.isgenerator(returned) or inspect.isawaitable(returned) or inspect.isasyncgen(returned):
            if hasattr(returned, "close"):
                returned.close()
            return self._fail(f"{what} returned a {type(returned).__name__}, so none of its body ran; write it as "
                              f"a plain method (no yield, not async)")
        return _OK

    def _do_step(self, _c, t, h, _no_prior):
        status = self._guard(f"{type(self.obj).__name__}.step", self.obj.step, t, h)
        self.time = t + h
        return status

    def _get_real(self, _c, vr, n, values):
        obj, names = self.obj, self.names
        for j in range(n):
            try:
                held = getattr(obj, names[vr[j]])
            except Exception as exc:
                return self._fail(f"reading {names[vr[j]] if vr[j] < len(names) else vr[j]}: "
                                  f"{type(exc).__name__}: {exc}")
            if isinstance(held, bool) or not (isinstance(held, numbers.Real) or _scalar_array(held)):
                return self._fail(f"{type(obj).__name__} left output {names[vr[j]]} = {held!r} "
                                  f"({type(held).__name__}) at t = {self.time:g} s; an output must be a number "
                                  f"(int or float), not a bool, a text or an array")
            x = float(held)
            if x - x != 0.0:  # (nan or inf)
                return self._fail(f"{type(obj).__name__} left output {names[vr[j]]} = {x} at t = {self.time:g} s; "
                                  f"an output must be a finite number")
            values[j] = x
        return _OK

    def _set_real(self, _c, vr, n, values):
        obj, names = self.obj, self.names
        try:
            for j in range(n):
                setattr(obj, names[vr[j]], values[j])
        except Exception as exc:
            return self._fail(f"setting an input: {type(exc).__name__}: {exc}")
        return _OK

    def _fail(self, message):
        self.failed = True
        self.log.append(message)
        return _ERROR

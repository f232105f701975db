"""The one handle on an FMI 2.0 or 3.0 FMU instance, co-simulation or Model Exchange, on fmpy:
the master's components and the tests' single FMUs alike.

An FMI 3.0 FMU is driven through _Slave3, which gives fmpy's FMU3Slave the FMI 2 names the
master calls (setReal: fmi3SetFloat64, fmi2DoStep: fmi3DoStep, ...), and read_md() names its
variables' types as FMI 2 does (Float64: Real, Int32: Integer), so the rest of the orchestrator
is the same for both versions; the compiled loop calls the FMI 3 functions themselves.

Variables are addressed by name; the FMU's log messages are kept in ``Fmu.log`` (the last
``log_limit``; ``log``, a level of LOG_LEVELS, says whether the FMU logs and what is shown on
stderr as it comes); every failing FMI call raises ``FmuError`` carrying the
FMU's own message, prefixed by the instance name.
"""
from __future__ import annotations

import itertools
import sys
from ctypes import byref
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3Boolean, fmi3Float64

from .errors import CosimError, alternatives
from .files import NOT_FOR_RUNNING, extract, temporary_folder
from .values import BINARY, BOOLEAN, FLOAT, STRING, fmpy_method, kind

# FMI 3 type names as FMI 2's (the orchestrator's vocabulary; Enumeration is Int64 in FMI 3 calls)
_FMI2_TYPE = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "Enumeration": "Enumeration"}


def fmi_version(md):
    """2 or 3, from a model description."""
    return 3 if str(md.fmiVersion).startswith("3") else 2


def read_md(path):
    """The model description of an FMI 2.0 or 3.0 FMU (fmpy), FMI 3's variable types named as
    FMI 2 names them."""
    md = read_model_description(str(path), validate=False)
    if fmi_version(md) == 3:
        for v in md.modelVariables:
            v.type = _FMI2_TYPE.get(v.type, v.type)
    return md


class _Fmi2Names:
    """fmpy's FMI 3.0 instance under the FMI 2 names the orchestrator calls: fmi2SetupExperiment's
    values go to fmi3EnterInitializationMode; Integer is Int32, Enumeration Int64; the raw
    fmi2GetReal / fmi2SetReal call the FMI 3 functions."""

    def __init__(self, enumerations=(), **kw):
        super().__init__(**kw)
        self._enums = set(enumerations)
        self._experiment = (None, 0.0, None)
        self.fmi2GetReal = lambda c, vr, n, buf: self.fmi3GetFloat64(c, vr, n, buf, n)
        self.fmi2SetReal = lambda c, vr, n, buf: self.fmi3SetFloat64(c, vr, n, buf, n)

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self._experiment = (tolerance, startTime, stopTime)

    def enterInitializationMode(self, *args, **kw):
        if args or kw:
            return super().enterInitializationMode(*args, **kw)
        tol, start, stop = self._experiment
        return super().enterInitializationMode(tolerance=tol, startTime=start, stopTime=stop)

    def setReal(self, vr, values):
        return self.setFloat64(vr, values)

    def getReal(self, vr):
        return self.getFloat64(vr)

    def setInteger(self, vr, values):
        if any(r in self._enums for r in vr):
            return self.setInt64(vr, values)
        return self.setInt32(vr, values)

    def getInteger(self, vr):
        if any(r in self._enums for r in vr):
            return self.getInt64(vr)
        return self.getInt32(vr)

    def getFMUstate(self):
        return self.getFMUState()

    def setFMUstate(self, state):
        return self.setFMUState(state)

    def freeFMUstate(self, state):
        return self.freeFMUState(state)

    def serializeFMUstate(self, state):
        return self.serializeFMUState(state)

    def deSerializeFMUstate(self, data):
        return self.deserializeFMUState(data)


class _Slave3(_Fmi2Names, FMU3Slave):
    """An FMI 3.0 co-simulation FMU under FMI 2's names (fmi2DoStep: fmi3DoStep)."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self._flags = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
        self.fmi2DoStep = self._do_step

    def _do_step(self, c, t, h, no_set_prior):
        ev, term, early, last = self._flags
        return self.fmi3DoStep(c, t, h, fmi3Boolean(bool(no_set_prior)), byref(ev), byref(term), byref(early),
                               byref(last))


class _Model3(_Fmi2Names, FMU3Model):
    """An FMI 3.0 Model Exchange FMU under FMI 2's names."""

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
# What a run does with its FMUs' log messages (--log): off, the FMUs' logging off; error (the
# default), logging on and every failure named with its FMU's last error; warning and all, the
# messages of that status and worse, or every one, shown on stderr as they come, too.
LOG_LEVELS = {"off": None, "error": None, "warning": 1, "all": 0}


def log_shown(level):
    """The least FMI status (0 OK .. 4 Fatal) shown as it comes at a log level, or None."""
    if level not in LOG_LEVELS:
        raise CosimError(f"unknown log level {level!r}; choose one of {', '.join(LOG_LEVELS)}")
    return LOG_LEVELS[level]

# ---- logging: fmpy's native proxy (which formats the variadic message) keeps one Python
# logger for the whole process, so every instance gets the same logger function and is told
# apart by its componentEnvironment, a key into this registry.
_HANDLERS = {}
_KEYS = itertools.count(1)


def _dispatch(env, instance, status, category, message):
    handler = _HANDLERS.get(env or 0)
    if handler is not None:
        handler(status, (category or b"").decode(errors="replace"), (message or b"").decode(errors="replace"))


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


def make_callbacks(handler):
    """fmi2CallbackFunctions whose log messages go to handler(status, category, message);
    returns (callbacks, key); release(key) when the instance is freed."""
    key = next(_KEYS)
    _HANDLERS[key] = handler
    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = key
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(cb))
    except Exception:  # pragma: no cover - older fmpy: messages arrive unformatted
        pass
    return cb, key


def release(key):
    """Forgets the log handler registered by make_callbacks(); after the instance is freed."""
    _HANDLERS.pop(key, None)


class FmuError(RuntimeError):
    """An FMI call failed; the message is the FMU's last logged error, if any."""


class Fmu:
    """One instance of an FMU file. Use as a context manager, or call ``close()``.

    unzipdir: an extracted copy to share between instances (not removed by close()); by
    default the FMU is extracted into a temporary folder of its own. md: its model description,
    if already read."""

    def __init__(self, path, instance_name="fmu", log="off", unzipdir=None, md=None, log_limit=None,
                 model_exchange=False):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"FMU not found: {self.path}")
        self.md = md or read_md(self.path)
        self.version = fmi_version(self.md)
        self.model_exchange = model_exchange
        interface = self.md.modelExchange if model_exchange else self.md.coSimulation
        if interface is None:
            raise FmuError(f"{self.path.name} is not a {'Model Exchange' if model_exchange else 'co-simulation'} FMU")
        self.name = instance_name
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[str, str, str]] = []  # (status, category, message)
        self.fatal = False  # a call returned Fatal: no further FMI call (close() frees nothing)
        self._log_limit = log_limit
        self.show_from = log_shown(log)  # the least status shown on stderr as it comes (None: none)
        logging_on = log != "off"
        self._owned_dir = temporary_folder("wriggle-fmu-") if unzipdir is None else None
        self._dir = (str(extract(self.path, self._owned_dir.path, skip=NOT_FOR_RUNNING)) if unzipdir is None
                     else str(unzipdir))
        self._callbacks, self._log_key = make_callbacks(self._on_log)
        kw = dict(guid=self.md.guid, unzipDirectory=self._dir, modelIdentifier=interface.modelIdentifier,
                  instanceName=instance_name)
        if self.version == 3:
            enums = [v.valueReference for v in self.md.modelVariables if v.type == "Enumeration"]
            self.slave = (_Model3 if model_exchange else _Slave3)(enumerations=enums, **kw)

            def log3(env, status, category, message):
                self._on_log(status, (category or b"").decode(errors="replace"), (message or b"").decode(errors="replace"))

            what = "fmi3InstantiateModelExchange" if model_exchange else "fmi3InstantiateCoSimulation"
            self._call(what, lambda: self.slave.instantiate(loggingOn=logging_on, logMessage=log3))
        else:
            self.slave = (FMU2Model if model_exchange else FMU2Slave)(**kw)
            self._call("fmi2Instantiate", lambda: self.slave.instantiate(callbacks=self._callbacks,
                                                                         loggingOn=logging_on))
        self.time = 0.0

    @property
    def time(self):
        """The FMU's current communication point (s)."""
        return self._time

    @time.setter
    def time(self, t):  # setting it (initialize, a restored state) starts a new step grid there
        self._time = float(t)
        self._origin, self._h, self._n = self._time, None, 0

    # ---- logging
    def _on_log(self, status, category, message):
        entry = (_STATUS[status] if 0 <= status < len(_STATUS) else str(status), category, message)
        self.log.append(entry)
        if self._log_limit:
            del self.log[:-self._log_limit]
        if self.show_from is not None and status >= self.show_from:
            print(f"[{self.name}] {entry[0]} {category}: {message}", file=sys.stderr, flush=True)

    def last_error(self):
        """The FMU's most recent logged ERROR or FATAL message on one line (a traceback's lines
        joined), or None."""
        for status, _, message in reversed(self.log):
            if status in ("ERROR", "FATAL"):
                return " | ".join(line.strip() for line in message.strip().splitlines() if line.strip())
        return None

    def _call(self, what, fn, *args):
        """Calls fn(*args); a failure raises FmuError with the FMU's own message."""
        try:
            return fn(*args)
        except Exception as exc:
            msg = self.last_error() or str(exc)
            who = self.path.stem if self.name == "fmu" else self.name
            raise FmuError(f"{who}: {what} failed: {msg}") from None

    call = _call

    # ---- variables by name
    def vr(self, name):
        """The value reference of a variable; KeyError naming the variables there are."""
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise KeyError(f"{self.path.stem} has no variable {name!r}; "
                           f"{alternatives(name, self.variables, 'variables')}") from None

    def set(self, **values):
        """Sets variables by name: fmu.set(torque_x=1e-7, mode=1), typed by the model description
        (an FMI 3 array takes a sequence of its size)."""
        for name, value in values.items():
            var = self.variables.get(name)
            if var is None:
                self.vr(name)  # raises the helpful KeyError
            self.set_value(var, value)

    def set_value(self, var, value):
        """Sets one variable (an fmpy ScalarVariable) to a value of its type, or a sequence for
        an array."""
        k = kind(self.version, var, f"{self.name}: ")
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        if k in FLOAT:
            items = [float(x) for x in items]
        elif k == BOOLEAN:
            items = [bool(x) for x in items]
        elif k not in (STRING, BINARY):
            items = [int(x) for x in items]
        method = getattr(self.slave, fmpy_method(self.version, k, "set"))
        self.call(f"setting {var.name}", method, [var.valueReference], items)

    def get_value(self, var, n=1):
        """The value of one variable (a list of n for an array), of its type."""
        k = kind(self.version, var, f"{self.name}: ")
        method = getattr(self.slave, fmpy_method(self.version, k, "get"))
        args = ([var.valueReference], n) if self.version == 3 else ([var.valueReference],)
        values = self.call(f"reading {var.name}", method, *args)
        if k == BOOLEAN:
            values = [bool(x) for x in values]
        elif k == STRING and self.version == 2:
            values = [x.decode("utf-8", "replace") if isinstance(x, bytes) else x for x in values]
        return values if n > 1 else values[0]

    def get(self, *names):
        """Real values by name: one value for one name, a list for several."""
        vrs = [self.vr(n) for n in names]
        values = self._call("fmi2GetReal", self.slave.getReal, vrs)
        return values[0] if len(names) == 1 else values

    # ---- life cycle
    def initialize(self, start_time=0.0, stop_time=None, **parameters):
        """fmi2SetupExperiment, the given start values, and initialization mode in and out."""
        self._call("fmi2SetupExperiment", self.slave.setupExperiment, None, start_time, stop_time)
        self.set(**parameters)
        self._call("fmi2EnterInitializationMode", self.slave.enterInitializationMode)
        self._call("fmi2ExitInitializationMode", self.slave.exitInitializationMode)
        self.time = start_time

    def step(self, h):
        """One communication step of h from the current time. Steps of one size land on
        origin + n h (n counted), never on an accumulated sum."""
        self._call("fmi2DoStep", self.slave.doStep, self.time, h)
        if h != self._h:
            self._origin, self._h, self._n = self._time, h, 0
        self._n += 1
        self._time = self._origin + self._n * h

    def close(self, terminate=False):
        """Frees the instance (fmi2Terminate first if terminate) and its extracted files. After a
        Fatal status no FMI function may be called again (FMI 2.0 2.1.3, FMI 3.0 2.2.3): the
        instance is left as it is, only the files go."""
        if self.slave is not None:
            try:
                if self.fatal:
                    return
                if terminate:
                    try:
                        self.slave.terminate()
                    except Exception:
                        pass
                self.slave.freeInstance()
            finally:
                self.slave = None
                release(self._log_key)
                if self._owned_dir is not None:
                    self._owned_dir.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

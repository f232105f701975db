"""A Model Exchange FMU as a component of the master: the FMU's equations integrated between
communication points by the compiled loop's own solver (native/model_exchange.hpp), with time,
state, step and input events, on the same grid and into the same results as a co-simulation FMU.

A component runs as Model Exchange when its FMU has no co-simulation interface, or when it asks
to (``System.add(..., implementation="ModelExchange")``, an SSP component's
``implementation="ModelExchange"``). Its solver is a ``Solver``:

    Solver()                                # dopri5, rtol 1e-6, atol 1e-8 (times each nominal)
    Solver("dopri5", rtol=1e-9, atol=1e-12, event_tolerance=1e-12, max_step=1e-3)
    Solver("rosenbrock", rtol=1e-4)         # stiff models
    Solver("euler", step=1e-3)              # fixed step; events at the ends of its steps

dopri5 (Dormand-Prince 5(4), adaptive) is the default for nonstiff models; rosenbrock (ROS2,
L-stable, second order, a finite-difference Jacobian every step) is for stiff ones, where
dopri5's step is held down by stability rather than accuracy. Both hold their tolerance and
locate a state event to ``event_tolerance`` seconds. euler is the Reference FMUs' own algorithm
and fmusim's ``--solver euler``: a run matches theirs where the communication step is a whole
number of its steps.

The solver's state (its step size, the event indicators' last values) is not part of an FMU
state, so a Model Exchange component's state is neither saved nor restored."""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

from .errors import CosimError, MasterError
from .instances import Instance

SOLVERS = ("dopri5", "rosenbrock", "euler")
# the FMU functions the driver calls, in native/model_exchange.hpp's MeCall order
_CALLS = {2: ("fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetContinuousStates", "fmi2GetDerivatives",
              "fmi2GetEventIndicators", "fmi2GetNominalsOfContinuousStates", "fmi2EnterEventMode",
              "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode", "fmi2CompletedIntegratorStep"),
          3: ("fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStates",
              "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetNominalsOfContinuousStates",
              "fmi3EnterEventMode", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
              "fmi3CompletedIntegratorStep")}


@dataclass(frozen=True)
class Solver:
    """The solver of a Model Exchange component. name: dopri5, rosenbrock or euler; rtol, atol:
    the adaptive solvers' error weights (atol is multiplied by each state's nominal);
    event_tolerance: the width (s) to which they locate a state event; max_step: their largest
    step (s; None: no limit); step: euler's fixed step (s)."""

    name: str = "dopri5"
    rtol: float = 1e-6
    atol: float = 1e-8
    event_tolerance: float = 1e-10
    max_step: float | None = None
    step: float | None = None

    def __post_init__(self):
        if self.name not in SOLVERS:
            from .errors import alternatives

            raise CosimError(f"unknown solver {self.name!r}; {alternatives(self.name, SOLVERS, 'solvers')}")
        for field in ("rtol", "atol", "event_tolerance"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise CosimError(f"solver {self.name}: {field} must be a positive number, got {value!r}")
        for field in ("max_step", "step"):
            value = getattr(self, field)
            if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise CosimError(f"solver {self.name}: {field} must be a positive number of seconds, got {value!r}")
        if self.name == "euler" and self.step is None:
            raise CosimError("solver euler needs its fixed step (step=..., in s)")
        if self.name != "euler" and self.step is not None:
            raise CosimError(f"solver {self.name} adapts its step; give max_step to bound it (step is euler's)")

    def settings(self):
        """{name: value} of what differs from the defaults (an SSP annotation's attributes)."""
        default = Solver(self.name) if self.name != "euler" else None
        out = {"name": self.name}
        for field in ("rtol", "atol", "event_tolerance", "max_step", "step"):
            value = getattr(self, field)
            if value is not None and (default is None or value != getattr(default, field)):
                out[field] = value
        return out

    @classmethod
    def from_settings(cls, values, where="solver"):
        """A Solver from {name: text} (an SSP annotation's attributes); CosimError naming the field."""
        values = dict(values)
        kw = {"name": values.pop("name", "dopri5")}
        for field, text in values.items():
            if field not in ("rtol", "atol", "event_tolerance", "max_step", "step"):
                raise CosimError(f"{where}: unknown solver setting {field!r} (rtol, atol, event_tolerance, max_step, "
                                 f"step)")
            try:
                kw[field] = float(text)
            except ValueError:
                raise CosimError(f"{where}: solver setting {field}={text!r} is not a number") from None
        return cls(**kw)

    def label(self):
        return (f"euler, step {self.step:g} s" if self.name == "euler" else
                f"{self.name}, rtol {self.rtol:g}, atol {self.atol:g}, events to {self.event_tolerance:g} s")


class MeInstance(Instance):
    """A running Model Exchange component: the FMU instance (fmpy's FMU2Model or FMI 3's model)
    and its driver in the compiled loop, made when the FMU leaves Initialization Mode."""

    model_exchange = True

    def __init__(self, comp, unzipdir, start, log="error"):
        self.driver = None
        self.start_time = float(start)
        super().__init__(comp, unzipdir, start, log, model_exchange=True)
        self.fmu = self  # (the master's life-cycle calls come here; self.slave is fmpy's model)

    def again(self, comp, start):
        self.driver, self.start_time = None, float(start)
        return super().again(comp, start)

    # ---- the life cycle the master calls
    def enterInitializationMode(self):
        return self.slave.enterInitializationMode()

    def exitInitializationMode(self):
        """Initialization Mode out; the driver made and started (the initial event iteration,
        then Continuous-Time Mode)."""
        self.slave.exitInitializationMode()
        from ._kernel import ModelExchange

        solver = self.comp.solver or Solver()
        nx, nz = self._sizes()
        self.driver = ModelExchange(self.version, self.c, [self.address(n) for n in _CALLS[self.version]], nx, nz,
                                    solver.name, solver.rtol, solver.atol,
                                    (solver.step if solver.name == "euler" else solver.max_step) or 0.0,
                                    solver.event_tolerance)
        if self.driver.start(self.start_time) > 1:
            raise RuntimeError(self.driver.error or "the initial event iteration failed")

    def _sizes(self):
        md = self.md
        if self.version == 2:
            return int(md.numberOfContinuousStates or 0), int(md.numberOfEventIndicators or 0)
        nx, nz = ctypes.c_size_t(), ctypes.c_size_t()
        self.slave.fmi3GetNumberOfContinuousStates(self.c, ctypes.byref(nx))
        self.slave.fmi3GetNumberOfEventIndicators(self.c, ctypes.byref(nz))
        return nx.value, nz.value

    def last_error(self):
        own = self.driver.error if self.driver is not None else ""
        return own or super().last_error()

    @property
    def counts(self):
        """The solver's counts so far: steps, rejected, derivatives, indicators, events."""
        return self.driver.counts if self.driver is not None else {}

    def __getattr__(self, name):  # (fmpy's other calls: reset, terminate, setReal... on the FMU)
        if name in ("getFMUstate", "setFMUstate", "serializeFMUstate", "deSerializeFMUstate"):
            raise MasterError(f"{self.name} is a Model Exchange component: its solver's state is not part of an FMU "
                              f"state, so the system's state cannot be saved or restored")
        slave = self.__dict__.get("slave")
        if slave is None:
            raise AttributeError(name)
        return getattr(slave, name)

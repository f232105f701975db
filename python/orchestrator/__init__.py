"""wriggle.orchestrator: a co-simulation engine for FMI 2.0 and 3.0 co-simulation FMUs over SSP
systems, on fmpy. It knows FMI, SSP and time, and nothing of what the FMUs model.

    from wriggle.orchestrator import load, run
    system = load("my.ssp")                       # or build a System in code
    system.set("controller.gain", 2.0)            # a parameter, in SI units or with a unit
    result = run(system, csv="out.csv")           # result["controller.u"], result.time

Modules: ``system`` (the data model and derived values), ``ssp`` (SSP/SSD read and write),
``fmu`` (the one FMU handle), ``plan`` (execution order, links, recording, input signals),
``master`` (the run: set-up, the session, results; native/schedule.hpp is its step loop and
native/algorithm.hpp its algorithms, ``algorithms()``),
``observers`` (what watches a run), ``results`` (RunResult, the CSV stream, progress),
``sweep`` (many runs on a process pool or Dask), ``export`` (a system as one FMU),
``crosscheck`` (libcosim, Ecos and fmusim against this master), ``files`` (extraction limits,
temporary folders, results written atomically), ``units``, ``errors``.
"""
from .instances import algorithms
from .errors import CosimError, MasterError
from .master import Master, StopRequest, run
from .observers import Observer
from .results import RunResult
from .ssp import load, write_ssd, write_ssp
from .system import Component, Connection, Derivation, System, register_derivation

__all__ = ["Component", "Connection", "CosimError", "Derivation", "Master", "MasterError", "Observer", "RunResult",
           "StopRequest", "System", "algorithms", "load", "register_derivation", "run", "write_ssd", "write_ssp"]

"""wriggle.orchestrator: the co-simulation master over SSP systems, on fmpy. Every experiment
of the project runs through it.

    from wriggle.orchestrator import shipped, run
    system = shipped("flight")                   # or load("my.ssp"), or build a System in code
    system.swap("wing_aero", "path/to/Other.fmu")
    system.set("controller.wriggle_frequency", 10.0)
    result = run(system, csv="flight.csv")       # result.summary, result["rigid_body.yaw"]

Modules: ``system`` (the data model, derived values and the shipped systems), ``ssp`` (SSP/SSD
read and write), ``fmu`` (the one FMU handle), ``master`` (the fixed-step loop; ``_kernel`` is
its compiled form), ``results`` (RunResult, the CSV stream, progress), ``analysis`` (the one
summary), ``crosscheck`` (libcosim, Ecos and fmusim against this master), ``sweep`` and
``studies`` (many runs on a process pool or Dask). The command line is wriggle.cli.
"""
from .master import Master, StopRequest, run
from .results import RunResult
from .ssp import load, write_ssd, write_ssp
from .system import SHIPPED, Component, Connection, System, WriggleError, shipped

__all__ = ["Component", "Connection", "Master", "RunResult", "SHIPPED", "StopRequest", "System", "WriggleError", "load", "run",
           "shipped", "write_ssd", "write_ssp"]

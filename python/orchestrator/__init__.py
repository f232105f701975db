"""wriggle.orchestrator: an fmpy co-simulation master over SSP systems (issue 5).

    from wriggle.orchestrator import shipped, run
    system = shipped("flight")                   # or load("my.ssp"), or build a System in code
    system.swap("wing_aero", "path/to/Other.fmu")
    system.set("controller.wriggle_frequency", 10.0)
    result = run(system, stop_time=2.0, out="flight.csv")

Modules: ``system`` (the data model and the shipped systems), ``ssp`` (SSP/SSD read and
write), ``master`` (the fixed-step master), ``crosscheck`` (libcosim and fmpy comparisons).
"""
from .master import Master, RunResult, StopRequest, run
from .ssp import load, write_ssd, write_ssp
from .system import SHIPPED, Component, Connection, System, SystemError, shipped

__all__ = ["Component", "Connection", "Master", "RunResult", "SHIPPED", "StopRequest", "System", "SystemError", "load", "run",
           "shipped", "write_ssd", "write_ssp"]

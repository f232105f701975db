"""wriggle: FMI co-simulation of wriggle-steering insect-scale flapping-wing robots.

Reproduces and extends Fuller, Whitney & Wood, "Rotating the heading angle of underactuated
flapping-wing flyers by wriggle-steering" (IROS 2015). The physics lives in C++ FMUs built by
this package (``fmu_path``; fmus/registry.json lists them); ``wriggle._models`` exposes the
same model classes to Python. The co-simulation engine is ``wriggle.orchestrator``, which
knows nothing of the robot; this package's modules are the robot's side:

    from wriggle import shipped, run
    s = shipped("flight-test")                    # wriggle.systems: the paper's experiments
    s.set("controller.wriggle_phase", "-90deg")
    r = run(s)                                    # the engine's run with the wriggle summary
    r.summary["mean_yaw_rate"], r["rigid_body.yaw"]
"""
__version__ = "0.1.0"

REGISTRY = ("FMI_VERSIONS", "FMU_DIR", "available_fmus", "fmu_path")  # the package's face, from .registry


def __getattr__(name):  # the robot's entry points, imported when first used, so that the engine
    # (wriggle.orchestrator) imports without the robot's registry, FMUs or catalogue
    if name in REGISTRY:
        from . import registry
        return getattr(registry, name)
    if name == "shipped":
        from .systems import shipped
        return shipped
    if name == "run":
        from .analysis import run
        return run
    raise AttributeError(f"module 'wriggle' has no attribute {name!r}")

"""wriggle: FMI 2.0 co-simulation of wriggle-steering insect-scale flapping-wing robots.

Reproduces and extends Fuller, Whitney & Wood, "Rotating the heading angle of underactuated
flapping-wing flyers by wriggle-steering" (IROS 2015). The physics lives in C++ FMUs built by
this package (see ``wriggle.fmu_path``); ``wriggle._models`` exposes the same model classes to
Python.
"""
from pathlib import Path

__version__ = "0.1.0"

FMU_DIR = Path(__file__).resolve().parent / "fmus"


def available_fmus():
    """Names (model identifiers) of the FMUs this installation ships."""
    return sorted(p.stem for p in FMU_DIR.glob("*.fmu"))


def fmu_path(name):
    """Path of a shipped FMU, by model identifier, e.g. ``fmu_path("RigidBody")``."""
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        have = ", ".join(available_fmus()) or "none (is the package built? pip install .)"
        raise FileNotFoundError(f"no FMU named {name!r} in {FMU_DIR}; available: {have}")
    return path

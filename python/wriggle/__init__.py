"""wriggle: FMI 2.0 co-simulation of wriggle-steering insect-scale flapping-wing robots.

Reproduces and extends Fuller, Whitney & Wood, "Rotating the heading angle of underactuated
flapping-wing flyers by wriggle-steering" (IROS 2015). The physics lives in C++ FMUs built by
this package (see ``wriggle.fmu_path``); ``wriggle._models`` exposes the same model classes to
Python.
"""
from pathlib import Path

__version__ = "0.1.0"

FMU_DIR = Path(__file__).resolve().parent / "fmus"


FMI_VERSIONS = (2, 3)


def _fmu_dir(fmi_version):
    if fmi_version not in FMI_VERSIONS:
        raise ValueError(f"fmi_version {fmi_version!r}: the FMUs are shipped for FMI 2 and FMI 3")
    return FMU_DIR if fmi_version == 2 else FMU_DIR / "fmi3"


def available_fmus(fmi_version=2):
    """Names (model identifiers) of the FMUs this installation ships, of FMI 2.0 or 3.0 (the
    same models: every one is shipped in both versions)."""
    return sorted(p.stem for p in _fmu_dir(fmi_version).glob("*.fmu"))


def fmu_path(name, fmi_version=2):
    """Path of a shipped FMU, by model identifier, e.g. ``fmu_path("RigidBody")``;
    ``fmi_version=3`` for its FMI 3.0 version."""
    path = _fmu_dir(fmi_version) / f"{name}.fmu"
    if not path.is_file():
        have = ", ".join(available_fmus(fmi_version)) or "none (is the package built? pip install .)"
        raise FileNotFoundError(f"no FMI {fmi_version} FMU named {name!r} in {path.parent}; available: {have}")
    return path

"""The FMUs this project builds: as fmus/registry.json lists them (the build installs that file
beside this module), per FMU its model identifier, source folder, C++ class and header, the
instance name the shipped systems give it, and parameters and inputs that make its state move
(for the tests that run on every FMU); the named groups of ports the shipped systems connect;
and where the installed FMUs are (``fmu_path``). Adding an FMU is a folder and one entry in
the registry (docs/adding-an-fmu.md)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

FILE = Path(__file__).resolve().parent / "registry.json"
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


@dataclass(frozen=True)
class Entry:
    model: str         # the model identifier, the FMU's file name
    folder: str        # under fmus/
    cls: str           # the C++ model class
    header: str        # the header that declares it, in its folder
    instance: str      # the component name the shipped systems give it
    exercise_parameters: dict = field(default_factory=dict, compare=False)
    exercise_inputs: dict = field(default_factory=dict, compare=False)


def _read(path=FILE):
    data = json.loads(Path(path).read_text())
    entries = tuple(Entry(e["model"], e["folder"], e["class"], e["header"], e["instance"],
                          e.get("exercise", {}).get("parameters", {}), e.get("exercise", {}).get("inputs", {}))
                    for e in data["fmus"])
    return entries, {name: tuple(ports) for name, ports in data["ports"].items()}


ENTRIES, PORTS = _read()
MODELS = tuple(e.model for e in ENTRIES)
INSTANCE_OF = {e.model: e.instance for e in ENTRIES}  # model identifier -> its instance name in the shipped systems


def entry(model):
    """The registry entry of a model identifier; KeyError naming the registered ones."""
    for e in ENTRIES:
        if e.model == model:
            return e
    raise KeyError(f"no FMU {model!r} in {FILE.name}; registered: {', '.join(MODELS)}")

"""What a sweep sends its workers: the system as one archive of bytes, so that the pool's
processes and Dask's workers on other machines run the same models and give the same bits.

The archive is a zipped SSP (SystemStructure.ssd, the FMUs under resources/) of the system's
FMU components, and, for each Python component (python_components.py), beside it under
``python/``: the source file of its class and a manifest (its instance, class, parameters, its
connections and its place among the components). Only a sweep's worker reads that part back
(``load``); an SSP file opened anywhere else is read by ssp.load, which never imports code.

A Python component named by a file (``path/file.py:Class``, or a class object defined in a
file) travels as that file's text; its other modules beside it are imported from the folder
they were in, which a worker on the same machine sees. One named by a module
(``package.module:Class``) travels by name: the workers import it as installed there.
"""
from __future__ import annotations

import inspect
import io
import json
import sys
import tempfile
import zipfile
from pathlib import Path

from .errors import CosimError

MANIFEST = "python/manifest.json"


def _source_file(comp):
    """(file, class name) of a Python component defined in a file, or (None, module:Class)."""
    src = comp.source
    if isinstance(src, type):
        if "." in src.__qualname__:
            raise CosimError(f"component {comp.name}: the class {src.__qualname__} is nested in another; a sweep sends "
                             f"a module-level class to its workers")
        try:
            path = inspect.getsourcefile(src)
        except TypeError:
            path = None
        if not path or not Path(path).is_file():
            raise CosimError(f"component {comp.name}: the class {src.__qualname__} has no source file (defined "
                             f"interactively?); a sweep sends its workers the file a class is defined in: write it "
                             f"in a .py file and name it file.py:{src.__name__}")
        return Path(path).resolve(), src.__name__
    where, _, name = src.rpartition(":")
    if where.endswith(".py"):
        return Path(where).resolve(), name
    return None, src


def pack(system):
    """The system's bytes for a sweep's workers (see the module's docstring)."""
    from .ssp import write_ssp

    system.check()
    python = [c for c in system.components.values() if c.python]
    fmus = system.variant()
    entries = []
    for comp in python:
        path, name = _source_file(comp)
        entry = {"instance": comp.name, "parameters": dict(system.parameters.get(comp.name) or {})}
        if path is None:
            entry["module"] = name
        else:
            entry.update(file=path.name, folder=str(path.parent), code=path.read_text(encoding="utf-8"), **{"class": name})
        entries.append(entry)
        del fmus.components[comp.name]
        fmus.parameters.pop(comp.name, None)
    names = {c.name for c in python}
    fmus.connections = [k for k in fmus.connections if k.src not in names and k.dst not in names]
    if fmus.components:
        with tempfile.TemporaryDirectory() as tmp:
            data = write_ssp(fmus, Path(tmp) / "system.ssp").read_bytes()
    else:  # Python components only: no SSP, the experiment in the manifest
        buffer = io.BytesIO()
        zipfile.ZipFile(buffer, "w").close()
        data = buffer.getvalue()
    if not entries:
        return data
    manifest = {"components": entries, "order": list(system.components),
                "connections": [[k.src, k.src_var, k.dst, k.dst_var] for k in system.connections],
                "system": {"name": system.name, "description": system.description, "start_time": system.start_time,
                           "stop_time": system.stop_time, "step": system.step}}
    buffer = io.BytesIO(data)
    with zipfile.ZipFile(buffer, "a", zipfile.ZIP_DEFLATED) as z:
        z.writestr(MANIFEST, json.dumps(manifest, sort_keys=True, allow_nan=True))
    return buffer.getvalue()


def load(data, folder):
    """The system of a sweep's bytes, its files under ``folder`` (a Path that exists): the SSP
    loaded, and its Python components added back from their sources."""
    from .ssp import load as load_ssp
    from .system import Connection

    from .system import System

    folder = Path(folder)
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        names = z.namelist()
        manifest = json.loads(z.read(MANIFEST)) if MANIFEST in names else None
    if "SystemStructure.ssd" in names:
        (folder / "system.ssp").write_bytes(data)
        system = load_ssp(folder / "system.ssp", workdir=folder / "x")
    else:
        system = System(**manifest["system"])
    if manifest is None:
        return system
    for entry in manifest["components"]:
        inst = entry["instance"]
        if "module" in entry:
            source = entry["module"]
        else:
            home = folder / "python" / inst
            home.mkdir(parents=True, exist_ok=True)
            (home / entry["file"]).write_text(entry["code"], encoding="utf-8")
            source = f"{home / entry['file']}:{entry['class']}"
            if Path(entry["folder"]).is_dir() and entry["folder"] not in sys.path:
                sys.path.append(entry["folder"])  # its modules beside it, on this machine
        system.add(inst, source)
        system.parameters[inst] = dict(entry["parameters"])
    system.components = {name: system.components[name] for name in manifest["order"]}
    system.connections = [Connection(*k) for k in manifest["connections"]]
    for k in system.connections:
        system.check_connection(k)
    system.mark_described()
    return system

"""What many tests share: the command line in a subprocess, its one-line errors, a system as the
bytes of an SSP, an SSP rewritten. (The FMU fixtures are the root conftest.py's; the loop oracles are oracles.py.)"""
import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path


def cli(*args, cwd=None, env=None, timeout=600):
    """``wriggle ARGS`` in a subprocess (python -m wriggle.cli): the CompletedProcess, text."""
    return subprocess.run([sys.executable, "-m", "wriggle.cli", *args], capture_output=True, text=True, cwd=cwd,
                          env={**os.environ, **(env or {})}, timeout=timeout)


def one_line_error(p, *fragments, start=None):
    """Asserts that the command failed with one line on stderr, '...: error: ...' (no
    traceback; beginning with ``start`` if given), holding every fragment; returns the line."""
    assert p.returncode != 0, p.stdout
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and "error:" in err[0] and "Traceback" not in p.stderr, p.stderr
    assert start is None or err[0].startswith(start), err[0]
    for f in fragments:
        assert f in err[0], err[0]
    return err[0]


def ssp_bytes(system):
    """The system as a zipped SSP with its FMUs, as a sweep ships it."""
    from wriggle.orchestrator import write_ssp

    with tempfile.TemporaryDirectory() as tmp:
        return write_ssp(system, Path(tmp) / "s.ssp").read_bytes()


def closed_by(system, controller, plant, name=None):
    """The plant FMU exported from ``system`` (--omit controller) closed by the FMU ``controller``,
    wired as the system wires its controller, with the system's controller settings that the
    controller has."""
    from wriggle.orchestrator.system import System

    loop = System(name or f"{system.name}-exported", stop_time=system.stop_time, step=system.step)
    loop.add("controller", controller)
    loop.add("plant", plant)
    for k in system.connections:
        if k.src == "controller":
            loop.connect("controller", k.src_var, "plant", f"{k.dst}.{k.dst_var}")
        elif k.dst == "controller":
            loop.connect("plant", f"{k.src}.{k.src_var}", "controller", k.dst_var)
    have = loop.components["controller"].variables
    for key, value in system.parameters.get("controller", {}).items():
        if key in have:
            loop.set(f"controller.{key}", value)
    return loop


def rewrite_ssp(src, dst, edit=None, extra=()):
    """A copy of an .ssp with its SystemStructure.ssd passed through edit(text) and extra
    members (name, bytes) added."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "SystemStructure.ssd" and edit:
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
        for name, data in extra:
            zout.writestr(name, data)
    return dst

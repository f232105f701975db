"""The README's code blocks and those of the pages it points to (PAGES), run: every
`wriggle ...` line of their sh blocks and every python block, so that none of them breaks
unnoticed. Long commands run with short stop times (the rules are in SHORTEN); the few that cannot be shortened (the paper's whole reproduction, the
studies, the calibration that rewrites the source tree, a remote Dask cluster) are parsed,
and their system, --set, --swap and --grid values resolved, without running."""
import os
import re
import shlex
import shutil
from pathlib import Path

import pytest


ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
# the user's pages the README points to for the detail: their commands and code run the same way
PAGES = [README] + [ROOT / "docs" / f for f in ("command-line.md", "control.md", "engine.md", "fmus.md", "heading.md",
                                               "performance.md", "results.md", "setup.md", "sweeps.md")]


def blocks(kind, pages=PAGES):
    return [b for page in pages for b in re.findall(rf"```{kind}\n(.*?)```", page.read_text(), re.S)]


def commands():
    out = []
    for block in blocks("sh"):
        text = block.replace("\\\n", " ")
        for line in text.splitlines():
            line = line.split(" #")[0].strip()
            if line.startswith("wriggle "):
                out.append(shlex.split(line)[1:])
    return out


PARSE_ONLY = {"calibrate", "reproduce", "study", "crosscheck"}


def _set_option(args, name, value):
    args = list(args)
    if name in args:
        args[args.index(name) + 1] = value
    else:
        args += [name, value]
    return args


def shorten(args):
    """The command as the test runs it; None: parse it only."""
    cmd = args[0]
    if cmd in PARSE_ONLY or any("tcp://" in a for a in args):
        return None
    if cmd == "run":  # at most 1 s: the animate line after it shows 0.9 s on
        given = float(args[args.index("--stop-time") + 1]) if "--stop-time" in args else 0.2
        return _set_option(args, "--stop-time", f"{min(given, 1.0):g}")
    if cmd == "kinematic":
        return _set_option(args, "--stop-time", "0.05")
    if cmd == "heading":
        return _set_option(args, "--stop-time", "0.8")
    if cmd == "sweep":
        args = _set_option(args, "--stop-time", "0.05")
        if "--seeds" in args:
            args = _set_option(args, "--seeds", "2")
        return args + ["--quiet"]
    if cmd == "animate":
        return args + ["--duration", "1", "--fps", "4"]
    return args


def test_the_readme_has_the_commands_users_copy_and_stays_short():
    cmds = {a[0] for a in commands()}
    assert {"flight", "run", "sweep", "heading", "plot", "animate", "fmus", "study"} <= cmds
    assert len(blocks("python", [README])) >= 3
    assert len(README.read_text().splitlines()) < 250


def test_the_readme_points_to_pages_that_exist():
    text = README.read_text()
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert links and all((ROOT / link).exists() for link in links), [k for k in links if not (ROOT / k).exists()]
    assert all(page.is_file() for page in PAGES)


def _parse_and_resolve(args):
    from wriggle.cli import build_parser
    from wriggle.cli.common import apply_options, resolve
    from wriggle.orchestrator.sweep import parse_grid

    ns = build_parser().parse_args(args)
    if getattr(ns, "system", None):
        system = apply_options(resolve(ns.system), ns)
        for g in getattr(ns, "grid", None) or []:
            key, values = parse_grid(g, system)
            system.set(key, values[0])


@pytest.mark.slow
def test_every_readme_command_runs(tmp_path, monkeypatch, capsys):
    from wriggle.cli import main

    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    # the Reference FMUs, where the README's commands find them in the checkout (make test builds them)
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "reference-fmus").symlink_to(ROOT / "build" / "reference-fmus")
    monkeypatch.chdir(tmp_path)
    ran, parsed = [], []
    for args in commands():
        short = shorten(args)
        if any(a.startswith("build/reference-fmus") for a in args) and not (ROOT / "build" / "reference-fmus").is_dir():
            if os.environ.get("WRIGGLE_ALLOW_NO_FMUSIM") != "1":
                pytest.fail("the Reference FMUs are not built: run ../shared/tools/reference-fmus/build.sh (make test does)")
            continue  # (no ../shared: nothing built from it)
        if short is None:
            _parse_and_resolve(args)
            parsed.append(args[0])
            continue
        code = main(short)
        out = capsys.readouterr()
        assert code == 0, f"wriggle {' '.join(short)}: exit {code}\n{out.err[-2000:]}"
        ran.append(args[0])
    assert len(ran) >= 15 and {"run", "sweep", "animate", "heading", "flight"} <= set(ran)
    assert Path("results/turn.gif").is_file() and Path("results/flight-test.ssp").is_file()


@pytest.mark.slow
def test_every_readme_python_block_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for code in blocks("python"):
        exec(compile(code, "README.md and its pages", "exec"), {"__name__": "readme"})
    assert Path("results/flight.csv").is_file()


def test_every_command_in_the_reproduction_report_parses():
    """The report names the `wriggle run` that gives each row: each must still be a valid command
    (its system, --set and --swap resolved), in this vocabulary."""
    report = (ROOT / "docs" / "generated" / "reproduce" / "report.md").read_text()
    cmds = sorted(set(re.findall(r"`(wriggle [^`]+)`", report)))
    assert len(cmds) >= 10
    for c in cmds:
        args = shlex.split(c)[1:]
        if args[0] in ("reproduce", "calibrate"):
            continue
        _parse_and_resolve(args)

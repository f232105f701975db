"""The command line as a new user meets it: one vocabulary, help on every argument, units and
named values in --set, a single FMU run on its own, swaps by the names wriggle fmus lists,
no silently replaced results, figures and animations from results files."""
import argparse
import math

import numpy as np
import pytest

import wriggle
from wriggle.cli import main
from wriggle.cli.common import apply_options as _apply_options, finite, resolve


def _subparsers():
    from wriggle.cli import build_parser

    top = build_parser()
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    return top, sub.choices


def test_every_argument_of_every_command_has_help():
    top, commands = _subparsers()
    assert len(commands) >= 16
    missing = [f"{name} {'/'.join(a.option_strings) or a.dest}" for name, p in [("wriggle", top), *commands.items()]
               for a in p._actions if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))
               and not (a.help or "").strip()]
    assert not missing, f"arguments without help: {', '.join(missing)}"


def test_one_vocabulary_across_commands():
    """An option name means one thing everywhere: --stop-time and --start-time are times in s,
    --step a step in s, --out where results go, --set a parameter, --engine only the master's
    loop; no command keeps the old --duration or --stop."""
    _, commands = _subparsers()
    for name, p in commands.items():
        opts = {o: a for a in p._actions for o in a.option_strings}
        assert "--duration" not in opts or name == "animate", name  # animate: seconds of animation
        assert "--stop" not in opts, name
        for o in ("--stop-time", "--start-time", "--step"):
            if o in opts:
                assert opts[o].type is finite and "s" in opts[o].help.split(":")[0].split(), (name, o, opts[o].help)
        if "--engine" in opts:
            assert set(opts["--engine"].choices) == {"kernel", "python"}, name
        if "--set" in opts:
            assert "10deg" in opts["--set"].help, name
    writers = {"run", "flight", "heading", "kinematic", "wingbeat", "reproduce", "plot", "animate", "sweep", "study"}
    for name in writers:
        assert "--out" in {o for a in commands[name]._actions for o in a.option_strings}, name


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"wriggle {wriggle.__version__} (FMI 2.0 and 3.0 co-simulation)"


def _settings(*items):
    ns = argparse.Namespace(swap=None, set=list(items))
    return _apply_options(resolve("flight"), ns).parameters["controller"]


def test_set_takes_units_and_named_values():
    p = _settings("controller.mode=torque", "controller.actuator=piezo", "controller.wriggle_phase=-90deg",
                  "controller.wriggle_roll_amplitude=0.2", "controller.heading_rate_max=120 deg/s",
                  "controller.wriggle_start_time=500ms")
    assert p["mode"] == 1 and p["actuator"] == 2
    assert p["wriggle_phase"] == pytest.approx(-math.pi / 2, rel=1e-15)
    assert p["wriggle_roll_amplitude"] == 0.2  # no suffix: SI
    assert p["heading_rate_max"] == pytest.approx(120 * math.pi / 180, rel=1e-15)
    assert p["wriggle_start_time"] == pytest.approx(0.5, rel=1e-15)
    assert _settings("controller.mode=1")["mode"] == _settings("controller.mode=torque")["mode"]


def test_grid_values_take_units():
    from wriggle.orchestrator.sweep import parse_grid

    key, values = parse_grid("controller.wriggle_phase=-90deg:90deg:3", resolve("flight"))
    np.testing.assert_allclose(values, [-math.pi / 2, 0.0, math.pi / 2], rtol=1e-15, atol=1e-16)
    with pytest.raises(ValueError, match="is in deg, but"):
        parse_grid("controller.wriggle_frequency=5deg,10deg", resolve("flight"))


@pytest.mark.parametrize("spec", ["RigidBody", "FMUPATH"])
def test_a_single_fmu_runs_on_its_own(spec, tmp_path, monkeypatch, capsys):
    """wriggle run RigidBody (a name from wriggle fmus) or a path to a .fmu: one component named
    as in the shipped systems, inputs at their start values. With no force the body falls
    and is slowed by the wings' drag alone."""
    monkeypatch.chdir(tmp_path)
    spec = str(wriggle.fmu_path("RigidBody")) if spec == "FMUPATH" else spec
    assert main(["run", spec, "--stop-time", "0.01", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "-> results/RigidBody.csv" in out
    from wriggle.orchestrator.results import RunResult

    r = RunResult.from_csv(tmp_path / "results" / "RigidBody.csv")
    assert r.columns[0].startswith("rigid_body.")
    # z'' = -g - c z' with c = b_w / m (eq. 8's drag, the body not rotating), from rest:
    # z(t) = -(g / c) t + (g / c^2)(1 - exp(-c t)); the body's RK4 at 0.1 ms is exact to ~1e-12
    g, c = 9.81, 2e-4 / 81e-6  # RigidBody's start values of g, b_w and m (Table I)
    t = r.time
    np.testing.assert_allclose(r["pos_z"], -(g / c) * t + (g / c ** 2) * (1 - np.exp(-c * t)), rtol=1e-6,
                               atol=1e-15)
    assert r["pos_z"][-1] < -4.8e-4  # it did fall: 0.49 mm in 10 ms


def test_swaps_take_the_names_wriggle_fmus_lists(capsys):
    ns = argparse.Namespace(swap=["wing_aero=WingAeroQuasiSteady"], set=None)
    s = _apply_options(resolve("flight"), ns)
    assert s.components["wing_aero"].fmu == wriggle.fmu_path("WingAeroQuasiSteady")
    assert main(["fmus"]) == 0
    listing = capsys.readouterr().out
    for name in wriggle.available_fmus():
        assert name in listing
    assert "wing_aero" in listing and "rigid_body" in listing


def test_a_later_run_says_which_earlier_result_it_replaced(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    args = ["run", "stroke-averaged", "--stop-time", "0.002", "--quiet"]
    assert main(args) == 0
    assert "replaced" not in capsys.readouterr().err
    assert main(args) == 0
    err = capsys.readouterr().err
    # said before the run (so that a user can stop it) and after it (what happened)
    before = err.index("note: results/stroke-averaged.csv exists; this run replaces it once it completes")
    assert before < err.index("note: replaced the earlier results/stroke-averaged.csv")


@pytest.mark.slow
def test_plot_and_animate_a_results_file(tmp_path, monkeypatch, capsys):
    from PIL import Image

    monkeypatch.chdir(tmp_path)
    assert main(["run", "flight", "--stop-time", "1.2", "--output-interval", "0.001", "--quiet", "--out",
                 "f.csv"]) == 0
    assert main(["plot", "f.csv", "--variables", "yaw,roll,controller.Phi", "--out", "f.png"]) == 0
    assert Image.open("f.png").size[0] > 500
    assert main(["animate", "f.csv", "--start-time", "0.9", "--duration", "1", "--fps", "6"]) == 0
    out = capsys.readouterr().out
    im = Image.open("f.gif")
    assert im.n_frames == 6 and "wrote f.gif" in out
    # the frames differ: the robot moves (the wriggle runs from 1 s)
    im.seek(0)
    a = np.asarray(im.convert("L"), dtype=float)
    im.seek(5)
    b = np.asarray(im.convert("L"), dtype=float)
    assert np.mean(np.abs(a - b) > 0) > 0.001


def test_display_units_of_the_figures():
    from wriggle.figures import display, unit_of

    assert unit_of("rigid_body.yaw") == "rad" and unit_of("controller.torque_cmd_x") == "N.m"
    f, label = display("rigid_body.yaw_rate")
    assert f == pytest.approx(180 / math.pi) and label.endswith("(deg/s)")
    f, label = display("wing_aero.torque_x")
    assert f == 1e6 and "N m" in label
    assert display("mystery.column") == (1.0, "mystery.column")


def test_info_parameters_lists_every_parameter_with_its_value_unit_range_and_source(capsys):
    """`wriggle info SYSTEM --parameters`: one line per parameter of every component, the
    system's value marked *, else the FMU's start, with unit, range, variability and the
    description that names its source; the count per component is the FMU's."""
    from wriggle.systems import shipped

    assert main(["info", "heading-robot", "--parameters"]) == 0
    out = capsys.readouterr().out
    lines = [ln.split() for ln in out.splitlines() if ln.startswith("    ")]
    by_name = {ln[0]: ln for ln in lines}
    assert by_name["kd_attitude*"][1:3] == ["9e-08", "N.m.s/rad"]   # set by the system
    assert by_name["kp_attitude"][1:5] == ["4e-06", "N.m/rad", "0", ".."]  # the FMU's start
    assert by_name["rate_source*"][1:3] == ["2", "(motion_capture)"]
    assert "[paper, Table I]" in " ".join(by_name["J1"])
    s = shipped("heading-robot")
    for c in s.components.values():
        n = sum(v.causality == "parameter" for v in c.md.modelVariables)
        assert f"parameters ({n}; * set by the system" in out

"""The co-simulation algorithms are one table of the compiled loop (native/algorithm.hpp), chosen
by name end to end: the master, the command line and the kernel list the same names, and an
unknown name is refused in one line naming them. What each does to a value that crosses a
link is checked here on a two-component chain; test_loop.py holds every algorithm of the table
to the Python oracle, bit for bit."""
import numpy as np
import pytest

from wriggle.orchestrator import CosimError, Master, run
from wriggle.orchestrator._kernel import Schedule
from wriggle.orchestrator import algorithms
from wriggle.systems import shipped


def test_the_table_names_and_describes_each_algorithm_and_gauss_seidel_comes_first():
    table = algorithms()
    assert list(table)[:2] == ["gauss-seidel", "jacobi"] and all(len(about) > 20 for about in table.values())


def test_the_command_line_offers_the_tables_names():
    from wriggle.cli import build_parser

    parser = build_parser()
    run_parser = parser._subparsers._group_actions[0].choices["run"]
    (action,) = [a for a in run_parser._actions if a.dest == "algorithm"]
    assert list(action.choices) == list(algorithms()) and action.default == "gauss-seidel"


def test_an_unknown_algorithm_is_refused_naming_the_known_ones():
    with pytest.raises(CosimError, match="unknown algorithm 'newton'; choose one of gauss-seidel, jacobi"):
        Master(shipped("kinematics"), algorithm="newton")
    m = Master(shipped("kinematics"), stop_time=0.01)
    m.initialize()
    try:
        comps, links, records, inputs, _, before, first = m._schedule_arguments()
        with pytest.raises(ValueError, match="unknown co-simulation algorithm 'newton'; the algorithms are: "
                                             "gauss-seidel, jacobi"):
            Schedule(comps, links, records, inputs, "newton", before, first)
    finally:
        m.close()


def test_gauss_seidel_passes_a_feedthrough_output_within_the_point_and_jacobi_does_not():
    """flight: the wings' loads feed through from their kinematics inputs. Under Gauss-Seidel the
    body's torque input at every point is the wings' torque output of that point (the wings'
    inputs set first); under Jacobi every output is read before any input is set, so the body
    gets the wings' output of the inputs before, and the two differ where the loads move (a
    body started at 10 deg of roll, which the controller rolls back)."""
    keys = ["wing_aero.torque_x", "rigid_body.torque_x"]
    s = shipped("flight")
    s.set("rigid_body.roll0", "10deg")  # the controller rolls the body back: the loads move
    gs = run(s, stop_time=0.02, variables=keys, progress=False)
    ja = run(s, stop_time=0.02, variables=keys, progress=False, algorithm="jacobi")
    assert np.ptp(gs["wing_aero.torque_x"]) > 0
    assert np.array_equal(gs["rigid_body.torque_x"], gs["wing_aero.torque_x"])
    assert not np.array_equal(ja["rigid_body.torque_x"], ja["wing_aero.torque_x"])

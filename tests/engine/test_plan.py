"""The plan of a run: swaps keep the wiring, the execution order follows the declared
feedthrough, an algebraic loop is named."""
import zipfile

import pytest

import wriggle
from wriggle.orchestrator import System, CosimError
from wriggle.systems import shipped
from wriggle.analysis import run
from wriggle.orchestrator.plan import execution_order


def test_swap_quasi_steady_for_stroke_averaged_in_flight():
    s = shipped("flight")
    s.swap("wing_aero", wriggle.fmu_path("WingAeroStrokeAveraged"))
    r = run(s, stop_time=0.3, progress=False, variables=["rigid_body.pos_z", "wing_aero.force_z"])
    assert r.completed
    assert abs(r["rigid_body.pos_z"][-1]) < 1e-3


def test_swap_to_an_fmu_lacking_ports_lists_missing_and_offered():
    s = shipped("flight")
    with pytest.raises(CosimError) as e:
        s.swap("wing_aero", wriggle.fmu_path("RigidBody"))
    msg = str(e.value)
    assert "lacks the connected port(s)" in msg and "Phi_delta" in msg.split("it offers:")[0]
    assert "force_x" in msg.split("it offers:")[1]


def test_algebraic_loop_is_reported_by_name():
    sa = wriggle.fmu_path("WingAeroStrokeAveraged")
    s = System("loop").add("a", sa).add("b", sa)
    s.connect("a", "force_z", "b", "Phi")
    s.connect("b", "force_z", "a", "Phi")
    with pytest.raises(CosimError) as e:
        execution_order(s)
    assert str(e.value) in [f"algebraic loop: {x}.force_z -> {y}.Phi, {y}.force_z -> {x}.Phi (within a step, "
                            f"{y}.force_z on {y}.Phi, {x}.force_z on {x}.Phi: each output on it depends directly on "
                            f"the input before it)" for x, y in ("ab", "ba")], str(e.value)


def test_execution_order_puts_feedthrough_after_its_source():
    order = execution_order(shipped("flight"))
    assert order.index("controller") < order.index("wing_aero")


def test_type_mismatched_connection_is_refused():
    s = shipped("flight")
    with pytest.raises(CosimError, match="is a output, not an output|type mismatch|not an input"):
        s.connect("controller", "saturated", "rigid_body", "force_x")


@pytest.mark.parametrize("fmu", ["FlightController", "WingAeroQuasiSteady", "WingAeroStrokeAveraged", "RigidBody",
                                 "Sensors"])
def test_direct_feedthrough_is_read_from_the_model_structure(fmu):
    """output_depends_on_inputs against the modelDescription read here with ElementTree: an
    output depends directly on the inputs if its <Unknown> lists an input among its
    dependencies, or lists no dependencies attribute at all; every FMU has outputs both ways
    or all one way, and an unknown name has none."""
    import xml.etree.ElementTree as ET

    from wriggle.orchestrator.plan import output_depends_on_inputs
    from wriggle.orchestrator.system import Component

    path = wriggle.fmu_path(fmu)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    svs = root.find("ModelVariables").findall("ScalarVariable")
    comp = Component("x", path)
    expected = {}
    for u in root.find("ModelStructure/Outputs").findall("Unknown"):
        v = svs[int(u.get("index")) - 1]
        deps = u.get("dependencies")
        expected[v.get("name")] = deps is None or any(
            svs[int(d) - 1].get("causality") == "input" for d in deps.split())
    assert expected and all(output_depends_on_inputs(comp, n) == e for n, e in expected.items())
    assert not output_depends_on_inputs(comp, "no_such_output")
    if fmu in ("WingAeroQuasiSteady", "Sensors"):
        assert any(expected.values()) and not all(expected.values())  # both kinds are there


def test_execution_order_is_the_feedthrough_order_whatever_the_insertion_order():
    """Components added body, wings, controller: the wings' forces feed through from their
    kinematic inputs, so the wings must have their inputs set (and be read) before the body
    takes their forces: the order follows the dependencies, not the file."""
    src = shipped("flight")
    s = System("reversed")
    for name in ("rigid_body", "wing_aero", "controller"):
        s.add(name, src.components[name].fmu)
    for k in src.connections:
        s.connect(k.src, k.src_var, k.dst, k.dst_var)
    order = execution_order(s)
    assert order == ["wing_aero", "rigid_body", "controller"], order


def test_feedthrough_follows_the_declared_dependencies():
    """An output depends on the inputs when its ModelStructure entry lists one; an entry without
    a dependencies attribute means every variable (FMI 2.0.4, 2.2.8), so an input too; an empty
    list or states only mean none; an output not listed has none declared."""
    from types import SimpleNamespace as NS

    from wriggle.orchestrator.plan import input_dependencies, output_depends_on_inputs

    u, x = NS(name="u", causality="input"), NS(name="x", causality="local")

    def comp(deps):
        return NS(md=NS(outputs=[NS(variable=NS(name="other"), dependencies=[u]), NS(variable=NS(name="y"),
                                                                                    dependencies=deps)],
                        modelVariables=[u, x, NS(name="v", causality="input")]))

    assert output_depends_on_inputs(comp(None), "y") is True
    assert output_depends_on_inputs(comp([x, u]), "y") is True
    assert output_depends_on_inputs(comp([x]), "y") is False
    assert output_depends_on_inputs(comp([]), "y") is False
    assert output_depends_on_inputs(comp(None), "z") is False
    assert input_dependencies(comp(None), "y") == {"u", "v"} and input_dependencies(comp([x, u]), "y") == {"u"}


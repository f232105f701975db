"""A corpus of bad command lines and bad files: each gives a one-line error and a non-zero exit."""
import zipfile

import pytest

import wriggle
from wriggle.orchestrator import write_ssd
from wriggle.systems import shipped
from helpers import cli, one_line_error


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "notzip.ssp").write_text("plain text")
    (d / "sig.csv").write_text("time,yaw_setpoint\n0,0\n0.001,0.1\n")
    (d / "sys" / "heading_schedule.csv").parent.mkdir(parents=True, exist_ok=True)
    (d / "sys" / "heading_schedule.csv").write_text("time,target_deg\n1,30\n")
    (d / "r.csv").write_text("time,rigid_body.yaw,rigid_body.roll,rigid_body.pitch\n0,0,0,0\n0.1,0.1,0,0\n")
    good = write_ssd(shipped("stroke-averaged"), d / "sys" / "good.ssd", fmu_dir=d / "sys" / "resources")
    text = good.read_text()
    variants = {
        "unknown_instance.ssd": text.replace('startElement="controller"', 'startElement="controler"', 1),
        "unknown_variable.ssd": text.replace('startConnector="phi_left"', 'startConnector="phi_lft"', 1),
        "output_to_output.ssd": text.replace('endElement="rigid_body" endConnector="force_x"',
                                             'endElement="rigid_body" endConnector="roll"', 1),
        "duplicate.ssd": text.replace('name="wing_aero"', 'name="rigid_body"', 1),
        "missing_fmu.ssd": text.replace("RigidBody.fmu", "NoSuch.fmu"),
    }
    variants["type_mismatch.ssd"] = text.replace('startElement="controller" startConnector="phi_left"',
                                                 'startElement="controller" startConnector="saturated"', 1)
    variants["corrupt_fmu.ssd"] = text.replace("resources/RigidBody.fmu", "resources/Corrupt.fmu")
    variants["wrong_guid.ssd"] = text.replace("resources/RigidBody.fmu", "resources/WrongGuid.fmu")
    for name, t in variants.items():
        assert t != text, name
        (d / "sys" / name).write_text(t)
    (d / "sys" / "resources" / "Corrupt.fmu").write_bytes(b"PK\x03\x04 this is not an FMU")
    # an FMU whose modelDescription.xml claims another GUID than its binary
    with zipfile.ZipFile(wriggle.fmu_path("RigidBody")) as src, \
            zipfile.ZipFile(d / "sys" / "resources" / "WrongGuid.fmu", "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                import re

                data = re.sub(rb'guid="\{[0-9a-f-]+\}"', b'guid="{00000000-1111-2222-3333-444444444444}"', data)
            dst.writestr(item, data)
    return d


@pytest.mark.slow
@pytest.mark.parametrize("args,fragments", [
    (["run", "no/such/system.ssp"], ["system file not found"]),
    (["run", "NOTZIP"], ["neither an .ssd file nor a zip archive"]),
    (["run", "flight", "--set", "controler.x=1"], ["unknown instance 'controler'", "did you mean controller?"]),
    (["run", "flight", "--set", "nobody.x=1"], ["unknown instance 'nobody'", "controller, wing_aero, rigid_body"]),
    (["run", "flight", "--set", "controller.wrigle_frequency=1"], ["has no variable 'wrigle_frequency'",
                                                                    "did you mean wriggle_frequency"]),
    (["run", "flight", "--set", "controller.qqq=1"], ["has no variable 'qqq'", "none of the",
                                                       "its modelDescription.xml lists them"]),
    (["run", "flight", "--set", "controller.wriggle_frequency=fast"], ["not a valid Real value"]),
    (["run", "flight", "--set", "rigid_body.roll=1"], ["a output cannot be set"]),
    (["run", "flight", "--swap", "wing=X.fmu"], ["FMU file not found"]),
    (["run", "flight", "--swap", "nobody=RB"], ["unknown instance 'nobody'"]),
    (["run", "flight", "--step", "0"], ["step size must be positive"]),
    (["flight", "--configuration", "robot", "--aero", "stroke-averaged"], ["has no stroke-averaged wings",
                                                                            "choose quasi-steady"]),
    (["heading", "--configuration", "robot", "--aero", "stroke-averaged"], ["has no stroke-averaged wings"]),
    (["run", "flight", "--step=-1e-4"], ["step size must be positive"]),
    (["run", "flight", "--stop-time=-1"], ["is before start time"]),
    (["run", "SYS/unknown_instance.ssd"], ["unknown instance 'controler'"]),
    (["run", "SYS/unknown_variable.ssd"], ["has no output 'phi_lft'"]),
    (["run", "SYS/output_to_output.ssd"], ["output-to-output"]),
    (["run", "SYS/duplicate.ssd"], ["duplicate instance name 'rigid_body'"]),
    (["run", "SYS/missing_fmu.ssd"], ["FMU file not found"]),
    (["run", "SYS/type_mismatch.ssd"], ["type mismatch, Boolean to Real"]),
    (["run", "SYS/corrupt_fmu.ssd"], ["is not a readable FMU"]),
    (["run", "SYS/wrong_guid.ssd"], ["rigid_body: fmi2Instantiate failed", "does not match this binary"]),
    (["run", "flight", "--start-time", "2", "--stop-time", "1"], ["is before start time"]),
    (["run", "flight", "--set", "controller.mode=fast"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "controller.mode=7"], ["controller.mode: '7' is not a valid Integer value",
                                                       "1=torque, 2=flapping, 3=flight, 4=heading"]),
    (["run", "flight", "--set", "controller.wriggle_frequency=10deg"], ["is in deg, but controller.wriggle_frequency "
                                                                        "is in Hz"]),
    (["run", "flight", "--set", "controller.wriggle_phase=90furlong"], ["unknown unit 'furlong'"]),
    (["run", "flight", "--swap", "wing_aero=NoSuchModel"], ["FMU file not found: NoSuchModel",
                                                            "WingAeroQuasiSteady"]),
    (["run", "NoSuchModel.fmu"], ["FMU file not found: NoSuchModel.fmu"]),
    (["plot", "CSV", "--variables", "yawn"], ["no column 'yawn'"]),
    (["animate", "CSV", "--out", "x.avi"], ["an animation is .gif or .mp4"]),
    (["run", "flight", "--set", "controller.mode=4294967298"], ["outside the 32-bit range"]),
    (["run", "flight", "--set", "controller.mode=1e20"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "controller.mode=2.0"], ["not a valid Integer value"]),
    (["run", "flight", "--set", "nodot=1"], ["expected <instance>.<variable>"]),
    (["run", "flight", "--output-interval", "0"], ["output interval must be positive"]),
    (["run", "flight", "--variables", "rigid_body.nothing"], ["has no variable 'nothing'"]),
    (["run", "flight", "--stop-time", "0.00015"], ["not a whole number of steps"]),
    (["plot", "no.csv"], ["results file not found"]),
    (["export", "flight", "out.txt"], ["must end in .ssp"]),
    (["info", "nosuchsystem"], ["neither a shipped system"]),
    (["run", "flight", "--set", "controller.wriggle_phase=90"], ["controller.wriggle_phase = 90 rad is outside its "
                                                                 "range [-6.3, 6.3] rad; 90 looks like degrees"]),
    (["run", "heading", "--input", "controller.yaw_setpoint=SIG", "--out", "SIG"], ["is an input of this command"]),
    (["run", "flight", "--out", "DIR"], ["is a folder; give a file path"]),
    (["run", "flight", "--out", "f.txt"], ["--out f.txt", "writes .csv, .mat, .parquet", "not .txt"]),
    (["sweep", "flight", "--grid", "controller.wriggle_frequency=5", "--out", "f.parquet"], ["writes .csv", "not .parquet"]),
    (["run", "flight", "--out", "CSV/x.csv"], ["is a file, not a folder"]),
    (["heading", "--schedule", "DIR/heading_schedule.csv", "--out", "DIR"], ["heading_schedule.csv is an input"]),
    (["run", "flight", "--max-steps", "nan"], ["argument --max-steps: 'nan' is not a finite number"]),
    (["run", "flight", "--max-steps", "0.5"], ["max_steps must be a finite number of steps, at least 1"]),
    (["run", "flight", "--stop-time", "nan"], ["argument --stop-time: 'nan' is not a finite number"]),
    (["sweep", "flight", "--stop-time", "inf"], ["argument --stop-time: 'inf' is not a finite number"]),
    (["animate", "CSV", "--duration", "nan"], ["argument --duration: 'nan' is not a finite number"]),
    (["animate", "CSV", "--duration", "1000", "--fps", "30"], ["is 30000 frames, more than 1200"]),
    (["flight", "--amplitude", "nan"], ["argument --amplitude: 'nan' is not a finite number"]),
    (["sweep", "flight", "--grid", "controller.wriggle_frequency=1,nan"], ["the value nan is not a finite number"]),
    (["sweep", "flight", "--workers", "-3", "--grid", "controller.wriggle_frequency=1,2"],
     ["--workers -3: give a whole number of processes, at least 1"]),
])
def test_bad_input_is_one_line_and_non_zero(files, tmp_path, args, fragments):
    rb = str(wriggle.fmu_path("RigidBody"))
    args = [a.replace("NOTZIP", str(files / "notzip.ssp")).replace("SYS/", str(files / "sys") + "/")
            .replace("=RB", "=" + rb).replace("CSV", str(files / "r.csv")).replace("SIG", str(files / "sig.csv"))
            .replace("DIR", str(files / "sys")) for a in args]
    p = cli(*args, cwd=tmp_path)
    parsing = any(f.startswith("argument --") for f in fragments)  # argparse's refusal names the command
    one_line_error(p, *fragments, start=f"wriggle {args[0]}: error:" if parsing else "wriggle: error:")
    # nothing written outside the output path: the working folder holds at most results/
    assert {x.name for x in tmp_path.iterdir()} <= {"results"}


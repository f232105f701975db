"""The command-level plant of flight-commands, exported as one FMU, closed by a controller of
one's own in a plain FMPy co-simulation loop: at run time nothing of wriggle but the FMU.

    wriggle export flight-commands results/plant.fmu --omit controller
    python examples/fmpy_plant_loop.py results/plant.fmu --roll0 10 --stop-time 2

The plant (the drive, the wings and the body) takes thrust and roll and pitch torque commands
(drive.thrust_command, drive.torque_command_x, drive.torque_command_y) and gives the body's
state (rigid_body.roll, ... rigid_body.vel_z); the controller is examples/pd_controller.py's
PDController, called as the master calls a Python component: at each communication point the
plant's state goes to the controller's inputs and the commands it holds (from its previous step)
to the plant's inputs, then both step. The rows go to a CSV (time, then the plant's outputs named
as the master names them, plant's columns prefixed rigid_body. and drive.).
"""
import argparse
import csv
import math
import shutil
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pd_controller import STATE, PDController  # noqa: E402  (the controller beside this file)

COMMANDS = {"thrust_cmd": "drive.thrust_command", "torque_cmd_x": "drive.torque_command_x",
            "torque_cmd_y": "drive.torque_command_y"}


def fly(plant_fmu, roll0_deg=10.0, stop_time=2.0, step=1e-4, out=None):
    """The closed loop from ``roll0_deg`` of roll for ``stop_time`` s at ``step``; returns
    [(time, {plant output: value})] at every communication point and writes them to ``out``."""
    md = read_model_description(str(plant_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    state = [vr[f"rigid_body.{name}"] for name in STATE]
    commands = [vr[COMMANDS[name]] for name in COMMANDS]
    folder = extract(str(plant_fmu))
    plant = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="plant")
    controller = PDController()
    for name, value in {**PDController.inputs, **PDController.outputs, **PDController.parameters}.items():
        setattr(controller, name, value)
    rows = []
    try:
        plant.instantiate()
        plant.setupExperiment(startTime=0.0, stopTime=stop_time)
        plant.setReal([vr["rigid_body.roll0"]], [math.radians(roll0_deg)])
        plant.enterInitializationMode()
        plant.exitInitializationMode()
        n = round(stop_time / step)
        for i in range(n + 1):
            t = i * step
            y = plant.getReal(state)
            plant.setReal(commands, [getattr(controller, name) for name in COMMANDS])
            rows.append((t, dict(zip(outputs, plant.getReal([vr[o] for o in outputs])))))
            if i == n:
                break
            for name, value in zip(STATE, y):
                setattr(controller, name, value)
            controller.step(t, step)
            plant.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        plant.terminate()
    finally:
        plant.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        with open(out, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time"] + outputs)
            w.writerows([[repr(t)] + [repr(v[o]) for o in outputs] for t, v in rows])
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("plant", help="the plant FMU (wriggle export flight-commands PLANT.fmu --omit controller)")
    p.add_argument("--roll0", type=float, default=10.0, help="initial roll, deg (default %(default)s)")
    p.add_argument("--stop-time", type=float, default=2.0, help="s (default %(default)s)")
    p.add_argument("--out", default="results/fmpy_plant_loop.csv", help="CSV of the rows (default %(default)s)")
    args = p.parse_args()
    rows = fly(args.plant, args.roll0, args.stop_time, out=args.out)
    t, last = rows[-1]
    print(f"{len(rows)} points to t = {t:g} s: roll {math.degrees(last['rigid_body.roll']):+.3f} deg, pitch "
          f"{math.degrees(last['rigid_body.pitch']):+.3f} deg, height {last['rigid_body.pos_z'] * 1e3:+.3f} mm -> {args.out}")


if __name__ == "__main__":
    main()

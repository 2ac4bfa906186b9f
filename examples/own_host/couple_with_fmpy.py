"""A host's own co-simulation loop over two slosh FMUs with plain fmpy:
TankMotion drives ModalSloshing, the nine kinematics copied across at every
communication step in Jacobi order (both FMUs step from the same exchange,
as libcosim does; the FMUs' default input_mode, extrapolate, is made for it).
No slosh import is needed to run the FMUs; slosh builds them. With no
parameter set, this is `slosh run lr1 --solvers modal --coupling jacobi`.

    slosh build-fmus --out fmus_out
    python examples/own_host/couple_with_fmpy.py fmus_out [--t-end 10] [--step 0.01]

Prints the crest of eta at x/L = 1 over the last half of the run [m]."""

import argparse
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

KINEMATICS = ["sway", "sway_vel", "sway_acc", "heave", "heave_vel", "heave_acc", "roll", "roll_rate", "roll_acc"]


def open_fmu(path: Path, name: str):
    """(slave, {variable name: value reference}) of an FMI 2.0 FMU, instantiated and initialized at t = 0."""
    md = read_model_description(str(path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave, {v.name: v.valueReference for v in md.modelVariables}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fmus", type=Path, help="folder with TankMotion.fmu and ModalSloshing.fmu")
    ap.add_argument("--t-end", type=float, default=10.0, help="[s]")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s]")
    a = ap.parse_args(argv)
    motion, mv = open_fmu(a.fmus / "TankMotion.fmu", "motion")   # lr1's sway at 1.02 omega_r by default
    tank, tv = open_fmu(a.fmus / "ModalSloshing.fmu", "tank")
    n = int(round(a.t_end / a.step))
    eta = []
    for k in range(n):
        t = k * a.step
        tank.setReal([tv[v] for v in KINEMATICS], motion.getReal([mv[v] for v in KINEMATICS]))  # the kinematics at t
        motion.doStep(currentCommunicationPoint=t, communicationStepSize=a.step)
        tank.doStep(currentCommunicationPoint=t, communicationStepSize=a.step)
        eta.append(tank.getReal([tv["eta_100"]])[0])                                            # eta at t + step
    for slave in (motion, tank):
        slave.terminate()
        slave.freeInstance()
    crest = max(eta[n // 2:])
    print(f"crest of eta at x/L = 1 over {a.t_end / 2:g}-{a.t_end:g} s: {crest:.6g} m")
    return eta


if __name__ == "__main__":
    sys.exit(0 if main() else 1)

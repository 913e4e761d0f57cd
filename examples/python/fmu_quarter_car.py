"""The quarter car of ``abs_quarter_car.py``, braking with ABS in a turn, its tire bristle's
FMU driven by FMPy: a Python co-simulation master in a page.

The FMU is ``bristle fmu --inputs kinematics --cells 50 --out tire.fmu``: each millisecond
the master sets the wheel's kinematics — the forward speed V_cx = V of the contact point,
its lateral speed V_cy (a constant sideslip, the car in a steady turn) and the wheel's spin
rate ω — calls ``fmi2DoStep`` and reads F_x, F_y, M_z and the adhesion fraction. The FMU
forms σx = (V − ωR)/(ωR), σy = V_cy/(ωR) (11.25) itself (R: the parameter ``wheel.rr``, set
to the wheel's radius) and rolls ωR·dt of the general transient, as
``bristle.GeneralTire`` does in ``abs_quarter_car.py``: with V_cy = 0 the two runs give the
same bits (python/tests/test_fmu.py).

Run it: ``python examples/python/fmu_quarter_car.py tire.fmu [OUT_DIR]`` writes
``fmu_quarter_car.csv`` and ``fmu_quarter_car.svg`` (wheel slip, F_x/F_z, F_y/F_z and M_z
against time).
"""

import importlib.util
import pathlib
import shutil
import sys
from typing import Dict, List

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

HERE = pathlib.Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("abs_quarter_car", HERE / "abs_quarter_car.py")
abs_quarter_car = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(abs_quarter_car)

PANELS = [("kappa", "wheel slip κ", 0.0, 0.3), ("fx_n", "Fx / Fz", -1.0, 0.0),
          ("fy_n", "Fy / Fz", 0.0, 1.0), ("mz", "Mz (N·m)", -30.0, 30.0)]


class FmuTire:
    """The FMU instantiated, initialized for a wheel of radius ``radius`` (m) rolling at
    ``v0`` (m/s), with the lateral speed ``v_cy`` (m/s) of its contact point; ``roll`` is
    the quarter car's tire."""

    def __init__(self, path: str, radius: float, v0: float, v_cy: float = 0.0):
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.unzipdir = extract(path)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="tire")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setReal([self.vr[k] for k in ("wheel.rr", "V_cx", "V_cy", "omega")],
                         [radius, v0, v_cy, v0 / radius])
        self.fmu.exitInitializationMode()
        self.fz = self.fmu.getReal([self.vr["Fz"]])[0]
        self.v_cy = v_cy
        self.outputs = [self.vr[k] for k in ("Fx", "Fy", "Mz", "adhesion_fraction")]

    def roll(self, t, dt, v, omega, vr, sigma_x) -> Dict[str, float]:
        self.fmu.setReal([self.vr["V_cx"], self.vr["V_cy"], self.vr["omega"]], [v, self.v_cy, omega])
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
        fx, fy, mz, adhesion = self.fmu.getReal(self.outputs)
        return {"fx": fx, "adhesion_fraction": adhesion, "fy": fy, "fy_n": fy / self.fz, "mz": mz}

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def main(fmu_path: str, out_dir: pathlib.Path, duration: float = 1.0,
         v_cy: float = -1.0) -> Dict[str, List[float]]:
    """The run (V_cy = −1 m/s at 20 m/s: a slip angle of about 3°) written as CSV and SVG."""
    radius, v0 = 0.3, 20.0
    tire = FmuTire(fmu_path, radius, v0, v_cy)
    try:
        run = abs_quarter_car.simulate(duration, v0=v0, radius=radius, tire=tire.roll)
    finally:
        tire.close()
    abs_quarter_car.write(run, out_dir, "fmu_quarter_car", PANELS)
    return run


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: fmu_quarter_car.py TIRE.fmu [OUT_DIR]")
    r = main(sys.argv[1], pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "."))
    print(f"{len(r['t'])} steps: V {r['v'][0]:.1f} -> {r['v'][-1]:.1f} m/s, "
          f"mean Fx/Fz {sum(r['fx_n']) / len(r['fx_n']):.3f}, mean Fy/Fz {sum(r['fy_n']) / len(r['fy_n']):.3f}")

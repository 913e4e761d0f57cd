"""bristle's FMU (`bristle fmu`, FMI 2.0 Co-Simulation) driven by an independent master,
FMPy: its validation, simulations against `bristle transient --history`, the FMU-state
functions, and refusals through the logger."""

import math
import os

import numpy as np
import pytest

# FMPy is the master; without it these tests skip, unless BRISTLE_REQUIRE_FMPY=1 (CI).
if os.environ.get("BRISTLE_REQUIRE_FMPY") == "1":
    import fmpy
else:
    fmpy = pytest.importorskip("fmpy")
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from conftest import read_csv  # noqa: E402

V = 20.0  # rolling speed, m/s
A = 0.075  # the default tire's half-length, m
CELLS = 200
H = 2 * A / CELLS  # the general transient's cell, m
OUTPUTS = ["Fx", "Fy", "Mz", "MzD", "rho_x", "rho_y", "adhesion_fraction", "s"]
# The same quantities in `bristle transient --history`'s CSV.
HISTORY = ["fx", "fy", "mz", "mz_d", "rho_x", "rho_y", "adhesion_fraction", "s"]


@pytest.fixture(scope="module")
def fmus(cli, tmp_path_factory):
    """FMUs written by `bristle fmu`: the general transient with slip or kinematic inputs,
    the steady model."""
    d = tmp_path_factory.mktemp("fmu")
    out = {}
    for name, args in {
        "general": [],
        "kinematics": ["--inputs", "kinematics"],
        "steady": ["--model", "steady"],
    }.items():
        path = d / f"{name}.fmu"
        cli("fmu", "--out", path, *args)
        out[name] = str(path)
    return out


def test_fmpy_validates_every_kind_of_fmu(fmus):
    for name, path in fmus.items():
        assert validate_fmu(path) == [], name
        md = fmpy.read_model_description(path)
        assert md.fmiVersion == "2.0" and md.coSimulation.canGetAndSetFMUstate
        units = {v.name: v.unit for v in md.modelVariables}
        assert units["Fx"] == "N" and units["Mz"] == "N.m" and units["tread.kx"] == "N/m3"
    md = fmpy.read_model_description(fmus["kinematics"])
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == ["V_cx", "V_cy", "omega", "omega_z", "gamma"]


def staircase(times, values):
    """An FMPy input table holding values[k] from times[k] (a jump at each time: two rows)."""
    rows = [(times[0], *values[0])]
    for t, v_prev, v in zip(times[1:], values[:-1], values[1:]):
        rows.append((t, *v_prev))
        rows.append((t, *v))
    dtype = [("time", float), ("sigma_x", float), ("sigma_y", float), ("phi", float), ("V_r", float)]
    return np.array([(t, *v, V) for (t, *v) in rows], dtype=dtype)


def history_csv(path, s, values, eps):
    """The same staircase as a `--history` table in s (strictly ascending: each value held
    to eps before the next jump)."""
    with open(path, "w") as f:
        f.write("s,sx,sy,phi\n")
        for k, v in enumerate(values):
            f.write(f"{s[k]!r},{v[0]!r},{v[1]!r},{v[2]!r}\n")
            if k + 1 < len(values):
                f.write(f"{s[k + 1] - eps!r},{v[0]!r},{v[1]!r},{v[2]!r}\n")


INPUTS = {
    # A step of combined slip with spin at s = 0.
    "step with spin": lambda s: (0.03, -0.08, 3.0),
    # A lateral sine of wavelength 0.1 m with a spin offset.
    "sine": lambda s: (0.0, 0.05 * math.sin(2 * math.pi * s / 0.1), 1.0),
    # ABS-like: the brake slip ramps to 0.15 over 2 cm, is released to 0.02, ramps again.
    "abs table": lambda s: (0.02 + 0.13 * ((s % 0.02) / 0.02), -0.02, 0.0),
}


def simulate(path, table, dt, n, **kw):
    return fmpy.simulate_fmu(path, stop_time=n * dt, output_interval=dt, input=table, output=OUTPUTS, **kw)


@pytest.mark.parametrize("cells_a_step,steps", [(1.0, 160), (1.37, 40)])
@pytest.mark.parametrize("case", list(INPUTS))
def test_fmpy_simulation_equals_transient_history(fmus, cli, tmp_path, case, cells_a_step, steps):
    dt = cells_a_step * H / V
    times = [k * dt for k in range(steps)]
    values = [INPUTS[case](V * t) for t in times]
    r = simulate(fmus["general"], staircase(times, values), dt, steps)
    assert len(r) == steps + 1
    hist = tmp_path / "h.csv"
    history_csv(hist, [V * t for t in times], values, eps=1e-6 * H)
    out = tmp_path / "g.csv"
    cli("transient", "--model", "general", "--history", hist, "--distance", repr(steps * cells_a_step * H), "--out", out)
    g = read_csv(out)
    worst = 0.0
    for row in r:
        # The FMU's outputs are those of the last whole cell it reached.
        j = math.floor(V * row["time"] / H + 1e-9)
        assert row["s"] == pytest.approx(j * H, rel=1e-12, abs=1e-15)
        for name, col in zip(OUTPUTS, HISTORY):
            want, got = g[col][j], row[name]
            worst = max(worst, abs(got - want) / max(abs(want), 1e-300) if want != 0 else abs(got))
    # The same bits: whole cells a step line up with the history's cells, and at 1.37 cells a
    # step every cell gets the same input (the documented rule: a cell takes the input of the
    # step its midpoint is in; no midpoint falls on a step boundary in these 40 steps).
    print(f"{case}, {cells_a_step} cells a step: worst relative difference {worst:.1e}")
    assert worst == 0.0, worst


def test_a_shorter_communication_step_converges_to_the_continuous_input(fmus, cli, tmp_path):
    # The FMU holds each step's input (sampled at its start); `--history` takes the
    # continuous sine at every cell's midpoint: the difference shrinks with the step.
    L, amp, dist = 0.1, 0.05, 160 * H
    hist = tmp_path / "sine.csv"
    with open(hist, "w") as f:
        f.write("s,sy\n")
        for i in range(2001):
            s = dist * i / 2000
            f.write(f"{s!r},{amp * math.sin(2 * math.pi * s / L)!r}\n")
    out = tmp_path / "ref.csv"
    cli("transient", "--model", "general", "--history", hist, "--distance", repr(dist), "--out", out)
    ref = read_csv(out)
    errors = []
    for cells_a_step in [8, 4, 2, 1, 0.4]:
        dt = cells_a_step * H / V
        n = round(dist / (V * dt))
        t = np.array([k * dt for k in range(n + 1)])
        sy = amp * np.sin(2 * np.pi * V * t / L)
        table = np.array([(tk, 0.0, y, 0.0, V) for tk, y in zip(t, sy)],
                         dtype=[("time", float), ("sigma_x", float), ("sigma_y", float), ("phi", float), ("V_r", float)])
        r = simulate(fmus["general"], table, dt, n)
        err = 0.0
        for row in r:
            j = math.floor(V * row["time"] / H + 1e-9)
            err = max(err, abs(row["Fy"] - ref["fy"][j]))
        errors.append(err)
    print("Fy error against the continuous input, N:", errors)
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    # First order in the step: halving it halves the error (measured 15.6, 7.6, 3.8, 1.9 N
    # from 8 cells to 1). Below a cell, a cell takes the input of the step its midpoint is
    # in, sampled less than the step before it.
    assert all(1.8 < a / b < 2.2 for a, b in zip(errors[:3], errors[1:4])), errors


def slave(path, tmp_path, name="tire"):
    md = fmpy.read_model_description(path)
    unzipdir = fmpy.extract(path, str(tmp_path / name))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr


def test_fmu_state_save_restore_and_serialization_continue_exactly(fmus, tmp_path):
    fmu, vr = slave(fmus["general"], tmp_path)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["V_r"], vr["phi"]], [V, 2.0])
    fmu.exitInitializationMode()
    dt = 1e-4  # 2.67 cells
    outs = [vr[n] for n in OUTPUTS]

    def run(k0, k1):
        rows = []
        for k in range(k0, k1):
            fmu.setReal([vr["sigma_x"], vr["sigma_y"]], [0.08 * math.sin(k / 7), -0.05])
            fmu.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
            rows.append(fmu.getReal(outs))
        return rows

    run(0, 25)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    straight = run(25, 60)
    fmu.setFMUstate(state)
    assert run(25, 60) == straight
    fmu.freeFMUstate(state)
    # Into another instance of the same FMU, through the bytes.
    other, _ = slave(fmus["general"], tmp_path, "other")
    other.instantiate()
    other.setupExperiment(startTime=0.0)
    other.enterInitializationMode()
    other.exitInitializationMode()
    thawed = other.deSerializeFMUstate(blob)
    other.setFMUstate(thawed)
    fmu, saved = other, fmu
    assert run(25, 60) == straight
    for f in (saved, other):
        f.terminate()
        f.freeInstance()


def test_bad_parameters_and_inputs_give_the_error_status_and_a_logged_message(fmus):
    messages = []

    def logger(env, name, status, category, message):
        messages.append((status, message.decode()))

    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        fmpy.simulate_fmu(fmus["general"], stop_time=0.01, start_values={"tread.kx": -3e7}, logger=logger)
    assert any(s == 3 and "tread.kx" in m and "[1e3, 1e13]" in m for s, m in messages), messages
    messages.clear()
    table = np.array([(0.0, 0.0, 0.0, 0.0, V), (0.005, 0.0, 0.0, 0.0, V), (0.005, float("nan"), 0.0, 0.0, V), (0.01, float("nan"), 0.0, 0.0, V)],
                     dtype=[("time", float), ("sigma_x", float), ("sigma_y", float), ("phi", float), ("V_r", float)])
    with pytest.raises(Exception, match="fmi2SetReal"):
        fmpy.simulate_fmu(fmus["general"], stop_time=0.01, output_interval=1e-3, input=table, logger=logger)
    assert any(s == 3 and "sigma_x" in m and "finite" in m for s, m in messages), messages
    messages.clear()
    with pytest.raises(Exception):
        fmpy.simulate_fmu(fmus["steady"], stop_time=0.01, start_values={"grid.panels": 0}, logger=logger)
    assert any("grid.panels" in m for _, m in messages), messages


def test_the_kinematic_fmu_brakes_a_locked_wheel_with_the_sliding_force(fmus):
    # A wheel locked at 10 m/s (omega = 0): the low-speed rule rolls the patch at v_low.
    r = fmpy.simulate_fmu(fmus["kinematics"], stop_time=0.4, output_interval=1e-3,
                          start_values={"V_cx": 10.0, "omega": 0.0}, output=["Fx", "sigma_x", "adhesion_fraction"])
    fz = 2 / 3 * 3.0e5 * 4 * 0.075 * 0.056
    assert r["sigma_x"][-1] == pytest.approx(10.0 / 0.5)
    assert r["Fx"][-1] == pytest.approx(-fz / 1.2, rel=0.01)
    assert np.all(np.isfinite(r["Fx"]))


def test_the_steady_fmu_is_the_steady_solve(fmus, cli):
    table = np.array([(0.0, 0.05, -0.05, 1.0, V)],
                     dtype=[("time", float), ("sigma_x", float), ("sigma_y", float), ("phi", float), ("V_r", float)])
    r = fmpy.simulate_fmu(fmus["steady"], stop_time=0.002, output_interval=1e-3, input=table, output=["Fx", "Fy", "MzD"])
    p = cli("solve", "--sx", "0.05", "--sy", "-0.05", "--phi", "1", "--format", "json", "--no-estimate")
    import json

    j = json.loads(p.stdout)
    assert r["Fx"][-1] == j["fx"] and r["Fy"][-1] == j["fy"] and r["MzD"][-1] == j["mz_d"]


def _example(name):
    import importlib.util

    from conftest import ROOT

    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / "python" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_fmu_quarter_car_example_is_the_stepping_api_s_run(cli, tmp_path):
    """examples/python/fmu_quarter_car.py (0.3 s): the FMU with kinematic inputs driven by
    FMPy's FMU2Slave gives the same bits as bristle.GeneralTire in abs_quarter_car.py where
    the car goes straight; in a turn it writes the CSV and the picture, Fy > 0 for V_cy < 0."""
    pytest.importorskip("bristle")
    path = tmp_path / "k.fmu"
    cli("fmu", "--inputs", "kinematics", "--cells", "50", "--out", path)
    fq = _example("fmu_quarter_car")
    straight = fq.FmuTire(str(path), 0.3, 20.0, 0.0)
    via_fmu = fq.abs_quarter_car.simulate(0.3, tire=straight.roll)
    straight.close()
    direct = fq.abs_quarter_car.simulate(0.3)
    for k in ("fx", "kappa", "v", "omega", "adhesion_fraction"):
        assert via_fmu[k] == direct[k], k
    run = fq.main(str(path), tmp_path, duration=0.3)
    assert min(run["fy_n"][50:]) > 0.1 and max(run["kappa"]) > 0.1
    assert (tmp_path / "fmu_quarter_car.svg").read_text().startswith("<svg")

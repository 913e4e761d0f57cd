"""The Python package against the command line: the same numbers (to the last digit the CLI
prints, which is the shortest round-trip form, so: equal floats), clear exceptions for bad
input, broadcasting, pickling, the GIL released."""

import math
import os
import pickle
import threading
import time
import tomllib

import numpy as np
import pytest

import bristle
from conftest import ROOT, read_csv, read_json

CHAPTER = tomllib.loads((ROOT / "tests" / "data" / "chapter-values.toml").read_text())
NEEDS_GPU = os.environ.get("BRISTLE_REQUIRE_GPU") == "1"


def same(a, b):
    """Equal floats (None and NaN for an empty field)."""
    if a is None or (isinstance(a, float) and math.isnan(a)):
        return b is None or (isinstance(b, float) and math.isnan(b))
    return a == b


def ellipse_file(tmp_path):
    p = tmp_path / "ellipse.toml"
    p.write_text('[patch]\nshape = "ellipse"\n')
    return p


def test_readme_example():
    r = bristle.solve(bristle.Tire(), 0.05, -0.05, 0.0)
    assert set(r) == set(bristle.STEADY_COLUMNS)
    assert all(isinstance(v, float) for v in r.values())
    # Fig. 11.19a: -0.41, 0.41 (two printed decimals).
    assert round(r["fx_n"], 2) == -0.41 and round(r["fy_n"], 2) == 0.41


@pytest.mark.parametrize("case", CHAPTER["figure"], ids=lambda c: c["id"])
def test_chapter_cases_equal_the_cli(cli, tmp_path, case):
    params = tmp_path / "case.toml"
    patch = "".join(f"{k} = {case[k]}\n" for k in ("a", "b") if k in case)
    params.write_text(f'[patch]\nshape = "{case["shape"]}"\n{patch}')
    args = ["solve", "--engine", "cpu", "--format", "json", "--params", params]
    tire = bristle.Tire(params)
    assert tire == bristle.Tire(**{k: case[k] for k in ("shape", "a", "b") if k in case})
    sx, sy, phi = case["slip"]
    out = read_json(cli(*args, "--sx", sx, "--sy", sy, "--phi", phi).stdout)
    r = bristle.solve(tire, sx, sy, phi, engine="cpu")
    for k in bristle.STEADY_COLUMNS:
        assert same(r[k], out[k]), (k, r[k], out[k])
    # And the chapter's printed values, to their printed digits (tests/chapter.rs's rule).
    want = case.get("fy_n_corrected", case.get("fy_n"))
    if want is not None:
        assert abs(r["fy_n"] - want) <= 0.005
    if "fx_n" in case and "fy_n_corrected" not in case:
        assert abs(r["fx_n"] - case["fx_n"]) <= 0.005
    if "mz_d" in case:
        assert abs(r["mz_d"] - case["mz_d"]) <= 0.1


def random_grid(rng):
    a = rng.uniform(-0.4, 0.1)
    b = a + rng.uniform(0.05, 0.5)
    c = rng.uniform(-0.3, 0.0)
    d = c + rng.uniform(0.05, 0.4)
    nz = int(rng.integers(1, 4))
    phi = f"{rng.uniform(-3, 0):.3f}:{rng.uniform(0, 3):.3f}:{nz}" if nz > 1 else "0.7"
    return (f"{a:.4f}:{b:.4f}:{rng.integers(3, 9)}", f"{c:.4f}:{d:.4f}:{rng.integers(3, 9)}", phi)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_surface_equals_the_cli_csv(cli, tmp_path, seed):
    rng = np.random.default_rng(seed)
    sx, sy, phi = random_grid(rng)
    shape = ["rectangle", "ellipse", "superellipse"][seed % 3]
    params = tmp_path / "t.toml"
    mu0 = round(float(rng.uniform(0.6, 1.2)), 3)
    params.write_text(f'[patch]\nshape = "{shape}"\n[friction]\nmu0 = {mu0}\n')
    out = tmp_path / "s.csv"
    cli("surface", "--engine", "cpu", "--params", params, "--sx", sx, "--sy", sy,
        "--phi", phi, "--out", out)
    want = read_csv(out)
    got = bristle.surface(bristle.Tire(params), sx=sx, sy=sy, phi=phi, engine="cpu")
    assert list(got) == list(want)
    for k in want:
        assert len(got[k]) == len(want[k])
        for g, w in zip(got[k], want[k]):
            assert same(float(g), w), (k, g, w)


def test_surface_in_the_users_variables_equals_the_cli(cli, tmp_path):
    out = tmp_path / "s.csv"
    cli("surface", "--engine", "cpu", "--kappa", "-0.2:0.3:6", "--alpha-deg", "-8:8:5",
        "--gamma-deg", "-4:4:3", "--no-estimate", "--out", out)
    want = read_csv(out)
    got = bristle.surface(bristle.Tire(), kappa="-0.2:0.3:6", alpha_deg=(-8, 8, 5),
                          gamma_deg="-4:4:3", estimate=False, engine="cpu")
    assert list(got) == list(want)
    for k in want:
        for g, w in zip(got[k], want[k]):
            assert same(float(g), w), (k, g, w)


def test_surface_as_frame():
    pd = pytest.importorskip("pandas")
    df = bristle.surface(bristle.Tire(), sx="0:0.1:3", sy=0.0, as_frame=True, engine="cpu")
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(bristle.STEADY_COLUMNS) and len(df) == 3


def test_field_equals_the_cli(cli, tmp_path):
    out = tmp_path / "f.csv"
    cli("field", "--engine", "cpu", "--sx", 0.1, "--sy", 0.05, "--phi", 2.0, "--nx", 13,
        "--ny", 7, "--out", out)
    want = read_csv(out)
    f = bristle.field(bristle.Tire(), 0.1, 0.05, 2.0, nx=13, ny=7)
    assert f["x"].shape == (7, 13)
    for k in ("x", "y", "ex", "ey", "tx", "ty"):
        assert [float(v) for v in f[k].reshape(-1)] == want[k], k
    assert list(f["state"].reshape(-1)) == want["state"]
    assert {"adhesion", "sliding"} == set(want["state"])
    tot = bristle.solve(bristle.Tire(), 0.1, 0.05, 2.0, engine="cpu")
    assert f["totals"]["fx"] == tot["fx"] and f["totals"]["mz"] == tot["mz"]
    assert len(f["separation_y"]) == 7


@pytest.mark.parametrize("model,direction,value", [
    ("linear", "sx", -0.1),
    ("semi-nonlinear", "sy", 0.2),
    ("nonlinear", "sx", -0.21),
    ("full-patch", "sy", -0.21),
])
def test_transient_equals_the_cli(cli, tmp_path, model, direction, value):
    # chi = 0: the full-patch model assumes mu0 = mu1.
    params = tmp_path / "chi0.toml"
    params.write_text("[friction]\nchi = 0.0\n")
    out = tmp_path / "t.csv"
    cli("transient", "--engine", "cpu", "--params", params, "--model", model,
        f"--{direction}", value, "--distance", 0.1, "--out", out)
    want = read_csv(out)
    got = bristle.transient(bristle.Tire(params), model, **{direction: value}, distance=0.1)
    assert list(got) == list(want)
    for k in want:
        assert [float(v) for v in got[k]] == want[k], k


@pytest.mark.parametrize("model", ["linear", "semi-nonlinear", "nonlinear"])
def test_combined_slip_transient_equals_the_cli(cli, tmp_path, model):
    # One request for both front doors: σx and σy together drive the single-point models.
    out = tmp_path / "c.csv"
    cli("transient", "--engine", "cpu", "--model", model, "--sx", 0.03, "--sy", -0.05,
        "--distance", 0.05, "--out", out)
    want = read_csv(out)
    got = bristle.transient(bristle.Tire(), model, sx=0.03, sy=-0.05, distance=0.05)
    assert list(got) == list(want)
    for k in want:
        assert [float(v) for v in got[k]] == want[k], k


def test_general_transient_with_spin_equals_the_cli(cli, tmp_path):
    out = tmp_path / "g.csv"
    cli("transient", "--engine", "cpu", "--model", "general", "--sy", 0.05, "--input", "sine",
        "--wavelength", 0.2, "--phi", 1.5, "--distance", 0.05, "--out", out)
    want = read_csv(out)
    # The command line's --input applies to every given direction: φ is a sine too.
    got = bristle.transient(bristle.Tire(), "general", sy=bristle.Sine(0.05, 0.2),
                            phi=bristle.Sine(1.5, 0.2), distance=0.05)
    assert list(want) == list(bristle.GENERAL_COLUMNS)
    for k in bristle.GENERAL_COLUMNS:
        assert [float(v) for v in got[k]] == want[k], k


def test_general_transient_snapshots_equal_the_cli(cli, tmp_path):
    out = tmp_path / "g.csv"
    cli("transient", "--engine", "cpu", "--model", "general", "--sx", 0.1, "--sy", -0.05,
        "--phi", 2.0, "--from-steady", "--snapshots", "0.01,0.02", "--distance", 0.03,
        "--out", out)
    want = read_csv(out)
    field = read_csv(tmp_path / "g_field.csv")
    got = bristle.transient(bristle.Tire(), "general", sx=0.1, sy=-0.05, phi=2.0,
                            from_steady=True, snapshots=[0.01, 0.02], distance=0.03)
    for k in bristle.GENERAL_COLUMNS:
        assert [float(v) for v in got[k]] == want[k], k
    assert len(got["snapshots"]) == 2
    rows = [(sn["s"], i) for sn in got["snapshots"] for i in range(len(sn["x"]))]
    assert [r[0] for r in rows] == field["s"]
    for k in ("x", "y", "ex", "ey", "tx", "ty"):
        assert [float(v) for sn in got["snapshots"] for v in sn[k]] == field[k], k
    assert [v for sn in got["snapshots"] for v in sn["state"]] == field["state"]


def test_transient_table_input():
    s = [0.0, 0.02, 0.04, 0.1]
    sig = [0.0, 0.1, -0.05, 0.0]
    got = bristle.transient(bristle.Tire(), "nonlinear", sx=bristle.Table(s, sig), distance=0.1)
    assert np.max(np.abs(got["sigma_x"] - np.interp(got["s"], s, sig))) < 1e-15
    assert np.all(got["sigma_y"] == 0.0)
    # Back to 0 slip at the end: the force decays towards 0.
    assert abs(got["fx"][-1]) < abs(got["fx"]).max()


def test_characteristics_equal_the_cli(cli):
    want = read_json(cli("characterize", "--engine", "cpu").stdout)
    got = bristle.characteristics(bristle.Tire())
    for k in ("c_sigma", "c_sigma_y", "c_phi", "c_gamma", "c_m_sigma", "c_m_phi", "sigma_s",
              "sigma_p", "mu_p", "ft_max", "ft_sigma_s", "ft_asymptote",
              "relaxation_length_x", "relaxation_length_y"):
        assert got[k] == want[k], k
    for k in "bcde":
        assert got["magic_formula"][k] == want["magic_formula"][k]
        assert got["magic_formula_lsq"][k] == want["magic_formula_lsq"][k]


def test_broadcasting_matches_points():
    t = bristle.Tire()
    sx = np.linspace(-0.2, 0.2, 4)[:, None]
    sy = np.array([-0.1, 0.0, 0.05])[None, :]
    r = bristle.solve(t, sx, sy, 0.5, engine="cpu")
    assert r["fx"].shape == (4, 3) and r["phi"].shape == (4, 3)
    for i in range(4):
        for j in range(3):
            p = bristle.solve(t, float(sx[i, 0]), float(sy[0, j]), 0.5, engine="cpu")
            assert r["fy"][i, j] == p["fy"] and r["mz"][i, j] == p["mz"]
    # Lists, 0-d arrays, a column against a row.
    assert bristle.solve(t, [0.1, 0.2], 0.0)["fx"].shape == (2,)
    assert bristle.solve(t, np.float64(0.1), np.array(0.0))["fx"] < 0.0


def test_trail_and_estimates_are_empty_where_the_cli_leaves_them():
    t = bristle.Tire()
    r = bristle.solve(t, 0.1, 0.0, 0.0, estimate=False)
    assert r["trail"] is None and r["err_est"] is None and r["err_est_mz"] is None
    a = bristle.solve(t, [0.1, 0.1], [0.0, 0.1])
    assert np.isnan(a["trail"][0]) and not np.isnan(a["trail"][1])


@pytest.mark.parametrize("call,match", [
    (lambda: bristle.solve(bristle.Tire(), float("nan"), 0.0), "point 0: input `sx`"),
    (lambda: bristle.solve(bristle.Tire(), [0.1, 0.2], [0.1, np.inf]), "point 1: input `sy`"),
    (lambda: bristle.solve(bristle.Tire(), [0.1, 0.2, 0.3], [0.1, 0.2]), "cannot be broadcast"),
    (lambda: bristle.solve(bristle.Tire(), "abc", 0.1), "`sx` must be numbers"),
    (lambda: bristle.solve(bristle.Tire(), 2e6, 0.1), "sx"),
    (lambda: bristle.solve(bristle.Tire(), 0.1, 0.1, engine="tpu"), "unknown engine `tpu`"),
    (lambda: bristle.solve(bristle.Tire(), 0.1, 0.1, panels=0), "panels"),
    (lambda: bristle.solve(bristle.Tire(), 0.1, 0.1, panels=-3), "panels"),
    (lambda: bristle.solve(bristle.Tire(), 0.1, 0.1, tol=1.0), "tol"),
    (lambda: bristle.solve(bristle.Tire(), 0.1, 0.1, sliding_model="magic"), "sliding_model"),
    (lambda: bristle.Tire(mu0=-1.0), "friction.mu0"),
    (lambda: bristle.Tire(mu0=float("nan")), "friction.mu0"),
    (lambda: bristle.Tire(k=1e7, kx=1e7), "tread.k"),
    (lambda: bristle.Tire(kx=1e7), "tread.ky"),
    (lambda: bristle.Tire(k=float("nan")), "parameter `tread.k` = NaN"),
    (lambda: bristle.Tire(shape="x" * 100000), "(100000 characters)"),
    (lambda: bristle.Tire(p0=1e5, fz=3000.0), "pressure.p0"),
    (lambda: bristle.Tire(shape="triangle"), "unknown patch shape `triangle`"),
    (lambda: bristle.Tire(shape=3), "`shape` must be a string"),
    (lambda: bristle.Tire(mu0="high"), "`mu0` must be a number"),
    (lambda: bristle.Tire(n=4.0), "superellipse"),
    (lambda: bristle.Tire(wheelbase=2.7), "unknown tire parameter `wheelbase`"),
    (lambda: bristle.surface(bristle.Tire(), sx="0:1:0", sy=0.0), "sx"),
    (lambda: bristle.surface(bristle.Tire(), sx="1:0:5", sy=0.0), "sx"),
    (lambda: bristle.surface(bristle.Tire(), sx="0:0.1:3"), "give `sy` or `alpha_deg`"),
    (lambda: bristle.surface(bristle.Tire(), sx=0.1, kappa=0.1, sy=0), "not both"),
    (lambda: bristle.surface(bristle.Tire(), kappa="0:1:3", sy=0.0), "kappa"),
    (lambda: bristle.surface(bristle.Tire(), sx=[0.1, 0.2], sy=0.0), "`sx` must be"),
    (lambda: bristle.field(bristle.Tire(), 0.1, 0.0, nx=0), "nx"),
    (lambda: bristle.field(bristle.Tire(), 0.1, 0.0, ny=5000), "ny"),
    (lambda: bristle.transient(bristle.Tire(), "quantum", sx=0.1), "unknown model `quantum`"),
    (lambda: bristle.transient(bristle.Tire(), "nonlinear"), "give the input"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=0.1, phi=1.0),
     "belong to the general model"),
    (lambda: bristle.transient(bristle.Tire(chi=0.0), "full-patch", sx=0.1, sy=0.1),
     "one direction at a time"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=bristle.Sine(0.1, -1.0)),
     "wavelength"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=bristle.Table([0, 0], [0, 1])),
     "sx"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=0.1, cells=2), "cells"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx="big"), "`sx` must be"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=0.1,
                               distance=float("nan")), "distance"),
    (lambda: bristle.transient(bristle.Tire(), "full-patch", sx=0.1), "friction.chi"),
    (lambda: bristle.transient(bristle.Tire(), "linear", sx=0.1, snapshots=[0.1]),
     "general"),
    (lambda: bristle.transient(bristle.Tire(), "general", sx=0.1, snapshots="x"),
     "snapshots"),
])
def test_bad_input_raises_a_clear_value_error(call, match):
    with pytest.raises(ValueError, match=match.replace("(", r"\(").replace(")", r"\)")):
        call()


@pytest.mark.parametrize("value", [np.array([0.1 + 0.2j]), np.array(["2020-01-01"], dtype="datetime64[D]"),
                                   np.array([True, False]), np.array([0.1, None], dtype=object)])
def test_arrays_must_be_real_numbers(value):
    with pytest.raises(TypeError, match="`sx` must be real numbers"):
        bristle.solve(bristle.Tire(), value, 0.1, engine="cpu")


@pytest.mark.parametrize("kw, match", [({"nx": 5.7}, "`nx` must be an integer"),
                                       ({"nx": -1}, "`nx` = -1"), ({"ny": True}, "`ny` must be an integer")])
def test_integer_options_refuse_floats_and_negatives(kw, match):
    with pytest.raises(ValueError, match=match):
        bristle.field(bristle.Tire(), 0.1, 0.0, **kw)
    if "nx" in kw and kw["nx"] == -1:
        with pytest.raises(ValueError, match="`cells` = -5"):
            bristle.transient(bristle.Tire(), "linear", sx=0.1, cells=-5)


def test_wrong_types_raise():
    with pytest.raises(TypeError, match="bristle.Tire"):
        bristle.solve({"mu0": 1.0}, 0.1, 0.1)
    with pytest.raises(TypeError):
        bristle.solve(bristle.Tire(), 0.1, 0.1, pannels=4)  # a typo of a keyword
    with pytest.raises(OSError, match="missing.toml"):
        bristle.Tire("/nonexistent/missing.toml")


def test_parameter_file_errors_read_as_the_cli(cli, tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[friction]\nmu0 = 1.0\nfoo = 2\n")
    cli_err = cli("solve", "--params", p, "--sx", 0.1, "--sy", 0.0, ok=False)
    assert cli_err.returncode != 0
    with pytest.raises(ValueError) as e:
        bristle.Tire(p)
    assert "foo" in str(e.value) and str(e.value) in cli_err.stderr


def test_tire_from_a_file_with_overrides(tmp_path):
    p = ellipse_file(tmp_path)
    t = bristle.Tire(p, mu0=0.8, k=2e7)
    assert t.params()["shape"] == "ellipse" and t.params()["mu0"] == 0.8
    assert t.params()["kx"] == 2e7 == t.params()["ky"]
    # k replaces a file's kx/ky, fz a file's p0.
    q = tmp_path / "aniso.toml"
    q.write_text("[tread]\nkx = 3e7\nky = 2e7\n[pressure]\np0 = 2e5\n")
    t = bristle.Tire(q, k=1e7, fz=3360.0)
    assert t.params()["kx"] == 1e7 and abs(t.fz - 3360.0) < 1e-9
    # The TOML it writes reads back to the same tire.
    r = tmp_path / "back.toml"
    r.write_text(t.to_toml())
    assert bristle.Tire(r) == t


def test_tire_params_and_pickle_round_trip():
    t = bristle.Tire(shape="superellipse", n=3.7, mu0=0.9131, chi=0.17, kx=2.9e7, ky=1.7e7,
                     eps_r=0.3, c_r=0.004)
    assert bristle.Tire(**t.params()) == t
    u = pickle.loads(pickle.dumps(t))
    assert u == t and u is not t
    assert bristle.solve(u, 0.1, 0.2, 1.0)["fx"] == bristle.solve(t, 0.1, 0.2, 1.0)["fx"]
    assert bristle.Tire() == bristle.Tire() and bristle.Tire(mu0=0.9) != bristle.Tire()
    assert abs(bristle.Tire().fz - 3360.0) < 1e-9 and abs(bristle.Tire().mu1 - 1 / 1.2) < 1e-15


def test_deterministic():
    t = bristle.Tire(shape="ellipse")
    sx = np.linspace(-0.3, 0.3, 41)
    a = bristle.solve(t, sx[:, None], sx[None, :], 2.0, engine="cpu")
    b = bristle.solve(t, sx[:, None], sx[None, :], 2.0, engine="cpu")
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True)


def test_the_gil_is_released_while_solving():
    """A Python thread keeps running while another solves (a GIL-holding solve would stop it
    for the whole call)."""
    t = bristle.Tire(shape="ellipse")
    sx = np.linspace(-0.3, 0.3, 150)
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    th = threading.Thread(target=ticker)
    th.start()
    t0 = time.perf_counter()
    bristle.solve(t, sx[:, None], sx[None, :], 3.0, engine="cpu", steps=96)
    t1 = time.perf_counter()
    done.set()
    th.join()
    inside = [x for x in ticks if t0 < x < t1]
    assert t1 - t0 > 0.2, "the solve is too short to tell"
    # A held GIL lets no tick in until the call returns; released, the ticker runs every few
    # ms of the solve (10 of an expected ~100 leave room for a loaded machine).
    assert len(inside) >= 10, (len(inside), t1 - t0)


def _gpu_or_skip():
    """Skips the test where wgpu finds no adapter (fails instead with BRISTLE_REQUIRE_GPU=1)."""
    try:
        bristle.engine_info("gpu")
    except ValueError as e:
        if NEEDS_GPU:
            raise
        pytest.skip(f"no GPU adapter: {e}")


def test_gpu_engine_agrees_with_the_cpu():
    _gpu_or_skip()
    rng = np.random.default_rng(7)
    sx = rng.uniform(-0.4, 0.4, 400)
    sy = rng.uniform(-0.4, 0.4, 400)
    phi = rng.uniform(-4, 4, 400)
    t = bristle.Tire()
    g = bristle.solve(t, sx, sy, phi, engine="gpu")
    c = bristle.solve(t, sx, sy, phi, engine="cpu")
    for k in ("fx", "fy"):
        assert np.max(np.abs(g[k] - c[k])) <= 2e-4 * t.fz, k
    assert np.max(np.abs(g["mz_d"] - c["mz_d"])) <= 2e-4 * t.fz * 0.075


def load_file(tmp_path, cli):
    p = tmp_path / "load.toml"
    p.write_text(cli("params", "--load").stdout)
    return p


def test_loads_equal_the_cli(cli, tmp_path):
    """fz= broadcast like the slips (solve) and as the outermost axis (surface): the command
    line's numbers at every load, and the tire's own where fz is its load."""
    params = load_file(tmp_path, cli)
    tire = bristle.Tire(params)
    assert tire.params()["na"] == 0.63 and tire.params()["cz"] == 1.24e5
    assert bristle.Tire(**tire.params()) == tire
    assert pickle.loads(pickle.dumps(tire)) == tire
    out = tmp_path / "s.csv"
    cli("surface", "--engine", "cpu", "--params", params, "--fz", "1680:5040:3",
        "--sx", "-0.1:0.1:3", "--alpha-deg", "-6:6:4", "--out", out, "--no-plots")
    want = read_csv(out)
    got = bristle.surface(tire, sx="-0.1:0.1:3", alpha_deg="-6:6:4", fz="1680:5040:3",
                          engine="cpu")
    assert list(got) == list(want) and len(got["fz"]) == 36
    for k in want:
        for g, w in zip(got[k], want[k]):
            assert same(float(g), w), (k, g, w)
    # solve broadcasts fz: a column of loads against a row of slips.
    fz = np.array([[1680.0], [3360.0], [5040.0]])
    r = bristle.solve(tire, np.array([-0.1, 0.0, 0.1]), 0.05, fz=fz, engine="cpu")
    assert r["fx"].shape == (3, 3)
    for i, f in enumerate([1680.0, 3360.0, 5040.0]):
        one = read_json(cli("solve", "--engine", "cpu", "--params", params, "--fz", f,
                            "--sx", "0.1", "--sy", "0.05").stdout)
        assert r["fx"][i, 2] == one["fx"] and r["fz"][i, 2] == one["fz"]
    own = bristle.solve(tire, 0.1, 0.05, fz=tire.fz, engine="cpu")
    assert own["fx"] == bristle.solve(tire, 0.1, 0.05, engine="cpu")["fx"]
    with pytest.raises(ValueError, match=r"\[load\]"):
        bristle.solve(bristle.Tire(), 0.1, 0.0, fz=3000.0)
    with pytest.raises(ValueError, match="fz"):
        bristle.surface(tire, sx=0.1, sy=0.0, fz="-5:10:2")
    # field and transient take one load: the tire at that load, as Tire.at_load gives it.
    at = tire.at_load(5040.0)
    assert at.fz == 5040.0 and at.params()["a"] > tire.params()["a"]
    f = bristle.field(tire, 0.05, 0.1, 1.0, nx=5, ny=3, fz=5040.0)
    assert np.array_equal(f["tx"], bristle.field(at, 0.05, 0.1, 1.0, nx=5, ny=3)["tx"])
    tr = bristle.transient(tire, "nonlinear", sy=0.05, distance=0.1, cells=20, fz=5040.0)
    assert np.array_equal(tr["fy"], bristle.transient(at, "nonlinear", sy=0.05, distance=0.1,
                                                      cells=20)["fy"])
    with pytest.raises(ValueError, match="one number"):
        bristle.field(tire, 0.05, 0.1, fz=[1680.0, 3360.0])


def test_ctrl_c_interrupts_a_long_solve_and_surface():
    """Ctrl-C during a long native call raises KeyboardInterrupt within a chunk's time (the
    call looks at Python's signals between chunks), not when the call returns."""
    import signal
    sx = np.linspace(-0.3, 0.3, 400_000)  # ~40 s with spin on two cores
    for call in (lambda: bristle.solve(bristle.Tire(), sx, 0.05, 0.5, engine="cpu"),
                 lambda: bristle.surface(bristle.Tire(), sx="-0.3:0.3:800", sy="-0.2:0.2:500",
                                         phi=0.5, engine="cpu")):
        timer = threading.Timer(0.5, lambda: signal.raise_signal(signal.SIGINT))
        t0 = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            call()
        took = time.monotonic() - t0
        timer.join()
        assert took < 0.5 + 1.5, f"KeyboardInterrupt after {took:.1f} s"


def test_a_request_beyond_memory_raises_memory_error(tmp_path):
    """Under an address-space limit a request whose results cannot be allocated raises
    MemoryError (the interpreter goes on), where it aborted the process."""
    import subprocess
    import sys
    code = (
        "import resource\n"
        "resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))\n"
        "import numpy as np, bristle\n"
        "sx = np.zeros(15_000_000)\n"
        "try:\n"
        "    bristle.solve(bristle.Tire(), sx, 0.05, engine='cpu')\n"
        "except MemoryError as e:\n"
        "    print('MemoryError:', e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "MemoryError: solve" in r.stdout, (r.stdout, r.stderr[-2000:])


def test_a_transient_beyond_max_memory_is_refused_before_it_runs():
    """A transient whose trace or snapshots would keep more than ``max_memory`` (bytes; 2 GB
    by default) raises ValueError with its estimate before anything runs; a bad limit is
    refused by name."""
    tire = bristle.Tire()
    out = bristle.transient(tire, "general", sx=0.1, distance=0.05, cells=200)
    assert len(out["s"]) == 67
    with pytest.raises(ValueError, match=r"trace of 67 samples: about 6 kB in memory, over the limit"):
        bristle.transient(tire, "general", sx=0.1, distance=0.05, cells=200, max_memory=1000)
    with pytest.raises(ValueError, match=r"snapshots .* field points"):
        bristle.transient(tire, "general", sx=0.1, distance=0.05, snapshots=[0.01, 0.02],
                          max_memory=1e5)
    for bad in (0, -1, float("nan")):
        with pytest.raises(ValueError, match="max_memory"):
            bristle.transient(tire, "general", sx=0.1, distance=0.05, max_memory=bad)


def test_general_tire_steps_like_the_whole_run():
    """GeneralTire stepped a cell at a time with a history's midpoint values gives the same
    numbers as transient(model="general"); a copy continues with the same numbers; steps
    that are not whole cells carry the rest; bad steps raise naming the argument."""
    import copy
    tire = bristle.Tire()
    cells, distance = 100, 0.03
    # Steps held (the midpoint values are the held ones: the same bits; a sine's midpoints
    # would differ in the last bit between NumPy's sin and Rust's).
    whole = bristle.transient(tire, "general", sx=0.08, sy=-0.05, phi=1.5,
                              distance=distance, cells=cells)
    g = bristle.GeneralTire(tire, cells=cells, sx=0.08, sy=-0.05, phi=1.5)
    h = g.cell
    assert h == 2 * tire.params()["a"] / cells
    outs = [g.output()] + [g.step(h, 0.08, -0.05, 1.5) for _ in range(1, len(whole["s"]))]
    for col in ("fx", "fy", "mz_d", "mz", "rho_x", "rho_y", "adhesion_fraction"):
        assert np.array_equal(np.array([o[col] for o in outs]), whole[col]), col
    saved = copy.copy(g)
    a = [g.step(2.5 * h, 0.1, -0.02, 0.5)["fy"] for _ in range(8)]
    b = [saved.step(2.5 * h, 0.1, -0.02, 0.5)["fy"] for _ in range(8)]
    assert a == b
    o = saved.output()
    assert 0 <= o["lag"] < h and o["s"] == pytest.approx(round(o["s"] / h) * h)
    f = saved.field()
    assert set(f["state"]) <= {"adhesion", "sliding"} and len(f["x"]) == len(f["ty"])
    for bad in (0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="ds"):
            saved.step(bad, 0.1)
    with pytest.raises(ValueError, match="sx"):
        saved.step(1e-3, float("nan"))
    with pytest.raises(TypeError, match="ds"):
        saved.step(1j, 0.1)
    with pytest.raises(ValueError, match="cells"):
        bristle.GeneralTire(tire, cells=3)
    assert saved.output() == o, "a refused step leaves the state"
    # Pickled (to bytes, as to a file) and loaded: the same continuation, bit for bit.
    back = pickle.loads(pickle.dumps(saved))
    assert [back.step(1.7 * h, 0.05, 0.1, -1.0)["fy"] for _ in range(6)] == \
        [saved.step(1.7 * h, 0.05, 0.1, -1.0)["fy"] for _ in range(6)]


def test_the_abs_quarter_car_example_runs(tmp_path):
    """examples/python/abs_quarter_car.py (0.4 s of braking): the ABS raises the slip past
    its threshold and releases it, the force stays within the friction limit, the car slows,
    and the CSV and the picture are written."""
    import importlib.util
    path = ROOT / "examples" / "python" / "abs_quarter_car.py"
    spec = importlib.util.spec_from_file_location("abs_quarter_car", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    run = mod.main(tmp_path, duration=0.4)
    k = np.array(run["kappa"])
    peak = int(np.argmax(k))
    assert k[peak] > 0.15 and k[-1] < 0.15 and peak < len(k) - 1, "one apply and release"
    fx_n = np.array(run["fx_n"])
    assert np.all(fx_n <= 1e-9) and np.all(fx_n >= -1.0)
    v = np.array(run["v"])
    assert np.all(np.diff(v) <= 1e-12) and v[-1] < 20.0 - 1.0
    assert (tmp_path / "abs_quarter_car.csv").stat().st_size > 1000
    assert (tmp_path / "abs_quarter_car.svg").read_text().startswith("<svg")


def test_general_tires_on_the_gpu_step_like_the_cpu_batch():
    """GeneralTires(engine="gpu"): the f64 kernel's steps are the CPU batch's to the rounding
    of the sums; copy() and tire(i) name the CPU engine; a bad input names the tire."""
    _gpu_or_skip()
    tire = bristle.Tire()
    n = 12
    rng = np.random.default_rng(30)
    sx0 = rng.uniform(-0.1, 0.1, n)
    kw = dict(cells=20, sx=sx0, sy=-0.05, phi=1.5, panels=2, nodes=3)
    cpu = bristle.GeneralTires(tire, n, **kw)
    gpu = bristle.GeneralTires(tire, n, engine="gpu", gpu_precision="f64", **kw)
    h = 2 * 0.075 / 20
    for _ in range(4):
        ds = h * rng.uniform(0.3, 3.5, n)
        sx = rng.uniform(-0.2, 0.2, n)
        a, b = cpu.step(ds, sx, -0.05, 1.5), gpu.step(ds, sx, -0.05, 1.5)
        assert np.array_equal(a["s"], b["s"]) and np.array_equal(a["lag"], b["lag"])
        for k in ("fx", "fy", "mz_d"):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-12 * tire.fz, k
    with pytest.raises(ValueError, match="engine"):
        gpu.copy()
    bad = np.zeros(n)
    bad[5] = np.nan
    with pytest.raises(ValueError, match="tire 5"):
        gpu.step(h, bad)
    with pytest.raises(ValueError, match="engine"):
        bristle.GeneralTires(tire, 2, engine="tpu")


def test_general_tires_step_together_like_single_tires():
    """GeneralTires: tire i stepped in the batch gives the bits of a GeneralTire stepped
    alone; scalars broadcast; wrong lengths, NaN and ds <= 0 raise naming the argument (a
    refused step moves no tire)."""
    tire = bristle.Tire()
    n = 40
    rng = np.random.default_rng(29)
    sx0 = rng.uniform(-0.2, 0.2, n)
    batch = bristle.GeneralTires(tire, n, cells=20, sx=sx0, sy=0.05, phi=1.0, panels=2, nodes=3)
    singles = [bristle.GeneralTire(tire, cells=20, sx=sx0[i], sy=0.05, phi=1.0, panels=2,
                                   nodes=3) for i in range(n)]
    h = singles[0].cell
    for _ in range(5):
        ds = h * rng.uniform(0.3, 2.5, n)
        sx = rng.uniform(-0.3, 0.3, n)
        out = batch.step(ds, sx, 0.05, 1.0)
        for i in range(n):
            o = singles[i].step(ds[i], sx[i], 0.05, 1.0)
            assert out["fx"][i] == o["fx"] and out["mz"][i] == o["mz"], i
    assert len(batch) == n and batch.tire(3).output()["fx"] == singles[3].output()["fx"]
    before = batch.copy().step(h, 0.0)["fx"]
    with pytest.raises(ValueError, match="length 40"):
        batch.step(np.full(3, h), 0.1)
    bad = np.zeros(n)
    bad[7] = np.nan
    with pytest.raises(ValueError, match="tire 7.*sx"):
        batch.step(h, bad)
    with pytest.raises(ValueError, match="ds"):
        batch.step(0.0, 0.1)
    assert np.array_equal(batch.step(h, 0.0)["fx"], before), "refused steps moved no tire"

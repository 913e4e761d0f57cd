"""bristle: the brush tire model (M. Guiggiani, *The Science of Vehicle Dynamics*, ch. 11) on a
discretized contact patch, from Python.

The numbers come from the Rust library behind the ``bristle`` command line (the same calls,
the same engines): steady forces and moments vectorized over NumPy arrays, action surfaces,
the stress field inside the patch, the transient models of sect. 11.8 and the characteristic
numbers. The solving calls release the GIL.

Units and signs (SI everywhere):

* slips: ``sx`` = σx and ``sy`` = σy are theoretical slips (11.26), dimensionless, σx > 0
  braking; ``phi`` = φ is the spin slip (11.27), 1/m;
* forces in N, moments in N·m, lengths in m, stresses in Pa; forces and moments are those the
  road applies to the tire (F_x > 0 driving, F_y opposes σy);
* ``mz_d`` = M_z^D about the patch centre, ``mz`` about the wheel centre projection with the
  offset ``c_r`` (11.75); ``trail`` = −M_z^D/F_y (NaN where |F_y| < 1e-5 F_z).

>>> import bristle
>>> r = bristle.solve(bristle.Tire(), 0.05, -0.05, 0.0)   # data set (11.52)
>>> round(r["fx_n"], 3), round(r["fy_n"], 3)               # Fig. 11.19a
(-0.406, 0.406)
"""

from __future__ import annotations

import copyreg
import os
import tempfile
from typing import Any, Dict, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _bristle
from ._bristle import Tire

__version__: str = _bristle.__version__

__all__ = [
    "Tire",
    "Sine",
    "Table",
    "solve",
    "surface",
    "field",
    "transient",
    "GeneralTire",
    "GeneralTires",
    "characteristics",
    "engine_info",
    "STEADY_COLUMNS",
    "TRANSIENT_COLUMNS",
    "GENERAL_COLUMNS",
]

#: The columns of a steady result: the surface CSV's, in its order.
STEADY_COLUMNS: Tuple[str, ...] = (
    "sx", "sy", "phi", "fx", "fy", "mz_d", "mz", "fz", "fx_n", "fy_n",
    "trail", "adhesion_fraction", "err_est", "err_est_mz",
)
#: The columns of a transient run of the single-point and full-patch models: the transient
#: CSV's, in its order.
TRANSIENT_COLUMNS: Tuple[str, ...] = (
    "s", "sigma_x", "sigma_y", "rho_x", "rho_y", "fx", "fy", "qx", "qy",
)
#: The columns of a general transient run: ``transient --model general``'s CSV, in its order.
GENERAL_COLUMNS: Tuple[str, ...] = (
    "s", "sigma_x", "sigma_y", "phi", "rho_x", "rho_y", "fx", "fy", "mz_d", "mz",
    "adhesion_fraction", "newton_iterations",
)

ArrayLike = Union[float, Sequence[float], np.ndarray]
Axis = Union[str, float, Tuple[float, float, int]]


def _tire_from_params(params: Dict[str, Any]) -> Tire:
    return Tire(**params)


# Tires travel to other processes (Dask workers, multiprocessing) with their exact floats.
copyreg.pickle(Tire, lambda t: (_tire_from_params, (t.params(),)))


def _quiet_driver_probe() -> None:
    """Mesa's Wayland probe prints "XDG_RUNTIME_DIR is invalid or not set" at every adapter
    enumeration where that variable is missing (a headless machine, a batch job): it means
    nothing for compute; give the driver stack a private, empty runtime directory (as the
    command line does)."""
    d = os.environ.get("XDG_RUNTIME_DIR")
    if d and os.path.isabs(d) and os.path.isdir(d):
        return
    os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="bristle-runtime-")


def _options(engine: str, gpu_precision: str, panels: Optional[int], nodes: Optional[int],
             steps: Optional[int], tol: Optional[float], estimate: bool,
             sliding_model: str) -> Dict[str, Any]:
    if engine != "cpu":
        _quiet_driver_probe()
    return {
        "engine": engine, "gpu_precision": gpu_precision, "panels": panels, "nodes": nodes,
        "steps": steps, "tol": tol, "estimate": estimate, "sliding_model": sliding_model,
    }


def _check_tire(tire: Any) -> Tire:
    if not isinstance(tire, Tire):
        raise TypeError(f"tire must be a bristle.Tire, not {type(tire).__name__}")
    return tire


def _at_load(tire: Tire, fz: Any) -> Tire:
    """The tire at one load ``fz`` (N) by its load model; the tire itself for None."""
    if fz is None:
        return tire
    if isinstance(fz, bool) or not isinstance(fz, (int, float, np.floating, np.integer)):
        raise ValueError("`fz` must be one number (a load in N) here")
    return tire.at_load(float(fz))


def _float_array(name: str, v: ArrayLike) -> np.ndarray:
    raw = np.asarray(v)
    # Real numbers only: a complex array would lose its imaginary part, a datetime or bool
    # array pass for numbers, an object array hide anything.
    if raw.dtype.kind in "cMmbO":
        raise TypeError(f"`{name}` must be real numbers (a float or an array of floats), "
                        f"not an array of {raw.dtype}")
    try:
        a = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"`{name}` must be numbers (a float or an array of floats): {e}") from None
    return a


def _int_option(name: str, v, least: int = 1) -> int:
    """An integer keyword: an int (not a float, not a bool) of at least ``least``."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"`{name}` must be an integer, not {type(v).__name__} {v!r}")
    if v < least:
        raise ValueError(f"`{name}` = {v}: allowed an integer >= {least}")
    return int(v)


def engine_info(engine: str = "auto", gpu_precision: str = "f32") -> Dict[str, Optional[str]]:
    """The steady engine ``engine`` opens (``"auto"``: a hardware GPU if there is one, else the
    CPU; ``"gpu"`` takes a software adapter too): ``{"engine", "device", "note"}``."""
    return _bristle.engine_info(_options(engine, gpu_precision, None, None, None, None, True,
                                         "exact"))


def solve(tire: Tire, sx: ArrayLike, sy: ArrayLike, phi: ArrayLike = 0.0, *,
          fz: Optional[ArrayLike] = None, engine: str = "auto", gpu_precision: str = "f32", panels: Optional[int] = None,
          nodes: Optional[int] = None, steps: Optional[int] = None, tol: Optional[float] = None,
          estimate: bool = True, sliding_model: str = "exact") -> Dict[str, Any]:
    """Steady-state forces and moments (sect. 11.3–11.6) at the slip points (σx, σy, φ).

    ``sx``, ``sy`` (dimensionless) and ``phi`` (1/m) are floats or arrays, broadcast together
    as NumPy does; ``fz`` (N, optional) the vertical loads, broadcast with them: each point
    at its load by the tire's load model (a ``[load]`` table in its parameter file; an
    extension beyond the chapter), the tire's own load where omitted. Returns a dict keyed
    by :data:`STEADY_COLUMNS`: ``fx``, ``fy`` (N),
    ``mz_d``, ``mz`` (N·m), ``fz`` (N), ``fx_n``, ``fy_n`` (F/F_z), ``trail`` (m),
    ``adhesion_fraction`` (of the area), ``err_est`` (N) and ``err_est_mz`` (N·m, each point's
    estimate of its discretization error). Arrays of the broadcast shape; floats for scalar
    inputs, with None where the CSV leaves a field empty (``trail`` where |F_y| < 1e-5 F_z,
    the estimates with ``estimate=False``) — NaN in arrays.

    Options (the command line's): ``engine`` "auto" | "cpu" | "gpu"; ``gpu_precision``
    "f32" | "f64"; ``panels``, ``nodes``, ``steps`` (the discretization); ``tol`` (error
    tolerance relative to F_z, 1e-9 to 0.1: each point refined until err_est ≤ tol·F_z/3);
    ``estimate``; ``sliding_model`` "exact" (11.62) | "fictitious-linear" (11.69) |
    "algebraic" (11.70). Bad input raises ValueError naming the field and its range.
    """
    tire = _check_tire(tire)
    named = [("sx", sx), ("sy", sy), ("phi", phi)] + ([("fz", fz)] if fz is not None else [])
    arrs = [_float_array(n, v) for n, v in named]
    try:
        b = np.broadcast_arrays(*arrs)
    except ValueError:
        shapes = ", ".join(str(a.shape) for a in arrs)
        names = ", ".join(n for n, _ in named)
        raise ValueError(f"{names} cannot be broadcast together: shapes {shapes}") from None
    shape = b[0].shape
    flat = [np.ascontiguousarray(a, dtype=np.float64).reshape(-1) for a in b]
    opts = _options(engine, gpu_precision, panels, nodes, steps, tol, estimate, sliding_model)
    cols = _bristle.solve(tire, flat[0], flat[1], flat[2], flat[3] if fz is not None else None,
                          opts)
    if shape == ():
        return {k: (None if np.isnan(v[0]) else float(v[0])) for k, v in cols.items()}
    return {k: v.reshape(shape) for k, v in cols.items()}


def _axes(sx: Optional[Axis], sy: Optional[Axis], phi: Optional[Axis], kappa: Optional[Axis],
          alpha_deg: Optional[Axis], gamma_deg: Optional[Axis],
          fz: Optional[Axis] = None) -> Tuple[Tuple[str, Axis], ...]:
    def one(a: Tuple[str, Optional[Axis]], b: Tuple[str, Optional[Axis]],
            default: Optional[Axis]) -> Tuple[str, Axis]:
        if a[1] is not None and b[1] is not None:
            raise ValueError(f"give `{a[0]}` or `{b[0]}`, not both")
        if a[1] is not None:
            return (a[0], a[1])
        if b[1] is not None:
            return (b[0], b[1])
        if default is None:
            raise ValueError(f"give `{a[0]}` or `{b[0]}` (\"A:B:N\", a number or (A, B, N))")
        return (a[0], default)

    axes = (one(("sx", sx), ("kappa", kappa), None),
            one(("sy", sy), ("alpha_deg", alpha_deg), None),
            one(("phi", phi), ("gamma_deg", gamma_deg), 0.0))
    return axes + ((("fz", fz),) if fz is not None else ())


def _frame(cols: Dict[str, np.ndarray], as_frame: bool) -> Any:
    if not as_frame:
        return cols
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("as_frame=True needs pandas (pip install pandas)") from None
    return pd.DataFrame(cols)


def surface(tire: Tire, sx: Optional[Axis] = None, sy: Optional[Axis] = None,
            phi: Optional[Axis] = None, *, kappa: Optional[Axis] = None,
            alpha_deg: Optional[Axis] = None, gamma_deg: Optional[Axis] = None,
            fz: Optional[Axis] = None, as_frame: bool = False, engine: str = "auto",
            gpu_precision: str = "f32",
            panels: Optional[int] = None, nodes: Optional[int] = None,
            steps: Optional[int] = None, tol: Optional[float] = None, estimate: bool = True,
            sliding_model: str = "exact") -> Any:
    """The tire action surface (sect. 11.5.1): ``bristle surface`` over a grid of slips.

    Each axis is ``"A:B:N"`` (N evenly spaced values from A to B), a number, or a tuple
    ``(A, B, N)``: ``sx`` or ``kappa`` (practical slip κx, σx = κx/(1 − κx)); ``sy`` or
    ``alpha_deg`` (slip angle in degrees, σy = (1 + σx) tan α); ``phi`` (1/m, default 0) or
    ``gamma_deg`` (camber in degrees, φ = −sin γ (1 − ε_r)/r_r). Rows in the command line's
    order — φ outermost, then σx, then σy: row = (k·Nx + i)·Ny + j — and its columns
    (:data:`STEADY_COLUMNS`, then ``kappa``, ``alpha_deg``, ``gamma_deg`` where given), as a
    dict of 1-D arrays, or a pandas DataFrame with ``as_frame=True``. Options as
    :func:`solve`.
    """
    tire = _check_tire(tire)
    axes = _axes(sx, sy, phi, kappa, alpha_deg, gamma_deg, fz)
    opts = _options(engine, gpu_precision, panels, nodes, steps, tol, estimate, sliding_model)
    return _frame(_bristle.surface(tire, axes, None, None, opts), as_frame)


def field(tire: Tire, sx: float, sy: float, phi: float = 0.0, *, nx: int = 25, ny: int = 19,
          panels: Optional[int] = None, nodes: Optional[int] = None,
          steps: Optional[int] = None, tol: Optional[float] = None, estimate: bool = True,
          sliding_model: str = "exact", fz: Optional[float] = None) -> Dict[str, Any]:
    """The stress field inside the patch at one slip point (``bristle field``), on the CPU.

    Samples on ``ny`` rows (cell centres across the width, y ascending) of ``nx`` points (cell
    centres of [−x0(y), x0(y)], x ascending): 2-D arrays of shape (ny, nx) ``x``, ``y`` (m),
    ``state`` ("adhesion" | "sliding"), ``ex``, ``ey`` (bristle deflection, m), ``tx``,
    ``ty`` (tangential stress t = K e (11.71), Pa); ``separation_y``, ``separation_x`` (the
    separation line x_s(y): first adhesion → sliding point of each row, m); ``totals``, the
    patch's forces and moments as :func:`solve` gives them. nx, ny in 1..2000. ``fz``: one
    vertical load (N) by the tire's load model (``Tire.at_load``); default the tire's own.
    """
    tire = _at_load(_check_tire(tire), fz)
    opts = _options("cpu", "f32", panels, nodes, steps, tol, estimate, sliding_model)
    for name, v in (("sx", sx), ("sy", sy), ("phi", phi)):
        if not isinstance(v, (int, float, np.floating, np.integer)):
            raise ValueError(f"`{name}` must be a number (field takes one slip point)")
    d = _bristle.field(tire, float(sx), float(sy), float(phi), _int_option("nx", nx),
                       _int_option("ny", ny), opts)
    rows, cols = d.pop("ny"), d.pop("nx")
    out: Dict[str, Any] = {}
    for k in ("x", "y", "ex", "ey", "tx", "ty"):
        out[k] = d[k].reshape(rows, cols)
    out["state"] = np.where(d["sliding"].reshape(rows, cols) > 0.5, "sliding", "adhesion")
    out["separation_y"] = d["separation_y"]
    out["separation_x"] = d["separation_x"]
    out["totals"] = {k: (None if v is not None and np.isnan(v) else v)
                     for k, v in d["totals"].items()}
    return out


class Sine(NamedTuple):
    """A sine input σ(s) = offset + amplitude · sin(2π s / wavelength) (s, wavelength in m)."""

    amplitude: float
    wavelength: float
    offset: float = 0.0


class Table(NamedTuple):
    """A piecewise linear input through (s, sigma) (s in m, strictly ascending), constant
    beyond the ends."""

    s: Sequence[float]
    sigma: Sequence[float]


Input = Union[float, Sine, Table]


def _input(name: str, v: Optional[Input]) -> Optional[tuple]:
    if v is None:
        return None
    if isinstance(v, Sine):
        return ("sine", float(v.amplitude), float(v.wavelength), float(v.offset))
    if isinstance(v, Table):
        s = np.ascontiguousarray(_float_array(f"{name}.s", v.s)).reshape(-1)
        sig = np.ascontiguousarray(_float_array(f"{name}.sigma", v.sigma)).reshape(-1)
        return ("table", s, sig)
    if isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool):
        return ("step", float(v))
    raise ValueError(f"`{name}` must be a number (a step), bristle.Sine(...) or bristle.Table(...)")


def transient(tire: Tire, model: str = "nonlinear", *, sx: Optional[Input] = None,
              sy: Optional[Input] = None, phi: Optional[Input] = None, distance: float = 0.5,
              cells: int = 200, from_steady: bool = False,
              snapshots: Sequence[float] = (), panels: Optional[int] = None,
              nodes: Optional[int] = None, steps: Optional[int] = None,
              sliding_model: str = "exact", fz: Optional[float] = None,
              max_memory: float = 2e9) -> Dict[str, Any]:
    """One transient model of sect. 11.8 (``bristle transient --model MODEL``), on the CPU.

    ``model``: "linear" (11.132)–(11.134), "semi-nonlinear" (11.149), "nonlinear"
    (11.127)–(11.129), "full-patch" (11.146), (11.153)–(11.154) (needs χ = 0 and an isotropic
    rectangle, the chapter's assumptions), or "general" (the whole patch with spin and
    combined slip, (11.49)–(11.51)). Inputs: ``sx`` or ``sy`` — a number (a step at s = 0),
    :class:`Sine` or :class:`Table` — or both (combined slip; not the full patch, which
    assumes one direction); the general model takes any of ``sx``, ``sy`` and the spin
    ``phi`` (1/m) together. From the undeformed tire (the general model: or the steady
    state at the first input, ``from_steady``) over ``distance`` m, sampled every
    2a/``cells`` m.

    Returns arrays: :data:`TRANSIENT_COLUMNS` — ``s`` (m), ``sigma_x``, ``sigma_y`` (the
    input), ``rho_x``, ``rho_y`` (transient slip (11.33)), ``fx``, ``fy`` (N), ``qx``,
    ``qy`` (carcass deflection W⁻¹F, m). The general model gives :data:`GENERAL_COLUMNS` —
    ``s``, ``sigma_x``, ``sigma_y``, ``phi``, ``rho_x``, ``rho_y``, ``fx``, ``fy``, ``mz_d``,
    ``mz`` (N·m), ``adhesion_fraction``, ``newton_iterations`` — and ``snapshots``: for each
    distance of ``snapshots`` (m), the field at the nearest step as a dict of 1-D arrays
    ``x``, ``y``, ``state``, ``ex``, ``ey``, ``tx``, ``ty`` and its ``s``; and
    ``unbalanced_steps`` (steps whose carcass balance ended above 1e-11·Fz) and
    ``worst_residual`` (the largest balance residual at a step's end, N). ``fz``: one
    vertical load (N) by the tire's load model (``Tire.at_load``); default the tire's own.
    ``max_memory``: what the run may keep (its trace, the snapshots' fields), bytes; a run
    estimated over it raises ``ValueError`` with the estimate before anything runs.
    """
    tire = _at_load(_check_tire(tire), fz)
    opts = _options("cpu", "f32", panels, nodes, steps, None, True, sliding_model)
    try:
        snaps = [float(v) for v in snapshots]
    except (TypeError, ValueError):
        raise ValueError("`snapshots` must be a sequence of distances (m)") from None
    out = _bristle.transient(tire, str(model), _input("sx", sx), _input("sy", sy),
                             _input("phi", phi), float(distance), _int_option("cells", cells),
                             bool(from_steady), snaps, opts, float(max_memory))
    for sn in out.get("snapshots", []):
        sn["state"] = np.where(sn.pop("sliding") > 0.5, "sliding", "adhesion")
    return out


def _real(name: str, v: Any) -> float:
    """A real number argument: an int or float (not a bool, not complex), as float."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"`{name}` must be a real number, not {type(v).__name__} {v!r}")
    return float(v)


class GeneralTire:
    """The general transient of one tire (the whole patch with spin and combined slip,
    (11.49)–(11.51)) advanced step by step, for a vehicle simulator: ``step(ds, sx, sy, phi)``
    rolls ``ds`` metres (V·dt of a time step) with the input held and returns the forces.

    The state lives on the grid s = 0, h, 2h, … with h = 2a/``cells`` (:attr:`cell`): a step
    advances every cell that ends within the distance given so far, each with the held input
    at its midpoint (a cell straddling two steps takes the input of the step its midpoint falls
    in), and carries the rest (``lag`` < h) into the next step; the outputs are those at the
    last whole cell. Stepping ``ds = cell`` with a history's values at the cells' midpoints
    gives the same numbers as :func:`transient` ``(model="general")``.

    ``from_steady``: start from the discrete steady state at the first input (``sx``, ``sy``,
    ``phi`` here), else from the undeformed tire. ``panels``, ``nodes``: the lines across the
    width (8 × 6 by default, as :func:`transient`). The load is the tire's (``fz``: one load
    by its load model). :meth:`copy` saves the state; the copy continues with the same bits; it
    pickles too (its tire and grid and the state's bytes), to a file and into another process.
    """

    def __init__(self, tire: Tire, *, cells: int = 200, from_steady: bool = False,
                 sx: float = 0.0, sy: float = 0.0, phi: float = 0.0,
                 panels: Optional[int] = None, nodes: Optional[int] = None,
                 sliding_model: str = "exact", fz: Optional[float] = None) -> None:
        tire = _at_load(_check_tire(tire), fz)
        opts = _options("cpu", "f32", panels, nodes, None, None, False, sliding_model)
        first = [_real("sx", sx), _real("sy", sy), _real("phi", phi)]
        cells = _int_option("cells", cells)
        self._state = _bristle.GeneralTire(tire, cells, bool(from_steady), first, opts)
        # What the state was built on: its pickle rebuilds the patch from them.
        self._grid = (tire, cells, panels, nodes, sliding_model)

    @property
    def cell(self) -> float:
        """The cell length h = 2a/cells, m."""
        return self._state.cell

    def step(self, ds: float, sx: float = 0.0, sy: float = 0.0, phi: float = 0.0) -> Dict[str, float]:
        """Rolls ``ds`` m (> 0) with (``sx``, ``sy``, ``phi`` in 1/m) held; returns the outputs at
        the last whole cell: ``s`` (m), ``lag`` (m given beyond ``s``), the cell's input
        ``sigma_x``, ``sigma_y``, ``phi``, ``rho_x``, ``rho_y`` (11.33), ``fx``, ``fy`` (N),
        ``mz_d``, ``mz`` (N·m), ``adhesion_fraction``, ``newton_iterations``, ``residual`` (N).
        Raises ValueError (the field named) for ds ≤ 0 or a slip that is not finite or out of
        range; the state is then unchanged."""
        return self._state.step(_real("ds", ds), _real("sx", sx), _real("sy", sy),
                                _real("phi", phi))

    def output(self) -> Dict[str, float]:
        """The outputs at the current grid point (as :meth:`step` returns them)."""
        return self._state.output()

    def field(self) -> Dict[str, np.ndarray]:
        """The bristle field now: ``x``, ``y`` (m), ``state`` ("adhesion"/"sliding"), ``ex``,
        ``ey`` (m), ``tx``, ``ty`` (Pa) at every node."""
        f = self._state.field()
        f["state"] = np.where(f.pop("sliding") > 0.5, "sliding", "adhesion")
        return f

    def copy(self) -> "GeneralTire":
        """An independent copy of the state: it continues with the same bits."""
        c = GeneralTire.__new__(GeneralTire)
        c._state, c._grid = self._state.copy(), self._grid
        return c

    def __reduce__(self):
        # Pickled as its tire and grid and the state's bytes: saved to a file and loaded in
        # another process, it continues with the same bits.
        return (_restore_general_tire, (*self._grid, bytes(self._state.state_bytes())))

    __copy__ = copy

    def __deepcopy__(self, memo: Any) -> "GeneralTire":
        return self.copy()


def _restore_general_tire(tire: Tire, cells: int, panels: Optional[int], nodes: Optional[int],
                          sliding_model: str, state: bytes) -> GeneralTire:
    g = GeneralTire.__new__(GeneralTire)
    opts = _options("cpu", "f32", panels, nodes, None, None, False, sliding_model)
    g._state = _bristle.GeneralTire.restore(tire, cells, opts, state)
    g._grid = (tire, cells, panels, nodes, sliding_model)
    return g


class GeneralTires:
    """``n`` tires' general transients stepped together on the CPU threads (one tire's
    parameters, each its own inputs and steps): :class:`GeneralTire` for many at once, e.g. a
    fleet of vehicles or the four wheels of several cars. ``step(ds, sx, sy, phi)`` takes
    arrays of length ``n`` (or scalars, broadcast) and returns a dict of arrays; tire i gives
    the same bits as a :class:`GeneralTire` stepped alone with its inputs. A bad input of one
    tire raises ValueError naming it, and no tire moves.

    ``engine="gpu"`` steps them on the GPU instead (``gpu_precision`` "f64", the CPU's steps
    to the rounding of the sums, or "f32"), the states kept on the device: :meth:`tire` and
    :meth:`copy` need the CPU engine.
    """

    def __init__(self, tire: Tire, n: int, *, cells: int = 200, from_steady: bool = False,
                 sx: ArrayLike = 0.0, sy: ArrayLike = 0.0, phi: ArrayLike = 0.0,
                 panels: Optional[int] = None, nodes: Optional[int] = None,
                 sliding_model: str = "exact", fz: Optional[float] = None,
                 engine: str = "cpu", gpu_precision: str = "f64") -> None:
        tire = _at_load(_check_tire(tire), fz)
        self._n = _int_option("n", n)
        opts = _options("cpu", "f32", panels, nodes, None, None, False, sliding_model)
        first = [self._column(k, v) for k, v in (("sx", sx), ("sy", sy), ("phi", phi))]
        cells = _int_option("cells", cells)
        if engine == "cpu":
            self._state = _bristle.GeneralTires(tire, cells, bool(from_steady), *first, opts)
        elif engine == "gpu":
            self._state = _bristle.GpuGeneralTires(tire, cells, bool(from_steady), *first, opts,
                                                   gpu_precision)
        else:
            raise ValueError(f"`engine` must be \"cpu\" or \"gpu\", not {engine!r}")
        self.engine = engine
        self._grid = (tire, cells, panels, nodes, sliding_model)

    def _column(self, name: str, v: ArrayLike) -> np.ndarray:
        a = _float_array(name, v)
        try:
            return np.ascontiguousarray(np.broadcast_to(a, (self._n,)), dtype=np.float64)
        except ValueError:
            raise ValueError(f"`{name}` must be a number or an array of length {self._n}, not "
                             f"shape {a.shape}") from None

    def __len__(self) -> int:
        return self._n

    def step(self, ds: ArrayLike, sx: ArrayLike = 0.0, sy: ArrayLike = 0.0,
             phi: ArrayLike = 0.0) -> Dict[str, np.ndarray]:
        """Steps tire i by ``ds[i]`` m with (``sx[i]``, ``sy[i]``, ``phi[i]``) held; the outputs
        of :meth:`GeneralTire.step` as arrays."""
        cols = [self._column(k, v) for k, v in (("ds", ds), ("sx", sx), ("sy", sy),
                                                 ("phi", phi))]
        return self._state.step(*cols)

    def _cpu_only(self, what: str) -> None:
        if self.engine != "cpu":
            raise ValueError(f"{what} needs engine=\"cpu\": the GPU batch keeps its states on "
                             "the device")

    def tire(self, i: int) -> GeneralTire:
        """Tire ``i`` alone (a copy of its state)."""
        self._cpu_only("tire(i)")
        g = GeneralTire.__new__(GeneralTire)
        g._state = self._state.tire(_int_option("i", i, least=0))
        g._grid = self._grid
        return g

    def copy(self) -> "GeneralTires":
        """An independent copy of every state."""
        self._cpu_only("copy()")
        c = GeneralTires.__new__(GeneralTires)
        c._n, c._state, c._grid, c.engine = self._n, self._state.copy(), self._grid, self.engine
        return c

    __copy__ = copy

    def __deepcopy__(self, memo: Any) -> "GeneralTires":
        return self.copy()


def characteristics(tire: Tire, *, panels: Optional[int] = None, nodes: Optional[int] = None,
                    steps: Optional[int] = None, sliding_model: str = "exact") -> Dict[str, Any]:
    """The characteristic numbers (sect. 11.5.1; ``bristle characterize``), on the CPU
    (16 panels unless ``panels`` is given, as the command line).

    ``c_sigma``, ``c_sigma_y`` (slip stiffnesses (11.77), N), ``c_phi`` (spin stiffness, N·m),
    ``c_gamma`` (camber stiffness (11.80), N/rad), ``c_m_sigma`` (N·m), ``c_m_phi`` (N·m²)
    (11.82), ``sigma_s`` (11.105), ``sigma_p`` (peak slip, None without a peak), ``mu_p``,
    ``ft_max`` (N), ``ft_sigma_s`` (N), ``ft_asymptote`` (μ1 F_z, N), ``relaxation_length_x``,
    ``relaxation_length_y`` (11.133, m); ``magic_formula`` {b, c, d, e} of (2.90) (the
    four-condition fit, or None with ``magic_formula_note`` saying why) and
    ``magic_formula_lsq`` (the least-squares fit of F_t(σx), or None).
    """
    tire = _check_tire(tire)
    # As the command line: no error estimates (the differences need none).
    opts = _options("cpu", "f32", panels, nodes, steps, None, False, sliding_model)
    return _bristle.characteristics(tire, opts)

"""Type stubs of the native module bristle._bristle (python/src/lib.rs). The public API is
the package's (bristle/__init__.py); these take the options dict it builds."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class Tire:
    """A brush-model tire (sect. 11.2), validated. Keywords are the parameter file's keys
    (docs/parameters.md), SI units: shape ("rectangle" | "ellipse" | "superellipse"), a, b
    (half-length and half-width, m), n (superellipse exponent), p0 (peak pressure, Pa) or fz
    (vertical load, N), mu0, chi (μ0 = (1 + χ) μ1 (11.19)), k (N/m³) or kx and ky, wx, wy
    (carcass stiffness, N/m), rr (rolling radius, m), eps_r, c_r (m); the load model's na, nb,
    p_mu, cz (N/m) (a ``[load]`` table, beyond the chapter: ``fz=`` of solve and surface). ``params`` is a
    parameter file whose keys the keywords override. Raises ValueError naming the key and its
    allowed range; OSError for a file that cannot be read."""

    def __init__(
        self,
        params: Optional[Union[str, PathLike[str]]] = None,
        *,
        shape: str = ...,
        a: float = ...,
        b: float = ...,
        n: float = ...,
        p0: float = ...,
        fz: float = ...,
        mu0: float = ...,
        chi: float = ...,
        k: float = ...,
        kx: float = ...,
        ky: float = ...,
        wx: float = ...,
        wy: float = ...,
        rr: float = ...,
        eps_r: float = ...,
        c_r: float = ...,
        na: float = ...,
        nb: float = ...,
        p_mu: float = ...,
        cz: float = ...,
    ) -> None: ...
    def params(self) -> Dict[str, Union[str, float]]:
        """The parameters as keywords (p0, kx, ky; exact floats): Tire(**t.params()) == t."""
    def to_toml(self) -> str:
        """The tire as a parameter file."""
    @property
    def fz(self) -> float:
        """Vertical load F_z = (2/3) p0 · area, N (11.4)."""
    def at_load(self, fz: float) -> "Tire":
        """The tire at vertical load ``fz`` (N) by its load model (a ``[load]`` table)."""
    @property
    def mu1(self) -> float:
        """Kinetic friction coefficient μ1 = μ0 / (1 + χ) (11.19)."""
    def __eq__(self, other: object) -> bool: ...

Columns = Dict[str, npt.NDArray[np.float64]]
Axes = Tuple[Tuple[str, Any], ...]  # (x, y, z) or (x, y, z, ("fz", loads))

def engine_info(options: Dict[str, Any]) -> Dict[str, Optional[str]]: ...
def solve(
    tire: Tire,
    sx: npt.NDArray[np.float64],
    sy: npt.NDArray[np.float64],
    phi: npt.NDArray[np.float64],
    fz: Optional[npt.NDArray[np.float64]],
    options: Dict[str, Any],
) -> Columns: ...
def surface(
    tire: Tire, axes: Axes, start: Optional[int], end: Optional[int], options: Dict[str, Any]
) -> Columns: ...
def surface_len(axes: Axes) -> int: ...
def surface_header(axes: Axes) -> List[str]: ...
def surface_parquet(
    tire: Tire,
    axes: Axes,
    start: Optional[int],
    end: Optional[int],
    path: Union[str, PathLike[str]],
    options: Dict[str, Any],
) -> int: ...
def field(
    tire: Tire, sx: float, sy: float, phi: float, nx: int, ny: int, options: Dict[str, Any]
) -> Dict[str, Any]: ...
def transient(
    tire: Tire,
    model: str,
    sx: Optional[tuple],
    sy: Optional[tuple],
    phi: Optional[tuple],
    distance: float,
    cells: int,
    from_steady: bool,
    snapshots: List[float],
    options: Dict[str, Any],
    max_memory: float,
) -> Dict[str, Any]: ...

class GeneralTire:
    def __init__(
        self, tire: Tire, cells: int, from_steady: bool, first: List[float],
        options: Dict[str, Any],
    ) -> None: ...
    def step(self, ds: float, sx: float, sy: float, phi: float) -> Dict[str, float]: ...
    def output(self) -> Dict[str, float]: ...
    def copy(self) -> "GeneralTire": ...
    def state_bytes(self) -> bytes: ...
    @staticmethod
    def restore(
        tire: Tire, cells: int, options: Dict[str, Any], bytes: bytes
    ) -> "GeneralTire": ...
    @property
    def cell(self) -> float: ...
    def field(self) -> Dict[str, npt.NDArray[np.float64]]: ...

class GeneralTires:
    def __init__(
        self, tire: Tire, cells: int, from_steady: bool, sx: npt.NDArray[np.float64],
        sy: npt.NDArray[np.float64], phi: npt.NDArray[np.float64], options: Dict[str, Any],
    ) -> None: ...
    def step(
        self, ds: npt.NDArray[np.float64], sx: npt.NDArray[np.float64],
        sy: npt.NDArray[np.float64], phi: npt.NDArray[np.float64],
    ) -> Dict[str, npt.NDArray[np.float64]]: ...
    def __len__(self) -> int: ...
    def copy(self) -> "GeneralTires": ...
    def tire(self, i: int) -> GeneralTire: ...

class GpuGeneralTires:
    def __init__(
        self, tire: Tire, cells: int, from_steady: bool, sx: npt.NDArray[np.float64],
        sy: npt.NDArray[np.float64], phi: npt.NDArray[np.float64], options: Dict[str, Any],
        precision: str,
    ) -> None: ...
    def step(
        self, ds: npt.NDArray[np.float64], sx: npt.NDArray[np.float64],
        sy: npt.NDArray[np.float64], phi: npt.NDArray[np.float64],
    ) -> Dict[str, npt.NDArray[np.float64]]: ...
    def __len__(self) -> int: ...
    @property
    def device(self) -> str: ...

def characteristics(tire: Tire, options: Dict[str, Any]) -> Dict[str, Any]: ...

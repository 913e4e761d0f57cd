"""Action surfaces split into tasks on a ``dask.distributed`` cluster.

Dask is the engine: bristle only partitions the grid's row order into contiguous slices
(the shards of ``bristle surface --shard``) and solves each slice in a task. The result is the
single-process :func:`bristle.surface`, value for value (the CPU engine is deterministic: each
point is solved on its own).

>>> from dask.distributed import Client, LocalCluster            # doctest: +SKIP
>>> client = Client(LocalCluster(n_workers=2))                   # doctest: +SKIP
>>> s = bristle.dask.surface(client, bristle.Tire(), sx="-0.3:0.3:301", sy="-0.3:0.3:301",
...                          engine="cpu")                       # doctest: +SKIP
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional

import numpy as np

from . import _axes, _bristle, _check_tire, _frame, _options, Axis, Tire

__all__ = ["surface", "partitions"]


def partitions(rows: int, chunk: int) -> List[tuple]:
    """The contiguous slices (start, end) of ``rows`` rows, ``chunk`` rows each (the last
    shorter)."""
    if not isinstance(chunk, int) or chunk < 1:
        raise ValueError(f"chunk = {chunk!r}: allowed an integer >= 1 (rows per task)")
    return [(s, min(s + chunk, rows)) for s in range(0, rows, chunk)]


def _part(tire: Tire, axes: tuple, start: int, end: int, opts: Dict[str, Any]) -> Dict[str, np.ndarray]:
    return _bristle.surface(tire, axes, start, end, opts)


def _part_parquet(tire: Tire, axes: tuple, start: int, end: int, path: str,
                  opts: Dict[str, Any]) -> str:
    _bristle.surface_parquet(tire, axes, start, end, path, opts)
    return path


def surface(client: Any, tire: Tire, sx: Optional[Axis] = None, sy: Optional[Axis] = None,
            phi: Optional[Axis] = None, *, kappa: Optional[Axis] = None,
            alpha_deg: Optional[Axis] = None, gamma_deg: Optional[Axis] = None,
            fz: Optional[Axis] = None, chunk: int = 65536, parquet: Optional[str] = None, as_frame: bool = False,
            engine: str = "cpu", gpu_precision: str = "f32", panels: Optional[int] = None,
            nodes: Optional[int] = None, steps: Optional[int] = None,
            tol: Optional[float] = None, estimate: bool = True,
            sliding_model: str = "exact") -> Any:
    """:func:`bristle.surface` on the cluster of ``client`` (a ``dask.distributed.Client``),
    ``chunk`` rows per task.

    Gathers the columns in row order (a dict of 1-D arrays, or a pandas DataFrame with
    ``as_frame=True``); or, with ``parquet=DIR``, each task writes its rows to
    ``DIR/part-NNNNN.parquet`` (bristle's Parquet writer: the surface CSV's typed columns, the
    grid and row range in the key-value metadata under ``bristle``; written atomically) and
    the list of paths is returned — a dataset that ``pyarrow.dataset`` or
    ``dask.dataframe.read_parquet`` reads in row order. ``DIR`` is shared by the workers
    (a local or network file system). Each worker opens its own engine (``engine``, default
    "cpu": a worker's GPU, if any, with "auto" or "gpu"). Axes and options as
    :func:`bristle.surface`.
    """
    tire = _check_tire(tire)
    axes = _axes(sx, sy, phi, kappa, alpha_deg, gamma_deg, fz)
    opts = _options(engine, gpu_precision, panels, nodes, steps, tol, estimate, sliding_model)
    # Checked here, once, with the library's messages (before any task is sent).
    rows = _bristle.surface_len(axes)
    _bristle.engine_info({**opts, "engine": "cpu"})
    parts = partitions(rows, chunk)
    n = len(parts)
    starts = [p[0] for p in parts]
    ends = [p[1] for p in parts]
    if parquet is not None:
        os.makedirs(parquet, exist_ok=True)
        paths = [os.path.join(parquet, f"part-{i:05d}.parquet") for i in range(n)]
        futures = client.map(_part_parquet, [tire] * n, [axes] * n, starts, ends, paths,
                             [opts] * n, pure=False)
        return client.gather(futures)
    futures = client.map(_part, [tire] * n, [axes] * n, starts, ends, [opts] * n, pure=False)
    pieces = client.gather(futures)
    names = _bristle.surface_header(axes)
    cols = {k: np.concatenate([p[k] for p in pieces]) if pieces else np.empty(0)
            for k in names}
    return _frame(cols, as_frame)

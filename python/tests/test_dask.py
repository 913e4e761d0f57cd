"""bristle.dask on a LocalCluster of 2 worker processes: the same surface as one process,
value for value; per-partition Parquet read back equal."""

import numpy as np
import pytest

import bristle
import bristle.dask

distributed = pytest.importorskip("dask.distributed")
pq = pytest.importorskip("pyarrow.parquet")

GRID = dict(sx="-0.3:0.3:37", sy="-0.25:0.2:23", phi="-2:2:3")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def equal(a, b):
    assert list(a) == list(b)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


def test_dask_surface_equals_one_process(client):
    tire = bristle.Tire(shape="ellipse", mu0=0.9)
    want = bristle.surface(tire, **GRID, engine="cpu")
    # Several chunk sizes: one task, uneven tasks, more tasks than workers.
    for chunk in (37 * 23 * 3, 500, 97):
        got = bristle.dask.surface(client, tire, **GRID, chunk=chunk)
        equal(got, want)
    # The workers ran in other processes.
    pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert len(pids) == 2 and __import__("os").getpid() not in pids


def test_dask_surface_in_the_users_variables(client):
    tire = bristle.Tire()
    kw = dict(kappa="-0.2:0.3:11", alpha_deg="-6:6:7", gamma_deg=2.0, estimate=False)
    equal(bristle.dask.surface(client, tire, **kw, chunk=20),
          bristle.surface(tire, **kw, engine="cpu"))


def test_dask_parquet_partitions(client, tmp_path):
    tire = bristle.Tire()
    want = bristle.surface(tire, **GRID, engine="cpu")
    out = tmp_path / "surface.d"
    paths = bristle.dask.surface(client, tire, **GRID, chunk=700, parquet=str(out))
    assert len(paths) == -(-37 * 23 * 3 // 700)
    tables = [pq.read_table(p) for p in paths]
    got = {k: np.concatenate([t.column(k).to_numpy(zero_copy_only=False) for t in tables])
           for k in tables[0].column_names}
    # Nulls (an empty trail) come back as NaN.
    got = {k: np.where(np.equal(v, None), np.nan, v).astype(float) for k, v in got.items()}
    equal(got, want)
    meta = pq.read_metadata(paths[1]).metadata
    assert b"bristle" in meta and b'"first_row":700' in meta[b"bristle"]
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "no temporary files left"


def test_dask_bad_input_raises_before_any_task(client):
    with pytest.raises(ValueError, match="chunk"):
        bristle.dask.surface(client, bristle.Tire(), sx="0:0.1:3", sy=0.0, chunk=0)
    with pytest.raises(ValueError, match="sx"):
        bristle.dask.surface(client, bristle.Tire(), sx="0:0.1:0", sy=0.0)
    with pytest.raises(ValueError, match="panels"):
        bristle.dask.surface(client, bristle.Tire(), sx="0:0.1:3", sy=0.0, panels=0)

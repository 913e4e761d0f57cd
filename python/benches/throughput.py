"""NumPy throughput against the command line's engine (issue: "a NumPy call over 10^5 points
shows the same throughput as the CLI's engine, within 20 %").

    python3 python/benches/throughput.py [BRISTLE_BIN]

Times, on the CPU engine at the default discretization, over the same 317 x 316 grid
(100 172 points, sigma in [-0.3, 0.3]^2, phi = 0 and phi = 1 1/m): `bristle.solve` on
meshgrid arrays, `bristle.surface`, and `bristle surface` (the command line, Parquet output,
its solve time from the file's metadata and its wall clock). Best of 3 each.
"""

import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import pyarrow.parquet as pq

import bristle

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXE = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "bristle")
NX, NY = 317, 316


def best(f, n=3):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def main():
    tire = bristle.Tire()
    sx = np.linspace(-0.3, 0.3, NX)
    sy = np.linspace(-0.3, 0.3, NY)
    points = NX * NY
    print(f"{points} points, CPU engine ({bristle.engine_info('cpu')['device']})")
    for phi in (0.0, 1.0):
        t_solve = best(lambda: bristle.solve(tire, sx[:, None], sy[None, :], phi, engine="cpu"))
        t_surf = best(lambda: bristle.surface(tire, sx=f"-0.3:0.3:{NX}", sy=f"-0.3:0.3:{NY}",
                                              phi=phi, engine="cpu"))
        with tempfile.TemporaryDirectory() as d:
            out = pathlib.Path(d) / "s.parquet"
            walls, runs = [], []
            for _ in range(3):
                if out.exists():
                    out.unlink()
                t0 = time.perf_counter()
                subprocess.run([EXE, "surface", "--engine", "cpu", "--sx", f"-0.3:0.3:{NX}",
                                "--sy", f"-0.3:0.3:{NY}", "--phi", str(phi), "--out", str(out)],
                               check=True, capture_output=True)
                walls.append(time.perf_counter() - t0)
                meta = json.loads(pq.read_metadata(out).metadata[b"bristle"])
                runs.append(meta["run_time_s"])
            t_cli, t_wall = min(runs), min(walls)
        print(f"phi = {phi}: solve {points / t_solve / 1e3:7.1f} k points/s ({t_solve:.3f} s), "
              f"surface {points / t_surf / 1e3:7.1f} k/s ({t_surf:.3f} s), "
              f"CLI run {points / t_cli / 1e3:7.1f} k/s ({t_cli:.3f} s; wall {t_wall:.3f} s); "
              f"solve / CLI run = {t_cli / t_solve:.3f}")


if __name__ == "__main__":
    main()

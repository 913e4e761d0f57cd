"""A quarter car braking with a simple ABS, its tire the general transient stepped in time.

The vehicle (a quarter of it: mass m = Fz/g) rolls at V; its wheel (inertia J, radius R)
turns at ω. Each millisecond the ABS sets the brake torque from the wheel slip
κ = (V − ωR)/V — it raises the torque until κ passes 0.15, then releases it until κ falls
below 0.05 — and the tire (``bristle.GeneralTire``) rolls its distance ωR·dt with the
theoretical slip σx = (V − ωR)/(ωR) (11.23) held, returning the longitudinal force F_x
(bristle's sign: F_x < 0 brakes). Then

    m V' = F_x,        J ω' = −R F_x − T_b.

Run it: ``python examples/python/abs_quarter_car.py [OUT_DIR]`` writes ``abs_quarter_car.csv``
and ``abs_quarter_car.svg`` (wheel slip, F_x/F_z and the adhesion fraction against time).
"""

import csv
import pathlib
import sys
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import bristle

G = 9.81


# How the tire rolls one step: roll(t, dt, V, ω, ωR, σx) -> {"fx": N, "adhesion_fraction":
# …, any other outputs to record}.
Roll = Callable[[float, float, float, float, float, float], Dict[str, float]]


def general_tire(cells: int = 50) -> Roll:
    """The tire as ``bristle.GeneralTire``: it rolls ωR·dt with σx held."""
    state = bristle.GeneralTire(bristle.Tire(), cells=cells)

    def roll(t, dt, v, omega, vr, sigma_x):
        o = state.step(vr * dt, sx=min(sigma_x, 10.0))
        return {"fx": o["fx"], "adhesion_fraction": o["adhesion_fraction"]}

    return roll


def simulate(duration: float = 1.0, dt: float = 1e-3, v0: float = 20.0, cells: int = 50,
             radius: float = 0.3, inertia: float = 1.0,
             tire: Optional[Roll] = None) -> Dict[str, List[float]]:
    """The braking run: time series of t (s), V (m/s), ω (rad/s), κ, σx, T_b (N·m), F_x (N),
    F_x/F_z, the adhesion fraction and whatever else ``tire`` returns (default:
    ``general_tire(cells)``)."""
    fz = bristle.Tire().fz
    mass = fz / G
    roll = tire if tire is not None else general_tire(cells)
    v, omega, torque = v0, v0 / radius, 0.0
    applying = True
    out: Dict[str, List[float]] = {k: [] for k in
                                   ("t", "v", "omega", "kappa", "sigma_x", "torque", "fx_n")}
    t = 0.0
    while t < duration - 1e-12 and v > 1.0:
        vr = max(omega * radius, 1e-3)
        kappa = (v - vr) / v
        sigma_x = (v - vr) / vr
        # The ABS: raise the brake torque up to the slip threshold, release it below the
        # lower one.
        if applying and kappa > 0.15:
            applying = False
        elif not applying and kappa < 0.05:
            applying = True
        torque = max(0.0, torque + (3000.0 if applying else -6000.0) * dt)
        o = roll(t, dt, v, omega, vr, sigma_x)
        fx = o["fx"]
        v += fx / mass * dt
        omega = max(omega + (-radius * fx - torque) / inertia * dt, 0.0)
        t += dt
        for k, x in (("t", t), ("v", v), ("omega", omega), ("kappa", kappa),
                     ("sigma_x", sigma_x), ("torque", torque), ("fx_n", fx / fz), *o.items()):
            out.setdefault(k, []).append(x)
    return out


PANELS = [("kappa", "wheel slip κ", 0.0, 0.3), ("fx_n", "Fx / Fz", -1.0, 0.0),
          ("adhesion_fraction", "adhesion fraction", 0.0, 1.0)]


def svg(run: Dict[str, List[float]],
        panels: Sequence[Tuple[str, str, float, float]] = PANELS) -> str:
    """Panels against time (key, label, low, high): by default wheel slip κ, F_x/F_z, the
    adhesion fraction."""
    w, h, left, top, gap = 640, 150, 70, 20, 40
    t = run["t"]
    t1 = t[-1] if t else 1.0
    height = top + len(panels) * (h + gap) + 10
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w + left + 20}" '
             f'height="{height}" font-family="DejaVu Sans, sans-serif" font-size="12">',
             '<rect width="100%" height="100%" fill="white"/>']
    for i, (key, label, lo, hi) in enumerate(panels):
        y0 = top + i * (h + gap)
        parts.append(f'<rect x="{left}" y="{y0}" width="{w}" height="{h}" fill="none" '
                     'stroke="#888"/>')
        parts.append(f'<text x="{left + 6}" y="{y0 + 15}">{label}</text>')
        for v in (lo, hi):
            y = y0 + h - (v - lo) / (hi - lo) * h
            parts.append(f'<text x="{left - 6}" y="{y + 4}" text-anchor="end">{v:g}</text>')
        pts = " ".join(
            f"{left + tk / t1 * w:.1f},{y0 + h - (min(max(v, lo), hi) - lo) / (hi - lo) * h:.1f}"
            for tk, v in zip(t, run[key]))
        parts.append(f'<polyline points="{pts}" fill="none" stroke="#1f5fa8" '
                     'stroke-width="1.4"/>')
    y = top + len(panels) * (h + gap) - gap + 28
    parts.append(f'<text x="{left + w / 2}" y="{y}" text-anchor="middle">time (s), 0 to '
                 f'{t1:.2f}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def write(run: Dict[str, List[float]], out_dir: pathlib.Path, name: str,
          panels: Sequence[Tuple[str, str, float, float]] = PANELS) -> None:
    """The run as ``OUT_DIR/NAME.csv`` (a column a series) and ``NAME.svg``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = list(run)
    with open(out_dir / f"{name}.csv", "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(keys)
        wr.writerows(zip(*(run[k] for k in keys)))
    (out_dir / f"{name}.svg").write_text(svg(run, panels))


def main(out_dir: pathlib.Path, duration: float = 1.0) -> Dict[str, List[float]]:
    run = simulate(duration)
    write(run, out_dir, "abs_quarter_car")
    return run


if __name__ == "__main__":
    r = main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "."))
    print(f"{len(r['t'])} steps: V {r['v'][0]:.1f} -> {r['v'][-1]:.1f} m/s, "
          f"mean Fx/Fz {sum(r['fx_n']) / len(r['fx_n']):.3f}")

"""Actuation time and residual of every peer family on the thesis move.

Run: python benchmarks/peers_families.py [--a-max 30,45,60,75]

6 rad, v_max = 6 rad/s, modes 3.63 / 16.72 rad/s with damping 0.028 / 0.065
(the shapers and the LP are told the damping).  Residuals are in % of the
worst bang-bang residual over the same frequencies (flexshape.families.sensitivity):
``band`` is the maximum over +-10 % of the mode, ``+-30%`` over 0.7..1.3.
This is the profile-level view only; simulated move times on the robot are
the job of ``flexshape compare``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from flexshape.families.sensitivity import sensitivity_curve
from flexshape.families.table import get_profile

MODES, ZETAS = (3.63, 16.72), (0.028, 0.065)
FAMILIES = ["bang-bang", "s-curve", "zv", "zvd", "zvdd", "ei", "2hump-ei", "time-optimal"]


def row(name: str, a_max: float) -> str:
    options = {} if name in ("bang-bang", "s-curve") else {"zeta": ZETAS}
    t0 = time.perf_counter()
    p = get_profile(name, 6.0, a_max, v_max=6.0, modes_rad_s=MODES, **options)
    build = time.perf_counter() - t0
    cells = []
    for w, z in zip(MODES, ZETAS, strict=True):
        c = sensitivity_curve(p, w, np.linspace(0.7, 1.3, 61), zeta=z, a_max=a_max)
        band = (c.ratios > 0.9 - 1e-9) & (c.ratios < 1.1 + 1e-9)
        cells += [100 * c.normalized[band].max(), 100 * c.peak_normalized]
    return (
        f"| {a_max:4.0f} | {name:12s} | {p.duration:6.3f} | {p.peak_acceleration:5.1f} | "
        + " | ".join(f"{x:6.1f}" for x in cells)
        + f" | {build:6.3f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a-max", default="30,45,60,75")
    args = parser.parse_args()
    print("| a_max | family | actuation s | peak a | mode 1 band % | mode 1 +-30% % | mode 2 band % | mode 2 +-30% % | build s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for a in (float(x) for x in args.a_max.split(",")):
        for name in FAMILIES:
            print(row(name, a))


if __name__ == "__main__":
    main()

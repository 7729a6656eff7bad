"""Nominal against worst-case total move time of every design on the arm, and the path-robust LP.

For each a_max and each thesis basis: the basis over a rho grid shaped for
the modes at the start (the thesis's design), at both ends, and over bands
spanning each mode's range along the move; the time-optimal LP constrained
at the modes of every compare variation along its path, no louder than
``scale`` times the thesis method's optimum at every plant (scales 0.5 to
1.5), or at the nominal plant with the worst variation no louder than the
optimum's worst (nominal scales 0.5 to 1); and the
other families once.  Each profile runs on every variation
(``ArmPlant().variations()``).  Writes src/flexshape/data/fidelity/pareto.csv,
src/flexshape/data/fidelity/robust_goal.csv and docs/figures/fidelity_pareto.png.

    PYTHONPATH=src python benchmarks/fidelity_robust.py [--a-max 45]
"""

from __future__ import annotations

import argparse
import csv
import shutil
import time
from pathlib import Path

import numpy as np

from flexshape import thesis
from flexshape.families.table import get_profile
from flexshape.plants.arm.plant import ArmPlant
from flexshape.plants.path import PathDesign, path_design_modes, with_end_modes
from flexshape.study.robust import Scored, nominal_and_worst, pareto_front, robust_lp_profile, variation_modes

ROOT = Path(__file__).resolve().parents[1]
RHO = {"ramped-sinusoid": np.round(np.arange(0.05, 1.51, 0.05), 3), "versine": np.round(np.arange(0.5, 10.01, 0.5), 2)}
V_MAX = {"ramped-sinusoid": None, "versine": thesis.VERSINE_V_MAX}
SCALES = (0.5, 0.75, 1.0, 1.5)
NOMINAL_SCALES = (0.5, 0.6, 0.75, 0.9, 1.0)
OTHERS = ("zv", "zvd", "ei", "s-curve", "time-optimal")


def _write(path: Path, rows: list[dict]) -> None:
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{x:.6g}" if isinstance(x, float) else x) for k, x in r.items()})
    tmp.replace(path)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--a-max", default="30,45,60,75")
    ap.add_argument("--figure-only", action="store_true", help="redraw the figure from the stored CSVs")
    args = ap.parse_args()
    if args.figure_only:
        out = ROOT / "src" / "flexshape" / "data" / "fidelity"
        _figure(_read(out / "pareto.csv"), _read(out / "robust_goal.csv"), ROOT / "docs" / "figures" / "fidelity_pareto.png")
        shutil.copyfile(ROOT / "docs" / "figures" / "fidelity_pareto.png", out / "pareto.png")  # the report embeds it
        return
    arm = ArmPlant()
    variations = arm.variations()
    start = arm.modes()
    modes, zetas = [float(w) for w in start.frequencies_rad_s], [float(z) for z in start.damping_ratios]
    all_modes, all_zetas = variation_modes(variations, 3)
    rows, goal = [], []
    t0 = time.time()
    for a in [float(x) for x in args.a_max.split(",")]:
        for name in OTHERS:
            opts = {"zeta": zetas} if name in ("zv", "zvd", "ei", "time-optimal") else {}
            prof = get_profile(name, arm.distance, a, modes_rad_s=modes, **opts)
            s = nominal_and_worst([prof], [name], [np.nan], variations)[0]
            rows.append({"a_max": a, "family": name, "design": "start", **s.to_dict()})
        for basis, rhos in RHO.items():
            vm = V_MAX[basis]
            scored = {}
            for design in PathDesign:
                dm, band = path_design_modes(arm, design, thesis.BAND[basis])
                opts = {"segment_tuning": "per-segment"} if basis == "versine" and design is PathDesign.START else {}
                opts = with_end_modes(arm, opts)
                profs, keep = [], []
                for r in rhos:
                    try:
                        profs.append(get_profile(basis, arm.distance, a, v_max=vm, modes_rad_s=dm, rho=float(r), band=band, **opts))
                        keep.append(float(r))
                    except Exception as exc:  # an unsolvable rho is left out of the front
                        print(f"  {basis} {design.value} rho={r}: {exc}")
                scored[design] = nominal_and_worst(profs, [basis] * len(profs), keep, variations)
                for s in scored[design]:
                    rows.append({"a_max": a, "family": basis, "design": design.value, **s.to_dict()})
            base = scored[PathDesign.START]
            best = min(range(len(base)), key=lambda i: base[i].nominal_total)
            ref = base[best]
            dm, _ = path_design_modes(arm, PathDesign.START, thesis.BAND[basis])
            opts = with_end_modes(arm, {"segment_tuning": "per-segment"}) if basis == "versine" else {}
            ref_prof = get_profile(basis, arm.distance, a, v_max=vm, modes_rad_s=dm, rho=ref.parameter, **opts)
            lp = []
            for scale in SCALES:
                prof = robust_lp_profile(ref_prof, a, all_modes, all_zetas, v_max=vm, scale=scale)
                s = nominal_and_worst([prof], ["time-optimal-path-robust"], [scale], variations)[0]
                lp.append(s)
                rows.append({"a_max": a, "family": f"time-optimal-path-robust ({basis})", "design": "every plant no louder", **s.to_dict()})
            # The nominal plant's path modes at `scale` times the reference; the variations pooled: the worst
            # variation no louder than the reference's worst (the worst case is one plant, not every plant).
            n_nom = len(all_modes) // len(variations)
            pooled = [-1] * n_nom + [i % 2 for i in range(len(all_modes) - n_nom)]
            for scale in NOMINAL_SCALES:
                scales = [scale] * n_nom + [1.0] * (len(all_modes) - n_nom)
                prof = robust_lp_profile(ref_prof, a, all_modes, all_zetas, v_max=vm, scale=scales, pooled=pooled)
                s = nominal_and_worst([prof], ["time-optimal-path-robust"], [scale], variations)[0]
                lp.append(s)
                rows.append({"a_max": a, "family": f"time-optimal-path-robust ({basis})", "design": "worst plant no louder", **s.to_dict()})
            ok = [s for s in lp if s.worst_total <= ref.worst_total]
            fastest = min(ok, key=lambda s: s.nominal_total) if ok else None
            goal.append(
                {
                    "a_max": a,
                    "basis": basis,
                    "thesis_rho": ref.parameter,
                    "thesis_nominal": ref.nominal_total,
                    "thesis_worst": ref.worst_total,
                    "lp_scale": fastest.parameter if fastest else float("nan"),
                    "lp_nominal": fastest.nominal_total if fastest else float("nan"),
                    "lp_worst": fastest.worst_total if fastest else float("nan"),
                    "speedup": (1 - fastest.nominal_total / ref.nominal_total) if fastest else float("nan"),
                    "holds": bool(fastest and fastest.nominal_total <= 0.9 * ref.nominal_total),
                    "front_points": len(pareto_front(base)),
                }
            )
            print(goal[-1], f"{time.time() - t0:.0f} s", flush=True)
        out = ROOT / "src" / "flexshape" / "data" / "fidelity"
        out.mkdir(parents=True, exist_ok=True)
        _write(out / "pareto.csv", rows)
        _write(out / "robust_goal.csv", goal)
    _figure(rows, goal, ROOT / "docs" / "figures" / "fidelity_pareto.png")
    shutil.copyfile(ROOT / "docs" / "figures" / "fidelity_pareto.png", out / "pareto.png")  # the report embeds it


def _read(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return [{k: (float(x) if k in _NUMERIC else x) for k, x in r.items()} for r in csv.DictReader(fh)]


_NUMERIC = {"a_max", "parameter", "nominal_total", "worst_total", "actuation_time", "thesis_nominal", "thesis_worst"}


def _figure(rows: list[dict], goal: list[dict], path: Path) -> None:
    import matplotlib  # lazy: only the figure needs it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a_values = sorted({r["a_max"] for r in rows})
    fig, axes = plt.subplots(1, len(a_values), figsize=(4.2 * len(a_values), 5.2), squeeze=False)
    for ax, a in zip(axes[0], a_values, strict=True):
        here = [r for r in rows if r["a_max"] == a]
        cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for k, label in enumerate(sorted({(r["family"], r["design"]) for r in here})):
            pts = [r for r in here if (r["family"], r["design"]) == label]
            front = pareto_front([_scored(r) for r in pts])  # each family's front only
            x = np.array([s.nominal_total for s in front])
            y = np.array([s.worst_total for s in front])
            if x.size:
                marker = "o" if x.size > 1 else "s"
                ax.plot(
                    x,
                    y,
                    marker=marker,
                    ms=3,
                    lw=0.9,
                    color=cycle[k % len(cycle)],
                    ls=("-" if k < len(cycle) else "--") if x.size > 1 else "none",
                    label=f"{label[0]} [{label[1]}]",
                )
        for g in (g for g in goal if g["a_max"] == a):
            ax.plot(g["thesis_nominal"], g["thesis_worst"], "k*", ms=12)
        ax.set_xlim(1.6, 3.6)
        ax.set_ylim(2.5, 6.0)
        ax.set_title(f"a_max = {a:g} rad/s²")
        ax.set_xlabel("nominal total move time (s)")
        ax.set_ylabel("worst total over the variations (s)")
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=4, frameon=False)
    fig.tight_layout(rect=(0, 0.2, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def _scored(r: dict) -> Scored:
    return Scored(r["family"], r["parameter"], r["nominal_total"], r["worst_total"], r["worst_variation"], r["actuation_time"])


if __name__ == "__main__":
    main()

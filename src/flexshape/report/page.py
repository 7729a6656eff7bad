"""The study report: thesis Chapter 4 in simulation, as one self-contained HTML file.

:func:`build_report` runs (or reuses) the default sweep on the robot, simulates
the bang-bang benchmark and every optimum, draws the thesis's figures from the
stored results, and writes ``report.html`` (figures embedded as PNG, one file
to mail to a colleague) with its tables as CSV beside it.

The discussion is computed, not written in advance: each trend the thesis
reports is checked against the simulation (:func:`trend_checks`) and stated
as holding or not, with the numbers.
"""

from __future__ import annotations

import csv
import html
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from flexshape import plots
from flexshape.validate import InputError

__all__ = ["ReportResult", "ReportContext", "TrendCheck", "trend_checks", "build_report", "comparison_section", "DEFAULT_OUT"]

DEFAULT_OUT = Path("out") / "report"
THESIS_BANG_BANG = {"actuation_time": 2.0, "settling_time": 3.2985, "total_move_time": 5.2985}  # Sec. 4.2


@dataclass(frozen=True)
class TrendCheck:
    """One of the thesis's findings, tested on our results."""

    name: str
    holds: bool
    detail: str


@dataclass(frozen=True)
class ReportContext:
    """What an extra report section may use."""

    out: Path
    store: Path
    robot: object
    optima: list
    tables: dict  # name -> CSV path; sections add theirs


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote."""

    html: Path
    tables: dict
    optima: list
    checks: list
    points_done: int
    points_total: int
    swept: bool  # True when this call computed sweep points
    elapsed_s: float = 0.0
    sections: list = field(default_factory=list)


def trend_checks(optima: Sequence, bang_bang_total: float) -> list[TrendCheck]:
    """The thesis's three findings of Sec. 4.3-4.4, per basis.

    * an interior optimal ρ for each a_max (not at the edge of the ρ grid);
    * total move time falling as a_max grows (Sec. 5.2);
    * every optimum far below the bang-bang benchmark (here: under half of it).
    """
    checks = []
    for basis in dict.fromkeys(o.basis for o in optima):
        rows = sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max)
        edge = [o.a_max for o in rows if o.at_edge]
        checks.append(
            TrendCheck(
                f"{basis}: interior optimal ρ at every a_max",
                not edge,
                "all optima are interior" if not edge else f"optimum at the edge of the ρ grid for a_max = {', '.join(f'{a:g}' for a in edge)}",
            )
        )
        totals = [o.total_move_time for o in rows]
        rises = [i for i in range(len(rows) - 1) if totals[i + 1] > totals[i]]
        detail = f"{totals[0]:.4f} s at {rows[0].a_max:g} to {totals[-1]:.4f} s at {rows[-1].a_max:g} rad/s²"
        if rises:
            detail += "; it rises from " + ", ".join(
                f"{rows[i].a_max:g} to {rows[i + 1].a_max:g} (actuation {rows[i + 1].actuation_time - rows[i].actuation_time:+.4f} s, "
                f"settling {rows[i + 1].settling_time - rows[i].settling_time:+.4f} s)"
                for i in rises
            )
        checks.append(TrendCheck(f"{basis}: total move time falls as a_max grows", not rises, detail))
        worst = max(totals)
        checks.append(
            TrendCheck(
                f"{basis}: every optimum far below the bang-bang benchmark",
                worst < 0.5 * bang_bang_total,
                f"worst optimum {worst:.4f} s vs bang-bang {bang_bang_total:.4f} s ({worst / bang_bang_total:.0%})",
            )
        )
    return checks


# ----------------------------------------------------------------------------- study


def _sweep(store: Path, robot_path, workers, progress: bool):
    """Reuse ``store``, finish it if it is an interrupted default study, or run that study into it.

    A store made for another robot is an error: its results would not
    describe the robot the report is about.
    """
    from flexshape.study.sweep.store import read_info
    from flexshape.study.sweep.runner import build_spec, run_sweep

    spec = build_spec(robot_path=robot_path)
    if store.exists():
        info = read_info(store)
        if info.robot_hash != spec.robot_hash:
            raise InputError(f"the store {store} was made for another robot than {robot_path or 'the built-in robot'}; use another --store")
        if info.spec_hash != spec.identity_hash() or info.points_done >= spec.size:
            return False, info
        run_sweep(spec, store, resume=True, workers=workers, progress=progress)
        return True, read_info(store)
    run_sweep(spec, store, workers=workers, progress=progress)
    return True, read_info(store)


def _bang_bang(robot):
    from flexshape.plants.arm.metrics import simulate_move
    from flexshape.families.elementary import bang_bang

    return simulate_move(bang_bang(robot.motor_move, 6.0), robot)


def _optimum_moves(optima, robot, modes):
    from flexshape.families.table import get_profile
    from flexshape.plants.arm.metrics import simulate_move

    moves = []
    for o in optima:
        kw = {"v_max": 6.0} if o.basis == "versine" else {}
        prof = get_profile(o.basis, robot.motor_move, o.a_max, modes_rad_s=modes, rho=o.rho, **kw)
        moves.append((o, simulate_move(prof, robot)))
    return moves


def _spec_size(spec: dict, default: int) -> int:
    """Number of grid points of a stored spec (its canonical JSON form)."""
    try:
        return sum(len(b["rho"]) for b in spec["bases"]) * len(spec["a_max"])
    except (KeyError, TypeError):
        return default


# ----------------------------------------------------------------------------- html


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.7em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}.ok{color:#176117;font-weight:600}.no{color:#a11;font-weight:600}
img{max-width:100%;height:auto;margin:.4em 0}figure{margin:1em 0}figcaption{font-size:.85em;color:#555}
details{margin:.6em 0}summary{cursor:pointer;font-weight:600}.note{background:#fafae8;border-left:4px solid #cc4;padding:.5em 1em}
"""


def _table(header: Sequence[str], rows: Sequence[Sequence], left: int = 0) -> str:
    def cell(tag, x, i):
        cls = ' class="l"' if i < left else ""
        return f"<{tag}{cls}>{html.escape(_fmt(x))}</{tag}>"

    head = "".join(cell("th", h, i) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", x, i) for i, x in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _fmt(x) -> str:
    if isinstance(x, float):
        if math.isinf(x):
            return "not settled"
        if math.isnan(x):
            return "–"
        return f"{x:.4g}" if abs(x) < 1e-3 or abs(x) >= 1e4 else f"{x:.4f}".rstrip("0").rstrip(".")
    return str(x)


def _figure(fig, caption: str) -> str:
    data = plots.figure_png_base64(fig)
    return f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}"><figcaption>{html.escape(caption)}</figcaption></figure>'


def _write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence]) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


# ----------------------------------------------------------------------------- sections


def _method_section() -> str:
    return """<h2>Method</h2>
<p>Each point of the study is a shaped reference for both motors (6 rad each, i.e. 1.2 rad per link), built from
20 harmonics of the ramped sinusoid (one segment, Sec. 2.3) or of the versine (accelerate / coast / decelerate
at v_max = 6 rad/s, Sec. 2.4). The coefficients minimise the least-squares distance to bang-bang plus ρ times the
spectral energy at 11 points in a ±10 % (ramped sinusoid) or ±5 % (versine) band around each closed-loop mode;
the time penalty Γ is the smallest fixed point of Eq. 2.17/2.18 (corrected) or 2.27/2.28, so the profile reaches
exactly a_max. The reference drives the full Lagrangian model of the arm (Eq. 3.1-3.13) through a computed-torque
controller at 2 kHz with zero-order hold (Eq. 3.29-3.31). The metric is the endpoint acceleration |OB''| (Sec. 4.1):
the settling time is the time after the profile ends until |OB''| stays below 0.3 m/s²; total move time is
actuation plus settling. For each a_max the optimal ρ is the one with the least total move time.</p>"""


def _robot_section(robot, mode_result, start_modes) -> str:
    from flexshape.plants.arm.modes import robot_modes

    fig = plots.plot_modes(robot_modes(robot, np.linspace(-np.pi / 2, np.pi / 2, 61)))
    params = [("link lengths R1, R2 (m)", f"{robot.R1:g}, {robot.R2:g}"), ("gear ratio r", f"{robot.r:g}"),
              ("stiffness k5, k6 (N m/rad)", f"{robot.k5:g}, {robot.k6:g}"), ("p1, p2, p3 (kg m²)", f"{robot.p1:g}, {robot.p2:g}, {robot.p3:g}"),
              ("gains Kp (1/s²), Kv (1/s)", f"{robot.gains.kp}, {robot.gains.kv}"), ("controller rate (Hz)", f"{robot.gains.rate_hz:g}"),
              ("torque limits (N m)", f"{robot.torque_limit_1:g}, {robot.torque_limit_2:g}")]
    modes = _table(["mode", "ω (Im λ, rad/s)", "|λ| (rad/s)", "ζ"],
                   [[k + 1, float(mode_result.modes_rad_s[0, k]), float(mode_result.magnitudes_rad_s[0, k]), float(mode_result.damping_ratios[0, k])] for k in range(2)])
    return (
        "<h2>The robot and its modes</h2><p>Table 3.1 parameters; the choices the thesis leaves open (link lengths, gains, start "
        "configuration, friction smoothing) are documented in <code>docs/robot.md</code> and the robot TOML.</p>"
        + _table(["parameter", "value"], params, left=2)
        + f"<p>Linearised closed-loop modes at the start configuration θ = (0, 0) (Eq. 3.35-3.41); the shaped profiles use "
        f"{', '.join(f'{w:.4f}' for w in start_modes)} rad/s.</p>"
        + modes
        + _figure(fig, "Configuration-dependent natural frequencies vs θ2 (Fig. 3.4)")
    )


def _bang_bang_section(bb, modes) -> str:
    m = bb.metrics
    rows = [["simulation", m.actuation_time, m.settling_time, m.total_move_time, m.peak_residual_acceleration],
            ["thesis experiment (Sec. 4.2)", THESIS_BANG_BANG["actuation_time"], THESIS_BANG_BANG["settling_time"], THESIS_BANG_BANG["total_move_time"], float("nan")]]
    sim = bb.simulation
    return (
        "<h2>The bang-bang benchmark</h2><p>a_max = 6 rad/s² for 2 s at both motors (Fig. 4.3).</p>"
        + _table(["", "actuation (s)", "settling (s)", "total (s)", "peak residual (m/s²)"], rows, left=1)
        + _figure(plots.plot_response(sim, modes_rad_s=modes, title="bang-bang, a_max = 6 rad/s²"), "Response to the bang-bang profile (Fig. 4.5)")
        + _figure(plots.plot_settling(sim.t, sim.endpoint_acceleration, m.actuation_time, m.settling_time, bb.threshold), "Actuation and settling time on |OB''| (Fig. 4.2)")
    )


def _optimal_table(optima, basis: str):
    from flexshape.thesis import thesis_optima

    thesis = {t.a_max: t for t in thesis_optima(basis)}
    header = ["a_max", "ρ", "actuation (s)", "settling (s)", "total (s)", "thesis ρ", "thesis actuation", "thesis settling", "thesis total"]
    rows = []
    for o in sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max):
        t = thesis.get(o.a_max)
        tr = [t.rho, t.actuation_time, t.settling_time, t.total_move_time] if t else [float("nan")] * 4
        rows.append([o.a_max, o.rho, o.actuation_time, o.settling_time, o.total_move_time, *tr])
    return header, rows


def _basis_section(basis: str, results, optima, bb_total: float, moves, modes) -> tuple[str, tuple]:
    from flexshape.thesis import thesis_optima

    title = {"ramped-sinusoid": "Ramped sinusoid (Sec. 4.3)", "versine": "Versine (Sec. 4.4)"}[basis]
    header, rows = _optimal_table(optima, basis)
    a_vals = sorted({o.a_max for o in optima if o.basis == basis})
    picks = [a for a in (30.0, 50.0, 75.0) if a in a_vals] or a_vals[:3]
    parts = [f"<h2>{title}</h2>", "<h3>Optimal ρ for each a_max, beside the thesis's experiments</h3>", _table(header, rows)]
    parts.append(_figure(plots.plot_optima(optima, thesis_optima(basis), basis, bb_total), "Settling, actuation and total move time at the optima vs a_max (Figs. 4.13 / 4.37)"))
    for fld, cap in (("average_magnitude", "Average spectral magnitude at the 22 frequency points vs ρ (Figs. 4.8-4.9 / 4.26-4.28)"),
                     ("actuation_time", "Actuation time vs ρ (Figs. 4.10 / 4.29-4.31)"),
                     ("total_move_time", "Total move time vs ρ (Figs. 4.11-4.12 / 4.35-4.36)")):
        parts.append(_figure(plots.plot_sweep(results, basis, fld), cap))
    for a in picks:
        parts.append(_figure(plots.plot_residual_and_settling(results, basis, a), f"Peak residual and settling time vs ρ at a_max = {a:g} (Figs. 4.32-4.34)"))
    figs = "".join(
        _figure(plots.plot_response(mv.simulation, modes_rad_s=modes, title=f"{basis}, a_max = {o.a_max:g}, ρ = {o.rho:g}"),
                f"Response at the optimum a_max = {o.a_max:g} rad/s², ρ = {o.rho:g}")
        for o, mv in moves if o.basis == basis
    )
    parts.append(f"<details><summary>Ten-panel responses at each optimum (Figs. {'4.14-4.23' if basis == 'ramped-sinusoid' else '4.38-4.47'})</summary>{figs}</details>")
    return "".join(parts), (header, rows)


def branch_jumps(results, basis: str, rel: float = 0.1) -> list[tuple[float, float, float, float]]:
    """Where the actuation time jumps by more than ``rel`` between neighbouring rho.

    Returns ``(a_max, rho, actuation_before, actuation_at)`` per a_max with a
    jump: the smallest fixed point of Gamma moving to another branch.
    """
    out = []
    rows = results[(results["basis"] == basis) & (results["status"] == "ok")]
    for a in np.unique(rows["a_max"]):
        sel = rows[rows["a_max"] == a]
        sel = sel[np.argsort(sel["rho"])]
        act = sel["actuation_time"]
        step = np.abs(np.diff(act)) / act[:-1]
        if step.size and np.nanmax(step) > rel:
            k = int(np.nanargmax(step))
            out.append((float(a), float(sel["rho"][k + 1]), float(act[k]), float(act[k + 1])))
    return out


def _jump_note(results, optima) -> str:
    notes = []
    for basis in dict.fromkeys(o.basis for o in optima):
        jumps = branch_jumps(results, basis)
        if not jumps:
            continue
        mine = [o for o in optima if o.basis == basis]
        at_jump = sum(1 for o in mine if any(a == o.a_max and abs(r - o.rho) < 1e-9 for a, r, _, _ in jumps))
        if not at_jump:
            continue
        a, r, t0, t1 = jumps[len(jumps) // 2]
        notes.append(
            f"<li>{html.escape(basis)}: Γ = g(Γ) has several fixed points and the smallest one jumps to a longer branch as ρ grows "
            f"(at {len(jumps)} of the a_max; e.g. a_max = {a:g}: actuation {t0:.3f} s just below ρ = {r:g}, {t1:.3f} s from it on). "
            f"{at_jump} of the {len(mine)} optima sit at the first ρ after the jump: below it the profiles are shorter but do not "
            "settle in the simulated window. The thesis's experimental versine actuation times (1.87-1.98 s) lie on the long branch too.</li>"
        )
    return "".join(notes)


def _discussion(checks, optima, bb, results=None) -> str:
    items = "".join(f'<li><span class="{"ok" if c.holds else "no"}">{"holds" if c.holds else "does not hold"}</span>: {html.escape(c.name)} — {html.escape(c.detail)}</li>' for c in checks)
    from flexshape.thesis import thesis_optima

    diffs = []
    for basis in dict.fromkeys(o.basis for o in optima):
        ours = {o.a_max: o for o in optima if o.basis == basis}
        th = {t.a_max: t for t in thesis_optima(basis)}
        common = sorted(set(ours) & set(th))
        if common:
            tot = np.mean([ours[a].total_move_time / th[a].total_move_time - 1 for a in common])
            rho = np.median([ours[a].rho / th[a].rho for a in common])
            diffs.append(f"{basis}: our optimal total move times are on average {tot:+.1%} from the thesis's measured ones, "
                         f"and our optimal ρ is a median {rho:.2f}× the thesis's.")
    bbm = bb.metrics
    jumps_html = "" if results is None else _jump_note(results, optima)
    return f"""<h2>Discussion: simulation against the thesis's experiments</h2>
<p>The thesis's findings, checked on the simulation:</p><ul>{items}</ul>
<p>{'<br>'.join(html.escape(d) for d in diffs)}</p>
<div class="note"><p><b>Where the simulation and the experiments differ, and why.</b></p><ul>
<li>The bang-bang benchmark settles in {_fmt(bbm.settling_time)} s here against 3.2985 s on the arm. The model has only the
identified viscous damping (ζ ≈ 0.03 on the slow mode) and a smoothed Coulomb friction without stiction; the real arm
also loses energy to stiction, chain backlash and unmodelled structural damping, so its residual vibration dies out
sooner.</li>
<li>Shaped profiles leave very little residual vibration in the model, so many optima settle in 0 s and the optimum is
the smallest ρ whose residual stays under the threshold. On the arm, sensor noise and unmodelled dynamics keep the
measured |OB''| near the 0.3 m/s² threshold (the thesis notes settling is "very sensitive to the acceleration signals
around the threshold"), which pushes the experimental optima to larger ρ and adds 0.02-0.13 s of settling.</li>
<li>Where the total move time of an optimum rises with a_max, the detail above shows why: the actuation time
still falls, but the settling time grows faster. The thesis saw the same for the versine on the arm ("the settling
time increases a bit", Sec. 4.4.3).</li>
{jumps_html}
<li>The actuation time for a given (a_max, ρ) matches the thesis within 2.5 % (tests/test_shaping.py), so the
differences come from the plant and the metric, not from the profiles.</li>
<li>The link lengths R1, R2 and the controller gains are not given in the thesis; R1 and R2 scale |OB''| and so the
threshold crossing (docs/robot.md).</li></ul>
<p>These differences are reported, not tuned away: no parameter of the model was fitted to Tables 4.1 and 4.2.</p></div>"""


def comparison_section(ctx: ReportContext, a_max_values: Sequence[float] = (30.0, 45.0, 60.0, 75.0)) -> str:
    """Every family on the same robot and move, with the verdict against the thesis's method (issue 5)."""
    from flexshape.study.compare import compare_families
    from flexshape.plants.arm.modes import default_modes_rad_s
    from flexshape.families.sensitivity import sensitivity_curves

    comp = compare_families(ctx.robot, a_max_values, store=ctx.store)
    header = ["family", "a_max", "ρ", "actuation (s)", "settling (s)", "total (s)", "worst-case total (s)", "worst case", "peak residual (m/s²)"]
    rows = [[r.family, r.a_max, r.rho if r.rho is not None else "", r.actuation_time, r.settling_time, r.total_move_time,
             r.worst_case_total_move_time, r.worst_case_variation, r.peak_residual_acceleration] for r in comp.results]
    ctx.tables["compare"] = _write_csv(ctx.out / "compare.csv", header, rows)
    verdicts = comp.verdicts()
    vrows = [[d["a_max"], d["thesis_family"], d["thesis_total_move_time"], d["thesis_worst_case_total_move_time"], d["best_family"],
              d["best_total_move_time"], f"{d['gain']:+.1%}", d["fastest_family"], d["fastest_total_move_time"], d["fastest_worst_case_total_move_time"],
              d["matched_limit_actuation_s"] if d["matched_limit_actuation_s"] is not None else float("nan")] for d in verdicts]
    met = [d for d in verdicts if d["meets_10_percent"]]
    a_mid = a_max_values[len(a_max_values) // 2]
    modes = default_modes_rad_s(ctx.robot)
    curves = [
        replace(c, label=fam)  # the family, not the profile's kind (a trapezoid without v_max is a bang-bang)
        for (fam, a), prof in comp.profiles.items()
        if a == a_mid
        for c in sensitivity_curves(prof, modes, a_max=a_mid)
    ]
    text = (
        "<h2>Against the alternatives</h2><p>Every family on the same robot and the same 6 rad move at the same a_max, with "
        "no velocity limit except for the versine, whose design needs one (v_max = 6 rad/s, as in the thesis). The worst case is the largest total move time over the plant "
        f"variations {', '.join(html.escape(v) for v in comp.variations)}, each simulated with the nominal design. "
        "<code>time-optimal-matched</code> is the robust time-optimal LP profile constrained to be exactly as robust, in "
        "±15 % bands around both modes, as the thesis's best profile at that a_max; its LP lower bound is the shortest "
        "actuation any profile that robust can have (in the linear two-mode model).</p>"
        + _table(header, rows, left=1)
        + _figure(plots.plot_comparison(comp), "Total move time per family; markers: worst case over the plant variations")
        + "<h3>Verdict against the thesis's method (the better basis at its optimal ρ)</h3>"
        + _table(["a_max", "thesis best", "total", "worst case", "best as robust", "total", "gain", "fastest", "total", "its worst case", "LP limit (s)"], vrows, left=0)
        + f"<p>The 10 % target (no worse worst case) is met at {len(met)} of {len(verdicts)} accelerations"
        + (" (" + ", ".join(f"{d['a_max']:g}" for d in met) + " rad/s²)" if met else "")
        + ". Where it is not, the fastest family is shown with its worst case: on this plant the endpoint residual of every "
        "fast profile sits close to the 0.3 m/s² threshold, and with ζ ≈ 0.03 a small rise in the residual under a plant "
        "change costs seconds of settling, so speed and worst-case robustness trade off sharply.</p>"
        + (_figure(plots.plot_sensitivity(curves, band=0.15), f"Residual vibration vs frequency error (±30 %) of every family at a_max = {a_mid:g} rad/s², % of the bang-bang's worst (sensitivity curves)") if curves else "")
    )
    return text


# ----------------------------------------------------------------------------- entry point


def build_report(
    store: str | Path = Path("out") / "sweep.sqlite",
    out_dir: str | Path = DEFAULT_OUT,
    *,
    robot_path: Optional[str | Path] = None,
    workers: Optional[int] = None,
    progress: bool = False,
    extra_sections: Sequence[Callable[[Path], str]] = (),
) -> ReportResult:
    """Run or reuse the default study and write ``out_dir/report.html`` plus CSV tables.

    Parameters
    ----------
    store : path
        SQLite sweep store.  An existing store is reused as it is (any grid);
        a missing one is filled with the default thesis study first.
    out_dir : path
        Where ``report.html`` and the CSV tables go.
    robot_path : path, optional
        Robot TOML (default: the built-in robot).
    workers : int, optional
        Sweep worker processes (default: all cores).
    progress : bool
        Show the sweep's progress bar.
    extra_sections : sequence of callables
        Each gets a :class:`ReportContext` and returns an HTML fragment
        appended before the discussion (the family comparison uses this).
    """
    from flexshape.plants.arm.modes import default_modes_rad_s, robot_modes
    from flexshape.study.sweep.optima import find_optima, load_results
    from flexshape.plants.arm.model import load_robot
    from flexshape.study.sweep.store import read_results

    t0 = time.perf_counter()
    store, out = Path(store), Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = load_robot(robot_path)
    swept, info = _sweep(store, robot_path, workers, progress)
    results = load_results(store)
    optima = find_optima(read_results(store))
    if not optima:
        raise InputError(f"the store {store} holds no usable (settled) point to report on")
    modes = [float(w) for w in default_modes_rad_s(robot)]
    bb = _bang_bang(robot)
    moves = _optimum_moves(optima, robot, modes)
    checks = trend_checks(optima, bb.metrics.total_move_time)

    sections = [_method_section(), _robot_section(robot, robot_modes(robot, 0.0), modes), _bang_bang_section(bb, modes)]
    tables = {}
    for basis in dict.fromkeys(o.basis for o in optima):
        text, (header, rows) = _basis_section(basis, results, optima, bb.metrics.total_move_time, moves, modes)
        sections.append(text)
        tables[f"optimal_{basis}"] = _write_csv(out / f"optimal_{basis}.csv", header, rows)
    ctx = ReportContext(out, store, robot, optima, tables)
    sections.extend(fn(ctx) for fn in extra_sections)
    sections.append(_discussion(checks, optima, bb, results))
    bbm = bb.metrics
    tables["bang_bang"] = _write_csv(out / "bang_bang.csv", ["source", "actuation_time_s", "settling_time_s", "total_move_time_s", "peak_residual_m_s2"],
                                     [["simulation", bbm.actuation_time, bbm.settling_time, bbm.total_move_time, bbm.peak_residual_acceleration],
                                      ["thesis", 2.0, 3.2985, 5.2985, ""]])
    fields = [n for n in results.dtype.names]
    tables["sweep_points"] = _write_csv(out / "sweep_points.csv", fields, [[r[n].item() if hasattr(r[n], "item") else r[n] for n in fields] for r in results])

    done, total = info.points_done, _spec_size(info.spec, len(results))
    header = (f"<h1>flexshape report: command shaping on the two-link flexible-joint robot</h1>"
              f"<p>Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} from the sweep store <code>{html.escape(str(store))}</code> "
              f"({done} of {total} grid points stored). Tables: "
              + ", ".join(f'<a href="{p.name}">{p.name}</a>' for p in tables.values()) + ".</p>")
    page = f"<!doctype html><html><head><meta charset='utf-8'><title>flexshape report</title><style>{_CSS}</style></head><body>{header}{''.join(sections)}</body></html>"
    html_path = out / "report.html"
    html_path.write_text(page, encoding="utf-8")
    return ReportResult(html_path, tables, optima, checks, done, total, swept, time.perf_counter() - t0)

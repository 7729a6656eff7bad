"""The thesis's findings of Secs. 4.3-4.4, tested on a sweep's results.

:func:`trend_checks` states each trend the thesis reports as holding or not,
with the numbers; :func:`branch_jumps` finds where the smallest fixed point
of the time penalty Γ jumps to a longer branch as ρ grows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["BranchJump", "TrendCheck", "branch_jumps", "trend_checks"]


@dataclass(frozen=True)
class TrendCheck:
    """One of the thesis's findings, tested on our results."""

    name: str
    holds: bool
    detail: str

    def to_dict(self) -> dict:
        """The check as ``{"name", "holds", "detail"}``."""
        return {"name": self.name, "holds": self.holds, "detail": self.detail}


@dataclass(frozen=True)
class BranchJump:
    """At ``a_max``, the actuation time jumps from ``before`` (s) to ``at`` (s) at ``rho``."""

    a_max: float
    rho: float
    before: float
    at: float


def trend_checks(optima: Sequence, bang_bang_total: float) -> list[TrendCheck]:
    """The thesis's three findings of Sec. 4.3-4.4, per basis.

    * an interior optimal ρ for each a_max (not at the edge of the ρ grid);
    * total move time falling as a_max grows (Sec. 5.2);
    * every optimum far below the bang-bang benchmark (here: under half of it).

    Parameters
    ----------
    optima : sequence of Optimum
        From :func:`flexshape.study.sweep.optima.find_optima`.
    bang_bang_total : float
        Total move time of the bang-bang benchmark, s.

    Returns
    -------
    list of TrendCheck
        Three per basis, in the order above.

    Examples
    --------
    >>> from flexshape.study.sweep.optima import Optimum
    >>> optima = [Optimum("versine", a, 2.0, t - 0.01, 0.01, t, False, 9) for a, t in [(30, 2.05), (35, 2.04)]]
    >>> [c.holds for c in trend_checks(optima, 5.2985)]
    [True, True, True]
    """
    checks = []
    for basis in dict.fromkeys(o.basis for o in optima):
        rows = sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max)
        edge = [o.a_max for o in rows if o.at_edge]
        checks.append(
            TrendCheck(
                f"{basis}: interior optimal ρ at every a_max",
                not edge,
                "all optima are interior"
                if not edge
                else f"optimum at the edge of the ρ grid for a_max = {', '.join(f'{a:g}' for a in edge)}",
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


def branch_jumps(results, basis: str, rel: float = 0.1) -> list[BranchJump]:
    """Where the actuation time jumps by more than ``rel`` between neighbouring ρ.

    Parameters
    ----------
    results : structured ndarray
        From :func:`flexshape.study.sweep.optima.load_results`.
    basis : str
    rel : float
        Relative step of the actuation time that counts as a jump.

    Returns
    -------
    list of BranchJump
        At most one per a_max (its largest step): the smallest fixed point of
        Γ moving to another branch.

    Notes
    -----
    Γ is the smallest fixed point of Eq. 2.17/2.18 (or 2.27/2.28); when that
    equation has several, the smallest can jump as ρ grows.

    Examples
    --------
    >>> import numpy as np
    >>> dt = [("basis", "U20"), ("status", "U8"), ("a_max", float), ("rho", float), ("actuation_time", float)]
    >>> r = np.array([("versine", "ok", 45.0, 1.0, 1.5), ("versine", "ok", 45.0, 2.0, 1.9)], dtype=dt)
    >>> branch_jumps(r, "versine")
    [BranchJump(a_max=45.0, rho=2.0, before=1.5, at=1.9)]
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
            out.append(BranchJump(float(a), float(sel["rho"][k + 1]), float(act[k]), float(act[k + 1])))
    return out

"""The study report: :func:`run_study` computes a :class:`Study`, :func:`render_report` writes it as HTML and CSV."""

from flexshape.report.checks import BranchJump, TrendCheck, branch_jumps, trend_checks
from flexshape.report.page import DEFAULT_OUT, build_report
from flexshape.report.render import ReportResult, render_report
from flexshape.report.study import Study, run_study

__all__ = [
    "DEFAULT_OUT",
    "BranchJump",
    "ReportResult",
    "Study",
    "TrendCheck",
    "branch_jumps",
    "build_report",
    "render_report",
    "run_study",
    "trend_checks",
]

"""STAND-IN of the package's one verdict (to be replaced by the verdict branch).

Only the interface the report codes against: :class:`Verdict`, :func:`judge`,
:func:`worst_by_rule` and :func:`worst_by_seat`. The verdict branch owns the
real module; this file exists so the report branch runs and tests on its own.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATUSES = ("pass", "FAIL", "stalled", "failed")


def _relative_margin(f) -> float:
    scale = abs(f.limit) if np.isfinite(f.limit) and f.limit != 0 else 1.0
    return f.margin / scale


def _checked(findings):
    return [f for f in findings if f.passed is not None and np.isfinite(f.margin)]


@dataclass(frozen=True)
class Verdict:
    """The one verdict over a set of assessments.

    Attributes
    ----------
    passed : bool
    status : str
        "pass", "FAIL" (a rule fails), "stalled" (the ride stopped),
        "failed" (a run failed).
    worst : Finding or None
        The checked finding with the least margin relative to its limit.
    n_failed : int
        Failing findings over all assessments.
    reasons : tuple of str
    """
    passed: bool
    status: str
    worst: object
    n_failed: int
    reasons: tuple

    def line(self) -> str:
        w = self.worst
        text = f"verdict {self.status}"
        if self.n_failed:
            text += f" ({self.n_failed} failing)"
        if w is not None:
            text += (f"; worst {w.rule} at {w.seat}: {w.value:.3g} against {w.limit:.3g} "
                     f"{w.unit}, t = {w.time:.3f} s, s = {w.station:.1f} m"
                     f"{', ' + w.element if w.element else ''}")
        if self.reasons and self.status in ("stalled", "failed"):
            text += "; " + "; ".join(self.reasons)
        return text


def judge(assessments: dict, *, stall: str | None = None, failures: tuple = ()) -> Verdict:
    """The verdict of labelled assessments, a stall and run failures."""
    findings = [f for a in assessments.values() if a is not None for f in a.findings]
    failing = [f for f in findings if f.passed is False]
    checked = _checked(findings)
    worst = min(checked, key=_relative_margin) if checked else None
    reasons = []
    if stall:
        reasons.append(f"stalled: {stall}")
    reasons += [f"failed: {x}" for x in failures]
    for label, a in assessments.items():
        n = 0 if a is None else sum(1 for f in a.findings if f.passed is False)
        if n:
            reasons.append(f"{label}: {n} failing")
    status = ("stalled" if stall else "failed" if failures else "FAIL" if failing else "pass")
    return Verdict(status == "pass", status, worst, len(failing), tuple(reasons))


def _worst_by(assessment, key) -> list:
    groups = {}
    for f in _checked(assessment.findings):
        k = key(f)
        if k not in groups or _relative_margin(f) < _relative_margin(groups[k]):
            groups[k] = f
    return sorted(groups.values(), key=_relative_margin)


def worst_by_rule(assessment) -> list:
    """Per rule, the seat's finding with the least relative margin; worst first."""
    return _worst_by(assessment, lambda f: f.rule)


def worst_by_seat(assessment) -> list:
    """Per seat, its finding with the least relative margin; worst first."""
    return _worst_by(assessment, lambda f: f.seat)

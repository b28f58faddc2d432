"""What the report makes of one scenario run: its real runs (one per contact
case), the whole-ride assessment of the ideal train, the stall and the
failures its summary records, and its verdict
(:func:`coaster_exudyn.analysis.verdict.judge`, as the run judged it).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ...analysis.verdict import IDEAL_LABEL
from ...errors import InputError
from .cases import analyse_case
from ..records import read_case
from .reading import case_axes, case_overrides, scenario_dir, scenario_summary

"""The whole-ride assessment's label in a verdict (as run_scenario labels it)."""


def ideal_assessment(ride_file, track, train, limits):
    """The whole-ride assessment of every seat of the ideal (rigid) train.

    Parameters
    ----------
    ride_file : path of ``ideal_ride.npz`` (t [s], s_z [m], v [m/s], a [m/s^2])
    track, train, limits : Track, Train, AssessmentLimits

    Returns
    -------
    SeatAssessment over the whole saved ride: the run's own judgement
    (:func:`coaster_exudyn.analysis.assessment.assess_ideal_ride`, the same
    sampling) of the ride as saved.
    """
    from ...analysis.assessment import assess_ideal_ride
    from ...ideal.saved import SavedRide
    return assess_ideal_ride(track, train, SavedRide(ride_file), limits)


@dataclass(eq=False)
class ScenarioReport:
    """One scenario run: its summary, the ideal whole ride and its real runs."""
    name: str
    directory: Path | None
    summary: dict
    cases: list
    ideal: object = None
    ideal_note: str = ""
    stall: str | None = None
    failures: tuple = ()
    axes: str = ""
    summary_note: str = ""
    verdict: object = None
    track: object = None
    train: object = None

    def assessments(self) -> dict:
        """Labelled assessments for :func:`~coaster_exudyn.analysis.verdict.judge`."""
        out = {IDEAL_LABEL: self.ideal} if self.ideal is not None else {}
        out.update({f"real {c.name}": c.assessment for c in self.cases})
        return out


def stall_of(summary) -> str | None:
    """The ideal ride's stall from the summary (``stall``, the run's own text,
    else ``stalled`` or the message)."""
    if isinstance(summary.get("stall"), str) and summary["stall"]:
        return summary["stall"]
    st = summary.get("stalled")
    msg = str(summary.get("ideal_ride_message") or "")
    if isinstance(st, str) and st:
        return st
    if isinstance(st, dict) and st:
        return st.get("message") or json.dumps(st, default=str)
    if st is True:
        return msg or "the ideal ride stalled"
    if "stall" in msg.lower() or "roll back" in msg.lower() or "rolled back" in msg.lower():
        return msg
    return None


def failures_of(summary, cases) -> tuple:
    """What did not run or analyse to the end: the scenario's error or
    interruption, each contact case's status and analysis errors (the
    report's own aside), and each partial run."""
    out = []
    if summary.get("error"):
        out.append(f"scenario: {summary['error']}")
    if summary.get("interrupted"):
        out.append("scenario: interrupted (what was still to do when it stopped is missing)")
    seen = set()
    for name, c in (summary.get("cases") or {}).items():
        if c.get("status", "ok") != "ok":
            out.append(f"real {name}: {c.get('status')}: {c.get('message', '')}".rstrip(": "))
            seen.add(name)
        errs = [e for e in c.get("errors") or [] if not str(e).startswith("report:")]
        if errs:
            out.append(f"real {name}: analysis errors: " + "; ".join(map(str, errs)))
    for c in cases:
        if c.result.partial and c.name not in seen:
            out.append(f"real {c.name}: partial run: {c.result.message}")
    return tuple(out)


def build_scenarios(directory: Path, runs, L, given, assessments=None) -> list:
    """One :class:`ScenarioReport` per scenario directory among ``runs`` (a run
    outside one is a scenario of its own), each judged; ``given`` (the
    caller's summary) and ``assessments`` count only for a single scenario."""
    groups = _group_runs(runs)
    if len(groups) != 1:
        assessments = None            # the caller's are of one scenario
        given = None
    out = [_scenario_report(directory, key, rs, L, given, assessments)
           for key, rs in groups.items()]
    _tell_apart(out, directory)
    return out


def _group_runs(runs) -> dict:
    """Scenario directory (or the run itself, outside one) -> its runs."""
    groups: dict = {}
    for r in runs:
        sdir = scenario_dir(r)
        groups.setdefault(sdir if sdir is not None else r, []).append(r)
    return groups


def _scenario_report(directory, key, rs, L, given, assessments) -> ScenarioReport:
    """The report of one group of runs: its summary, its cases (on the track
    and train with the case's overrides), the whole ride and the verdict."""
    from ...analysis.verdict import judge
    sdir = key if (rs and scenario_dir(rs[0]) == key) else None
    summary, note = scenario_summary(sdir, given)
    rs, left = _the_runs_cases(sdir, rs, summary)
    if left:
        note = "; ".join(filter(None, (note, (
            f"left out {', '.join(left)}: not a case of this run (summary.json does not "
            "list it: an earlier run's)"))))
    names = [r.name if sdir is not None else
             (str(r.relative_to(directory)) if r != directory else r.name) for r in rs]
    train_overrides, track_overrides = case_overrides(sdir, summary)
    given_a = assessments or {}
    cases = [analyse_case(r, n, L, assessment=given_a.get(f"real {n}"),
                          train_overrides=train_overrides, track_overrides=track_overrides)
             for r, n in zip(rs, names)]
    name = (summary.get("name") or sdir.name) if sdir is not None else cases[0].name
    sc = ScenarioReport(name=str(name), directory=sdir, summary=summary, cases=cases,
                        summary_note=note, track=cases[0].track, train=cases[0].train,
                        axes=case_axes(rs[0], directory))
    not_judged = _judge_whole_ride(sc, L, assessments)
    sc.stall = stall_of(summary)
    sc.failures = failures_of(summary, cases) + (
        (f"whole-ride assessment: {not_judged}",) if not_judged else ())
    sc.verdict = judge(sc.assessments(), stall=sc.stall, failures=sc.failures)
    return sc


def _the_runs_cases(sdir, rs, summary):
    """(runs, left out): of the run directories ``rs`` of scenario directory
    ``sdir``, those its ``summary.json`` lists as its cases (a run
    interrupted over an earlier one leaves the earlier one's other cases
    beside it); all of them without a summary that lists cases. InputError
    when none is this run's."""
    listed = summary.get("cases") if sdir is not None else None
    if not isinstance(listed, dict):
        return rs, []
    mine = {(sdir / c["directory"]).resolve() for c in listed.values()
            if isinstance(c, dict) and c.get("directory")}
    kept = [r for r in rs if r.resolve() in mine]
    left = [str(r.relative_to(sdir)) for r in rs if r.resolve() not in mine]
    if not kept:
        raise InputError(f"no case of this run was saved ({', '.join(left)}: an earlier run's, "
                         "not listed in its summary.json)", source=sdir)
    return kept, left


def _judge_whole_ride(sc, L, assessments) -> str:
    """Set ``sc.ideal`` (the caller's whole-ride assessment, or one made from
    ``ideal/ideal_ride.npz``) and ``sc.ideal_note``; the reason a saved ride
    was not judged ("" when it was, or when there is none): a failure of
    the run, as in run_scenario."""
    ride_file = sc.directory / "ideal" / "ideal_ride.npz" if sc.directory is not None else None
    if ride_file is None or not ride_file.is_file():
        sc.ideal_note = ("whole ride not judged: no saved ideal ride "
                         "(ideal/ideal_ride.npz of a scenario run) next to this run")
        return ""
    not_judged = ""
    if assessments is not None:
        sc.ideal = assessments.get(IDEAL_LABEL)
        if sc.ideal is None:
            not_judged = "the run could not assess it"
    else:
        try:
            sc.ideal = ideal_assessment(ride_file, sc.track, sc.train, L)
        except InputError as exc:
            not_judged = str(exc)
    if not_judged:
        sc.ideal_note = f"whole ride not judged: {not_judged}"
    return not_judged


def _tell_apart(scenarios, directory) -> None:
    """A study's cases share their scenario's name: add each one's number in
    the study (its ``case.json`` index, as the study command counts them)
    and its directory, and put them in the study's order."""
    names = [sc.name for sc in scenarios]
    order = {}
    for sc in scenarios:
        if names.count(sc.name) > 1 and sc.directory is not None:
            rel = (sc.directory.relative_to(directory) if sc.directory.is_relative_to(directory)
                   else sc.directory.name)
            index = (read_case(sc.directory) or {}).get("index")
            if isinstance(index, int):
                order[id(sc)] = index
            sc.name = f"{sc.name} case {index} [{rel}]" if id(sc) in order else f"{sc.name} [{rel}]"
    scenarios.sort(key=lambda sc: (id(sc) not in order, order.get(id(sc), 0)))

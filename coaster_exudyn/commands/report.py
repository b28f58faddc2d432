"""``coaster-exudyn report RUN_OR_STUDY_DIR``: one self-contained HTML report.

See :func:`coaster_exudyn.app.report.write_report`. Prints the verdict the
report shows (every seat of the whole ideal ride and of each run against
every rule, :func:`coaster_exudyn.analysis.verdict.judge`) with the worst finding.

Exit status: 0 every case passes its assessment; 1 an assessment could not
be made; 2 bad input (no run found, a bad limits table); 3 a case FAILs its
limits; 130 interrupted.
"""
from __future__ import annotations

from ..errors import EXIT_STATUS_HELP


def add_parser(sub):
    p = sub.add_parser("report", help="write the HTML ride report of a run or a study",
                       description="Assess every seat of a saved run (or of every run below a "
                                   "study directory) and write one self-contained HTML file: "
                                   "track, ride, seat g-loads, rules per seat, vibration, comfort.",
                       epilog=EXIT_STATUS_HELP)
    p.add_argument("directory", help="run directory (arrays.npz, metadata.json) or study directory")
    p.add_argument("--out", default=None, help="HTML file (default: DIRECTORY/report.html; for a scenario run "
                        "its own DIRECTORY/real/report.html, written again, when the run "
                        "finished and no other --limits is given)")
    p.add_argument("--limits", default=None,
                   help="limits table TOML (default: a scenario run's own, else the shipped "
                        "practised table)")
    p.set_defaults(func=_run)
    return p


def _same_table(a, b) -> bool:
    """Whether two limits arguments (a path or None: the shipped table) name one file."""
    from pathlib import Path

    from ..analysis.limits import default_limits_path
    return Path(a or default_limits_path()).resolve() == Path(b or default_limits_path()).resolve()


def targets(directory, out=None, limits=None):
    """(out, limits, note) of ``report DIRECTORY``: a scenario run is assessed
    with its own limits table unless ``limits`` names another, and its own
    report (``real/report.html``) is written again only then and when the
    run finished; else the page goes beside it (``report.html``), so that
    the run's own report always agrees with its ``summary.json``."""
    from pathlib import Path

    from ..app.report.page import default_report_path, is_scenario_run
    from ..app.scenario_result import ScenarioResult
    from .plot import scenario_of
    d = Path(directory)
    if not is_scenario_run(d):
        return out, limits, ""
    result = ScenarioResult.load(d)
    scenario = scenario_of(result)
    note = ""
    if limits is None and scenario is not None:
        limits = scenario.analysis.get("limits")
    if result.interrupted:
        note = "the run did not finish: its own report (real/report.html) is for a finished run"
    elif scenario is None:
        note = f"the scenario file {result.source} is gone: the run's limits table is not known"
    elif not _same_table(limits, scenario.analysis.get("limits")):
        note = "another limits table: the run's own report (real/report.html) keeps the run's"
    if out is None:
        out = default_report_path(d, own=not note)
    elif note and Path(out).resolve() == default_report_path(d).resolve():
        from ..errors import InputError
        raise InputError(f"would replace the run's own report with a page that disagrees with "
                         f"its summary.json ({note}); give another --out", where="--out")
    return out, limits, note


def _run(args) -> int:
    from ..app.report import report_with_verdict
    out, limits, note = targets(args.directory, args.out, args.limits)
    path, verdict = report_with_verdict(args.directory, out, limits)
    print(f"wrote {path}" + (f" ({note})" if note else ""))
    print(f"{args.directory}: {verdict.line()}")
    return verdict.exit_status

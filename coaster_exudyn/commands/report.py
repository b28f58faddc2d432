"""``coaster-exudyn report RUN_OR_STUDY_DIR``: one self-contained HTML report.

See :func:`coaster_exudyn.app.report.write_report`.
"""
from __future__ import annotations


def add_parser(sub):
    p = sub.add_parser("report", help="write the HTML ride report of a run or a study",
                       description="Assess every seat of a saved run (or of every run below a "
                                   "study directory) and write one self-contained HTML file: "
                                   "track, ride, seat g-loads, rules per seat, vibration, comfort.")
    p.add_argument("directory", help="run directory (arrays.npz, metadata.json) or study directory")
    p.add_argument("--out", default=None, help="HTML file (default DIRECTORY/report.html)")
    p.add_argument("--limits", default=None,
                   help="limits table TOML (default: the shipped practised table)")
    p.set_defaults(func=_run)
    return p


def _run(args) -> int:
    from ..app.report import write_report
    path = write_report(args.directory, args.out, args.limits)
    print(f"wrote {path}")
    return 0

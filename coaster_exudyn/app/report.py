"""The ride report: one self-contained HTML file a ride engineer can sign.

``write_report(directory)`` reads a saved real-system run (a directory with
``arrays.npz`` and ``metadata.json``, see :class:`~coaster_exudyn.real.results.RideResult`),
the ``real/`` directory of a scenario run (one run per contact case), or a
study (runs below it, one scenario directory per case) and writes
``report.html``. The page reads top down in the order an engineer signs it:

1. the verdict (:func:`coaster_exudyn.analysis.verdict.judge` over every
   assessment; a stalled ideal ride or a failed run is a failure shown
   here) and the worst findings, before any figure;
2. the worst findings marked on the track's plan and elevation;
3. the assessments: the whole ride of the ideal (rigid) train, from the
   scenario's ``ideal/ideal_ride.npz``, and the window of each real run,
   each with its worst case per rule and per seat (the full table of every
   rule and seat folded in ``<details>``);
4. traceability: package and Exudyn versions, dates, the scenario, train,
   track and limits files by name with SHA-256 content hashes (as read now
   and, when the run recorded them, as recorded);
5. per real run the seat g-loads, restraint-class areas, vibration (real
   minus ideal, in mg) and ISO 2631-1 comfort values with the standard's
   comfort words; ride plots identical across the runs are shown once;
6. the limits table with its sources.

Units: g-loads in g, onset rate in g/s, times in s, stations in m, the
vibration band r.m.s. in mg; the ISO 2631-1 values stay in the standard's
m/s^2 (its comfort scale is given in them).

The page is built with f-strings and :func:`html.escape` (no template
engine: one page, no inheritance or loops a template would make clearer,
and no dependency to add). Elements carry ``data-figure`` / ``data-table``
attributes naming what they are, for tests and for tools that read the report.

References
----------
.. [1] ISO 2631-1:1997, "Mechanical vibration and shock - Evaluation of
   human exposure to whole-body vibration - Part 1: General requirements",
   Annex C (comfort reactions to vibration environments).
"""
from __future__ import annotations

import base64
import datetime as _dt
import hashlib
import html
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coaster_exudyn.app.metrics import DEFAULT_BANDS_HZ as BANDS_HZ  # the package's one band set
from coaster_exudyn.errors import InputError

PSD_SEGMENT_S = 1.0
"""[s] Welch segment length of the relative PSD (1 Hz resolution)."""
IDEAL_LABEL = "ideal (whole ride)"
N_WORST = 6
"""Failing rules per assessment shown at the top (the per-rule tables hold all)."""
N_PASSING = 2
"""Rules with the least margin shown at the top for an assessment that passes."""

ISO_COMFORT = ((0.0, 0.315, "not uncomfortable"),
               (0.315, 0.63, "a little uncomfortable"),
               (0.5, 1.0, "fairly uncomfortable"),
               (0.8, 1.6, "uncomfortable"),
               (1.25, 2.5, "very uncomfortable"),
               (2.0, math.inf, "extremely uncomfortable"))
"""ISO 2631-1:1997 Annex C: likely comfort reactions to the overall
vibration total value [m/s^2]; the standard's ranges overlap."""


def comfort_words(a_v) -> str:
    """The ISO 2631-1 Annex C reaction(s) to a vibration total value [m/s^2];
    two words where the standard's ranges overlap ("-" for nan)."""
    if a_v is None or not np.isfinite(a_v):
        return "-"
    return " / ".join(w for lo, hi, w in ISO_COMFORT if lo <= a_v < hi)


def sha256_file(path) -> str | None:
    """SHA-256 of a file's bytes (hex), or None when it cannot be read."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except (OSError, TypeError):
        return None


def find_runs(directory) -> list[Path]:
    """Run directories at or below ``directory`` (sorted); InputError if none."""
    d = Path(directory)
    if (d / "arrays.npz").is_file() and (d / "metadata.json").is_file():
        return [d]
    runs = sorted(p.parent for p in d.rglob("metadata.json") if (p.parent / "arrays.npz").is_file())
    if not runs:
        raise InputError("no run found (a directory with arrays.npz and metadata.json, or "
                         "subdirectories holding such runs)", source=d)
    return runs


def load_run(run_dir):
    """(RideResult, Track, Train) of a saved run; InputError names the missing key."""
    from coaster_exudyn.real.results import RideResult
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train
    run_dir = Path(run_dir)
    result = RideResult.load(run_dir)
    meta = result.metadata
    objs = []
    for key, cls in (("track_source", Track), ("train_source", Train)):
        src = meta.get(key)
        if not src or not Path(src).is_file():
            raise InputError(f"needs the {key.split('_')[0]} file the run was made with; "
                             f"got {src!r}", source=run_dir / "metadata.json", where=key)
        objs.append(cls.from_file(src))
    return result, objs[0], objs[1]


def seat_vibration(t, real, ideal, bands=BANDS_HZ, segment_s=PSD_SEGMENT_S):
    """PSD and band r.m.s. of real minus ideal g-loads (the vibration).

    Parameters
    ----------
    t : ndarray (nt,) [s]
    real, ideal : ndarray (nt, n, 3) [g]
    bands : sequence of (f_lo, f_hi) [Hz]
    segment_s : float
        Welch segment of the PSD figure [s] (Hann window, half overlap,
        mean removed).

    Returns
    -------
    f : ndarray (nf,) [Hz]
    psd : ndarray (n, 3, nf) [g^2/Hz], one-sided Welch density: the figure's
        spectral estimate, not the source of ``band_rms``
    band_rms : ndarray (n, 3, n_bands) [g]: the package's band RMS of the
        whole record (:func:`coaster_exudyn.analysis.signals.band_rms`, the
        same numbers as ``band_rms.csv`` and ``summary.json``); nan for a band
        that holds no bin (above Nyquist).
    """
    from coaster_exudyn.analysis.signals import band_rms, resample_uniform, welch_psd
    d = np.asarray(real, float) - np.asarray(ideal, float)
    tu, du = resample_uniform(t, d)
    fs = 1.0 / float(np.median(np.diff(tu)))
    # one segment when the record is shorter than segment_s
    f, p, _, _ = welch_psd(du, fs, window_s=min(segment_s, len(tu) / fs), overlap=0.5, axis=0)
    rms = np.moveaxis(band_rms(t, d, bands), 0, -1)          # (n, 3, n_bands)
    return f, p, rms


# ---------------------------------------------------------------- one real run
@dataclass(eq=False)
class CaseReport:
    """Everything the report shows of one real run."""
    name: str
    run_dir: Path
    result: object
    track: object
    train: object
    assessment: object
    vibration: tuple
    comfort: object
    seats: list
    comfort_vibration: object = None
    """ISO 2631-1 values of the vibration alone (real minus ideal), or None."""

    @property
    def worst(self):
        return self.assessment.worst()

    @property
    def n_failed(self) -> int:
        return sum(1 for f in self.assessment.findings if f.passed is False)


def _representative(names):
    """Front, middle and last seat of the train."""
    idx = sorted({0, len(names) // 2, len(names) - 1})
    return [names[i] for i in idx]


def analyse_case(run_dir, name=None, limits=None, assessment=None) -> CaseReport:
    """Load a run and compute its assessment (unless ``assessment``, the
    caller's of the same run, is given), vibration and comfort values."""
    from coaster_exudyn.analysis.assessment import (AssessmentLimits, assess_seats,
                                                    nominal_seat_stations)
    from coaster_exudyn.analysis.comfort import comfort_values
    result, track, train = load_run(run_dir)
    limits = limits if isinstance(limits, AssessmentLimits) else AssessmentLimits.from_file(limits)
    loads = result.seat_loads()
    if loads is not None:
        names, acc, ideal = list(result.seat_names), result.seat_acc, result.seat_acc_ideal
        head = loads.head_sideways()
        stations = nominal_seat_stations(train, result.s_z)
    else:  # a run saved before seats existed: the chassis CM of each car
        names = [f"car{c + 1}.cm" for c in range(result.n_cars)]
        acc, ideal, head = result.car_acc, result.car_acc_ideal, None
        stations = nominal_seat_stations(train, result.s_z, seat_x=[float(train.car.com[0])])
    # on the ride clock (the ideal ride's, as the whole-ride assessment): the
    # run's t counts from its window's start
    t_ride = np.asarray(result.t, float) + float(result.metadata.get("t_start", 0.0) or 0.0)
    a = assessment if assessment is not None else assess_seats(
        t_ride, acc, names, limits, stations=stations, track=track, head_sideways=head)
    vib = seat_vibration(result.t, acc, ideal) if np.all(np.isfinite(ideal)) else None
    comfort = comfort_values(result.t, acc)
    comfort_vib = (comfort_values(result.t, np.asarray(acc) - np.asarray(ideal))
                   if vib is not None else None)
    return CaseReport(name or Path(run_dir).name, Path(run_dir), result, track, train, a, vib,
                      comfort, names, comfort_vib)


# ---------------------------------------------------------------- the whole ride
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
    from coaster_exudyn.analysis.assessment import assess_ideal_ride
    from coaster_exudyn.ideal.saved import SavedRide
    return assess_ideal_ride(track, train, SavedRide(ride_file), limits)


# ---------------------------------------------------------------- one scenario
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


def _scenario_dir(run_dir: Path) -> Path | None:
    """The scenario directory of a run saved as ``<scenario>/real/<case>``."""
    return run_dir.parent.parent if run_dir.parent.name == "real" else None


def _read_summary(sdir: Path | None, given):
    """The scenario's summary (given by the caller, or ``summary.json`` if it
    is not older than the ideal ride of this run) and a note on it."""
    if given is not None:
        data = given if isinstance(given, dict) else {
            k: getattr(given, k, None) for k in ("name", "source", "track", "train", "kind",
                                                 "t_start", "duration", "ideal_ride_message",
                                                 "parameters", "interrupted", "error",
                                                 "stall")}
        if not isinstance(given, dict):
            data["cases"] = {k: vars(c) for k, c in getattr(given, "cases", {}).items()}
        return data, ""
    if sdir is None:
        return {}, ""
    f, ride = sdir / "summary.json", sdir / "ideal" / "ideal_ride.npz"
    if not f.is_file():
        return {}, "no summary.json (the run had not finished when this report was written)"
    if ride.is_file() and f.stat().st_mtime < ride.stat().st_mtime - 1.0:
        return {}, "summary.json is older than this run's ideal ride (an earlier run): not used"
    try:
        return json.loads(f.read_text()), ""
    except (OSError, ValueError) as exc:
        return {}, f"summary.json unreadable: {exc}"


def _stall_of(summary) -> str | None:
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


def _failures_of(summary, cases) -> tuple:
    out = []
    if summary.get("error"):
        out.append(f"scenario: {summary['error']}")
    if summary.get("interrupted"):
        out.append("scenario: interrupted before all cases ran")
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


def _case_axes(run_dir, top) -> str:
    """The study axes' values of the case a run belongs to ("key = value, ...",
    from the nearest ``case.json`` between the run and ``top``), or ""."""
    from coaster_exudyn.app.records import read_case
    run_dir, top = Path(run_dir).resolve(), Path(top).resolve()
    for d in [run_dir, *run_dir.parents]:
        if (d / "case.json").is_file():
            rec = read_case(d) or {}
            return ", ".join(f"{k} = {v}" for k, v in (rec.get("axes") or {}).items())
        if d == top:
            break
    return ""


def _build_scenarios(directory: Path, runs, L, given, assessments=None) -> list:
    from coaster_exudyn.analysis.verdict import judge
    groups: dict = {}
    for r in runs:
        sdir = _scenario_dir(r)
        groups.setdefault(sdir if sdir is not None else r, []).append(r)
    if len(groups) != 1:
        assessments = None            # the caller's are of one scenario
    out = []
    for key, rs in groups.items():
        sdir = key if (rs and _scenario_dir(rs[0]) == key) else None
        names = [r.name if sdir is not None else
                 (str(r.relative_to(directory)) if r != directory else r.name) for r in rs]
        given_a = assessments or {}
        cases = [analyse_case(r, n, L, assessment=given_a.get(f"real {n}"))
                 for r, n in zip(rs, names)]
        summary, note = _read_summary(sdir, given if len(groups) == 1 else None)
        if sdir is not None:
            name = summary.get("name") or sdir.name
        else:
            name = cases[0].name
        sc = ScenarioReport(name=str(name), directory=sdir, summary=summary, cases=cases,
                            summary_note=note, track=cases[0].track, train=cases[0].train,
                            axes=_case_axes(rs[0], directory))
        ride_file = sdir / "ideal" / "ideal_ride.npz" if sdir is not None else None
        not_judged = ""               # a saved ride not judged fails the run (as run_scenario)
        if ride_file is not None and ride_file.is_file():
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
        else:
            sc.ideal_note = ("whole ride not judged: no saved ideal ride "
                             "(ideal/ideal_ride.npz of a scenario run) next to this run")
        sc.stall = _stall_of(summary)
        sc.failures = _failures_of(summary, cases) + (
            (f"whole-ride assessment: {not_judged}",) if not_judged else ())
        sc.verdict = judge(sc.assessments(), stall=sc.stall, failures=sc.failures)
        out.append(sc)
    names = [sc.name for sc in out]
    for sc in out:                 # a study's cases share their scenario's name
        if names.count(sc.name) > 1 and sc.directory is not None:
            rel = (sc.directory.relative_to(directory) if sc.directory.is_relative_to(directory)
                   else sc.directory.name)
            sc.name = f"{sc.name} [{rel}]"
    return out


# ---------------------------------------------------------------- HTML pieces
_CSS = """
body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222;
     line-height:1.35}
h1{margin:0.2em 0 0.1em 0;font-size:1.7em}
h2{border-bottom:2px solid #ccc;padding-bottom:2px;margin-top:1.6em}
.sub{color:#555;margin:0 0 0.8em 0}
table{border-collapse:collapse;margin:0.4em 0 1.2em 0;font-size:0.85em}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:left;vertical-align:top}
th{background:#eee}
td.num{text-align:right;font-variant-numeric:tabular-nums}
.pass{color:#176117}
.fail{color:#b00020;font-weight:bold}
.info{color:#555}
img{max-width:100%;display:block;margin:0.5em 0}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:0.4em 0.8em;margin:0.5em 0}
.verdict{padding:0.6em 1em;margin:0.6em 0 1em 0;border-radius:4px;font-size:1.05em}
.verdict .status{font-size:1.9em;font-weight:bold;letter-spacing:0.04em;margin-right:0.5em}
.verdict.v-pass{background:#e6f4e6;border:2px solid #176117}
.verdict.v-fail{background:#fde8ea;border:2px solid #b00020}
.verdict ul{margin:0.3em 0 0 1.2em;padding:0}
code{font-size:0.9em}
details{margin:0.3em 0 1.2em 0}
summary{cursor:pointer;color:#0645ad}
.hash{font-family:monospace;font-size:0.85em;word-break:break-all}
"""


def _img(fig, key, alt=None) -> str:
    from coaster_exudyn.plotting.seat_plots import png_bytes
    data = base64.b64encode(png_bytes(fig)).decode("ascii")
    return f'<img data-figure="{html.escape(key)}" alt="{html.escape(alt or key)}" ' \
           f'src="data:image/png;base64,{data}">'


def _fmt(x, digits=3) -> str:
    if isinstance(x, str):
        return html.escape(x)
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def _num(x, decimals) -> str:
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.{decimals}f}"


def _table(key, header, rows, classes=None) -> str:
    out = [f'<table data-table="{html.escape(key)}"><tr>'
           + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"]
    for r, row in enumerate(rows):
        cls = classes[r] if classes else [""] * len(row)
        out.append("<tr>" + "".join(
            f'<td class="{c}">{v}</td>' if c else f"<td>{v}</td>" for v, c in zip(row, cls))
                   + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _result_cell(f):
    if f.passed is None:
        return "info", "info"
    return ("pass", "pass") if f.passed else ("FAIL", "fail")


_UNIT = {"-": "ratio"}
"""The combined rule's value is the ellipse ratio (a/A)^2 + (b/B)^2, no unit."""


def _finding_cells(f) -> list:
    """value, limit, unit, margin, t, station, element of a finding."""
    return [_fmt(f.value), _fmt(f.limit), html.escape(_UNIT.get(f.unit, f.unit)), _fmt(f.margin),
            _num(f.time, 2), _num(f.station, 1), _fmt(f.element or "-")]


_FINDING_HEAD = ["value", "limit", "unit", "margin", "t [s]", "station [m]", "element"]


def _worst_rows(sc, prefix=""):
    """The top findings of each assessment: (label, Finding) pairs, worst first
    within each assessment (failing ones first by construction)."""
    from coaster_exudyn.analysis.verdict import worst_by_rule
    rows = []
    for label, a in sc.assessments().items():
        ranked = worst_by_rule(a)
        failing = [f for f in ranked if f.passed is False]
        for f in (failing[:N_WORST] if failing else ranked[:N_PASSING]):
            rows.append((prefix + label, f))
    return rows


def _verdict_html(v, title_note="", extra=()) -> str:
    ok = v.status == "pass"
    cls = "v-pass" if ok else "v-fail"
    items = [html.escape(r) for r in v.reasons]
    items += [html.escape(e) for e in extra]
    lst = ("<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>") if items else ""
    w = v.worst
    worst = "" if w is None else f' data-worst="{html.escape(w.seat)}|{html.escape(w.rule)}"'
    return (f'<div class="verdict {cls}" data-verdict="{html.escape(v.status)}"{worst}>'
            f'<span class="status">{html.escape(v.status.upper())}</span>'
            f"{html.escape(title_note)}"
            f"<div><code>{html.escape(v.line())}</code></div>{lst}</div>")


def _worst_table(key, rows) -> str:
    body, classes = [], []
    for n, (label, f) in enumerate(rows, 1):
        text, cls = _result_cell(f)
        body.append([str(n), _fmt(label), _fmt(f.rule), _fmt(f.seat), text] + _finding_cells(f))
        classes.append(["", "", "", "", cls] + ["num"] * 6 + [""])
    return _table(key, ["#", "assessment", "rule", "seat", "result"] + _FINDING_HEAD, body,
                  classes)


def _assessments_table(key, sc) -> str:
    rows, classes = [], []
    for label, a in sc.assessments().items():
        n_chk = sum(1 for f in a.findings if f.passed is not None)
        n_fail = sum(1 for f in a.findings if f.passed is False)
        w = a.worst()
        rows.append([_fmt(label), f"{a.t[0]:.2f} - {a.t[-1]:.2f}", str(len(a.names)),
                     str(n_chk), "pass" if n_fail == 0 else f"FAIL ({n_fail})",
                     _fmt(w.rule if w else "-"), _fmt(w.seat if w else "-"),
                     _fmt(max(a.restraint_area.values(), key=str) if a.restraint_area else "-")])
        classes.append([""] * 4 + ["pass" if n_fail == 0 else "fail"] + [""] * 3)
    return _table(key, ["assessment", "t [s]", "seats", "checks", "result", "worst rule",
                        "worst seat", "highest restraint area"], rows, classes)


def _rule_tables(a, prefix) -> str:
    from coaster_exudyn.analysis.verdict import worst_by_rule, worst_by_seat
    parts = ["<h4>Worst case per rule</h4>"]
    rows, classes = [], []
    for f in worst_by_rule(a):
        text, cls = _result_cell(f)
        n_fail = sum(1 for g in a.findings if g.rule == f.rule and g.passed is False)
        rows.append([_fmt(f.rule), text, str(n_fail), _fmt(f.seat)] + _finding_cells(f)
                    + [_fmt(f.detail)])
        classes.append(["", cls, "num", ""] + ["num"] * 6 + ["", ""])
    parts.append(_table(f"{prefix}by_rule", ["rule", "result", "seats failing", "worst seat"]
                        + _FINDING_HEAD + ["detail"], rows, classes))
    parts.append("<h4>Worst case per seat</h4>")
    rows, classes = [], []
    for f in worst_by_seat(a):
        text, cls = _result_cell(f)
        n_fail = sum(1 for g in a.findings if g.seat == f.seat and g.passed is False)
        rows.append([_fmt(f.seat), text, str(n_fail), _fmt(f.rule)] + _finding_cells(f)
                    + [_fmt(a.restraint_area.get(f.seat, "-"))])
        classes.append(["", cls, "num", ""] + ["num"] * 6 + ["", ""])
    parts.append(_table(f"{prefix}by_seat", ["seat", "result", "rules failing", "worst rule"]
                        + _FINDING_HEAD + ["restraint area"], rows, classes))
    rows, classes = [], []
    for f in a.findings:
        text, cls = _result_cell(f)
        rows.append([_fmt(f.seat), _fmt(f.rule), text] + _finding_cells(f) + [_fmt(f.detail)])
        classes.append(["", "", cls] + ["num"] * 6 + ["", ""])
    parts.append(f"<details><summary>Every rule at every seat ({len(a.findings)} rows)</summary>"
                 + _table(f"{prefix}rules", ["seat", "rule", "result"] + _FINDING_HEAD
                          + ["detail"], rows, classes) + "</details>")
    return "\n".join(parts)


def _restraint_html(a, prefix) -> str:
    by_area: dict = {}
    for seat, area in a.restraint_area.items():
        by_area.setdefault(str(area), []).append(seat)
    rows = [[_fmt(area), str(len(seats)), _fmt(", ".join(seats))]
            for area, seats in sorted(by_area.items())]
    return ("<p>Restraint-class diagram: the area each seat's 1 Hz (x, z) trace reaches; a "
            "higher area calls for a more demanding restraint. <b>The shipped areas are "
            "illustrative</b> (not the standard's diagram): read this against the diagram "
            "of the edition you apply.</p>"
            + _table(f"{prefix}restraint", ["area reached", "seats", "which"], rows))


def _ride_key(case):
    r = case.result
    return (len(r.t), float(r.t[0]), float(r.t[-1]), float(r.s_z[0]), float(r.s_z[-1]),
            float(np.sum(r.v)))


def _ride_html(case, key) -> str:
    from coaster_exudyn.plotting import seat_plots as sp
    r, track = case.result, case.track
    sw = np.mod(r.s_z, track.length) if track.closed else r.s_z
    height = np.asarray(track.position(sw))[:, 2]
    t0 = float(r.metadata.get("t_start", 0.0) or 0.0)      # to the ride clock
    return _img(sp.ride_figure(r.t + t0, r.v, height), key,
                "speed and height of the real-run window (ride clock)")


def _case_html(case: CaseReport, prefix: str, show_ride: bool) -> str:
    from coaster_exudyn.plotting import seat_plots as sp
    r, a = case.result, case.assessment
    meta = r.metadata
    parts = [f"<p>Real run <code>{html.escape(case.run_dir.name)}</code>: "
             f"{len(case.seats)} seats, t = {a.t[0]:.2f} to {a.t[-1]:.2f} s (ride clock: the "
             "ideal ride's, as everywhere in this report), "
             f"s_z = {float(r.s_z[0]):.1f} to {float(r.s_z[-1]):.1f} m, contact "
             f"{'normal and tangential' if meta.get('options', {}).get('tangential', meta.get('tangential')) else 'normal only'}"
             f"{', <b class=fail>partial: ' + html.escape(r.message) + '</b>' if r.partial else ''}"
             ".</p>"]
    parts.append(_rule_tables(a, prefix))
    if show_ride:
        parts.append("<h4>Ride</h4>" + _ride_html(case, f"{prefix}ride"))
    rep = _representative(case.seats)
    parts.append("<h4>Seat g-loads</h4><p>Front, middle and last seat of the train "
                 f"({', '.join(rep)}); the assessment covers every seat.</p>")
    parts.append(_img(sp.seat_traces_figure(a, rep, "seat g-loads"), f"{prefix}seat_traces"))
    parts.append(_img(sp.seat_envelope_figure(a, rep), f"{prefix}seat_envelopes"))
    parts.append("<h4>Restraint-class areas</h4>" + _restraint_html(a, prefix))
    parts.append(_img(sp.restraint_figure(a, rep), f"{prefix}restraint"))
    parts.append("<h4>Vibration (real minus ideal)</h4>")
    if case.vibration is None:
        parts.append("<p>no ideal comparison in this run (nan): vibration not shown.</p>")
    else:
        f, psd, rms = case.vibration
        idx = [case.seats.index(s) for s in rep]
        parts.append(_img(sp.relative_psd_figure(f, psd[idx], rep), f"{prefix}vibration_psd"))
        header = ["seat"] + [f"{ax} {lo:g}-{hi:g} Hz [mg]" for ax in "yz" for lo, hi in BANDS_HZ]
        rows = [[_fmt(s)] + [_num(1e3 * rms[i, j, k], 3) for j in (1, 2)
                             for k in range(len(BANDS_HZ))]
                for i, s in enumerate(case.seats)]
        parts.append("<p>Band r.m.s. of the real minus the ideal seat g-load, in mg "
                     "(1 mg = 0.001 g).</p>")
        parts.append(_table(f"{prefix}band_rms", header, rows,
                            [[""] + ["num"] * (len(header) - 1)] * len(rows)))
    parts.append(_comfort_html(case, prefix))
    return "\n".join(parts)


def _comfort_html(case, prefix) -> str:
    c, cv = case.comfort, case.comfort_vibration
    worst = int(np.argmax(c.total_rms))
    rows = []
    for i, s in enumerate(case.seats):
        row = [_fmt(s)] + [_num(v, 3) for v in c.rms[i]] + [
            _num(c.total_rms[i], 3), _fmt(comfort_words(c.total_rms[i]))]
        if cv is not None:
            row += [_num(cv.total_rms[i], 3), _fmt(comfort_words(cv.total_rms[i]))]
        rows.append(row + [_num(v, 3) for v in c.vdv[i]])
    head = ["seat", "rms x [m/s^2]", "rms y [m/s^2]", "rms z [m/s^2]", "a_v [m/s^2]",
            "ISO 2631-1 Annex C"]
    if cv is not None:
        head += ["a_v vibration [m/s^2]", "vibration: Annex C"]
    head += ["VDV x [m/s^1.75]", "VDV y [m/s^1.75]", "VDV z [m/s^1.75]"]
    vib_text = "" if cv is None else (
        " The values include the ride's own manoeuvres (a pull-out's g change within a second "
        "passes the weighting's 0.4 Hz high pass); the vibration columns are those of the real "
        "minus the ideal seat load alone (largest a<sub>v</sub> "
        f"{float(np.max(cv.total_rms)):.3f} m/s<sup>2</sup>, "
        f"{html.escape(comfort_words(float(np.max(cv.total_rms))))}).")
    classes = [[""] + ["num"] * 4 + [""] + (["num", ""] if cv is not None else [])
               + ["num"] * 3] * len(rows)
    return ("<h4>Comfort (ISO 2631-1)</h4>"
            f"<p>Frequency-weighted r.m.s. (Wd for x and y, Wk for z, axis factors 1.4, 1.4, "
            f"1) and the vibration total value a<sub>v</sub> over the {c.duration_s:.2f} s "
            f"record, in the standard's m/s<sup>2</sup>. Largest: "
            f"<b>{c.total_rms[worst]:.3f} m/s<sup>2</sup></b> at {html.escape(case.seats[worst])}"
            f", <b>{html.escape(comfort_words(c.total_rms[worst]))}</b> on the comfort scale "
            "of ISO 2631-1:1997 Annex C (&lt; 0.315 not uncomfortable; 0.315-0.63 a little "
            "uncomfortable; 0.5-1 fairly uncomfortable; 0.8-1.6 uncomfortable; 1.25-2.5 very "
            "uncomfortable; &gt; 2 extremely uncomfortable; the ranges overlap). The scale is "
            "meant for exposures such as public transport; a window of a few seconds of a ride "
            f"is read against it as an indication only.{vib_text}</p>"
            + _table(f"{prefix}comfort", head, rows, classes))


# ---------------------------------------------------------------- traceability
def _recorded_hash(meta: dict, summary: dict, kind: str):
    for d in (meta, summary):
        h = d.get(f"{kind}_sha256")
        if h:
            return str(h)
        for k in ("sha256", "hashes", "input_hashes"):
            sub = d.get(k)
            if isinstance(sub, dict) and sub.get(kind):
                return str(sub[kind])
    return None


def _date(path) -> str:
    try:
        ts = Path(path).stat().st_mtime
    except OSError:
        return "-"
    return _dt.datetime.fromtimestamp(ts, _dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _trace_rows(scenarios, L, now) -> list:
    """Rows (item, value, SHA-256 now, SHA-256 recorded, agree) of the traceability table."""
    from coaster_exudyn import __version__
    from coaster_exudyn.analysis.assessment import default_limits_path
    try:
        from importlib.metadata import version
        exu_now = version("exudyn")
    except Exception:                       # noqa: BLE001 - not installed: say so
        exu_now = "not installed"
    rows = []
    metas = [c.result.metadata for sc in scenarios for c in sc.cases]
    runs_v = sorted({str(m.get("coaster_exudyn", "?")) for m in metas})
    runs_e = sorted({str(m.get("exudyn", "?")) for m in metas})
    esc = html.escape
    rows.append(["coaster-exudyn", esc(f"run with {', '.join(runs_v)}; report by {__version__}"),
                 "", "", ""])
    rows.append(["Exudyn", esc(f"run with {', '.join(runs_e)}; installed now {exu_now}"),
                 "", "", ""])
    py = sorted({f"Python {m.get('python', '?')}, NumPy {m.get('numpy', '?')}" for m in metas})
    rows.append(["Python, NumPy (run)", esc("; ".join(py)), "", "", ""])
    rows.append(["report written", now, "", "", ""])
    dates = sorted({_date(c.run_dir / "metadata.json") for sc in scenarios for c in sc.cases})
    rows.append(["runs saved", ", ".join(dates), "", "", ""])
    seen = set()

    def add(kind, label, path, recorded):
        if path is None:
            rows.append([kind, label + " (file not known to this report)", "-", recorded or "-",
                         "-"])
            return
        key = (kind, str(path))
        if key in seen:
            return
        seen.add(key)
        now_h = sha256_file(path)
        agree = "-" if recorded is None or now_h is None else (
            "yes" if recorded == now_h else "NO: the file changed since the run")
        rows.append([kind, f"{label} (<code>{html.escape(Path(path).name)}</code>)",
                     now_h or "unreadable", recorded or "not recorded", agree])

    for sc in scenarios:
        meta = sc.cases[0].result.metadata
        src = sc.summary.get("source")
        add("scenario", html.escape(sc.name), src if src else None,
            _recorded_hash(meta, sc.summary, "scenario"))
        for kind in ("track", "train"):
            add(kind, html.escape(str(meta.get(kind, "?"))), meta.get(f"{kind}_source"),
                _recorded_hash(meta, sc.summary, kind))
    shipped = Path(L.source).resolve() == default_limits_path().resolve() if L.source else False
    add("limits", "the shipped practised table" if shipped else "the user's table",
        L.source or None, None)
    return rows


def _limits_html(L) -> str:
    from coaster_exudyn.analysis.assessment import MAX_DURATION_S
    rows = []
    for d in L.directions:
        pts = ", ".join(f"{T:g} s: {g:g}" for T, g in zip(d.durations_s, d.limits_g))
        rows.append([_fmt(d.direction), _fmt(getattr(d, "description", "") or "-"),
                     html.escape(pts), _fmt(L.sources.get(d.direction) or "-")])
    parts = [f"<p>Duration limits [g] against event duration [s], linear between the points, "
             f"the last value held to {MAX_DURATION_S:g} s. Events shorter than "
             f"{L.min_duration_s:g} s are not assessed; traces low-passed at "
             f"{L.lowpass_hz:g} Hz ({L.lowpass_order} poles, "
             f"{'zero phase' if L.zero_phase else 'single pass'}), sliced every "
             f"{L.level_step_g:g} g.</p>",
             _table("limits", ["direction", "meaning", "limit curve (duration: g)", "source"],
                    rows)]
    rules = [
        ("combined", f"(a/A)^2 + (b/B)^2 <= 1 for the pairs "
                     f"{', '.join(a + '-' + b for a, b in L.combined_pairs)}, held "
                     f"{L.min_duration_s:g} s"),
        ("reversal", f"axes {', '.join(L.reversal_axes)}: opposite peaks within "
                     f"{L.reversal_window_s:g} s reach at most {L.reversal_fraction:g} of the "
                     "0.2 s limit"),
        ("airtime_exit", f"after {L.airtime_min_s:g} s at Gz <= 0, the rise to "
                         f"{L.airtime_to_g:g} g takes >= {L.airtime_min_rise_s:g} s"),
        ("onset", f"at most {L.onset_limit_g_per_s:g} g/s (advice {L.onset_advice_g_per_s:g} "
                  f"g/s), slope over {L.onset_window_s:g} s"),
        ("restraint_area", f"1 Hz (x, z) trace against {len(L.restraint_areas)} areas, "
                           f"tolerance {L.restraint_tolerance_g:g} g (areas illustrative)"),
        ("head_sideways", "reported only" if L.head_limit_g is None
         else f"at most {L.head_limit_g:g} g"),
    ]
    parts.append(_table("rule_settings", ["rule", "setting", "source"],
                        [[_fmt(k), html.escape(v), _fmt(L.sources.get(k) or "-")]
                         for k, v in rules]))
    return "\n".join(parts)


# ---------------------------------------------------------------- the page
def _scenario_html(sc, gp, title_level="h2") -> list:
    """Sections of one scenario (without its verdict box)."""
    body = []
    if sc.ideal is not None:
        body.append(f'<{title_level} data-assessment="{html.escape(IDEAL_LABEL)}">'
                    f"Whole ride, ideal (rigid) train</{title_level}>")
        body.append(f"<p>Every seat of the rigid train along the whole saved ideal ride "
                    f"(t = {sc.ideal.t[0]:.2f} to {sc.ideal.t[-1]:.2f} s, from "
                    f"<code>ideal/ideal_ride.npz</code>, resampled at {1.0 / float(np.median(np.diff(sc.ideal.t))):g} Hz): "
                    "the design's loads without the real system's vibration.</p>")
        body.append(_rule_tables(sc.ideal, f"{gp}ideal."))
        body.append("<h4>Restraint-class areas</h4>" + _restraint_html(sc.ideal, f"{gp}ideal."))
    elif sc.ideal_note:
        body.append(f'<p class="note">{html.escape(sc.ideal_note)}</p>')
    keys = {_ride_key(c) for c in sc.cases}
    shared = len(sc.cases) > 1 and len(keys) == 1
    if shared:
        body.append(f"<{title_level}>Ride of the real-run window</{title_level}>"
                    f"<p>The same ride for every real run ({', '.join(c.name for c in sc.cases)}"
                    "): shown once.</p>" + _ride_html(sc.cases[0], f"{gp}ride"))
    for c in sc.cases:
        rp = gp + (f"{c.name}." if len(sc.cases) > 1 else "")
        body.append(f'<{title_level} data-case="{html.escape(c.name)}" '
                    f'data-assessment="{html.escape("real " + c.name)}">'
                    f"Real run: {html.escape(c.name)}</{title_level}>")
        body.append(_case_html(c, rp, show_ride=not shared))
    return body


def _top_html(scenarios, gp_of, verdict, name) -> list:
    """Verdict, worst findings, findings map and assessments of the page's top."""
    from coaster_exudyn.plotting.seat_plots import findings_map_figure
    body = []
    extra = [f"{sc.name + ': ' if len(scenarios) > 1 else ''}ideal ride: "
             f"{sc.summary['ideal_ride_message']}"
             for sc in scenarios if sc.summary.get("ideal_ride_message") and not sc.stall]
    extra += [sc.ideal_note for sc in scenarios if sc.ideal_note]
    extra += [f"{sc.name}: {sc.summary_note}" for sc in scenarios if sc.summary_note]
    body.append(_verdict_html(verdict, f" {name}", extra))
    rows, group = [], []
    for j, sc in enumerate(scenarios):
        mine = _worst_rows(sc, f"{sc.name}: " if len(scenarios) > 1 else "")
        rows += mine
        group += [j] * len(mine)
    body.append("<h2>Worst findings</h2>"
                f"<p>Per assessment its failing rules (at most {N_WORST}), or for one that passes "
                f"the {N_PASSING} rules with the least margin relative to the limit, each at "
                "its worst seat; margin = distance to the limit, positive passes. Numbers as "
                "on the track map below; every rule in the per-rule tables further down.</p>")
    body.append(_worst_table("worst", rows))
    for j, sc in enumerate(scenarios):
        gp = gp_of(j)
        marks = [(n, f) for n, ((_, f), g) in enumerate(zip(rows, group), 1) if g == j]
        windows = [(float(c.result.s_z[0]), float(c.result.s_z[-1])) for c in sc.cases]
        body.append(_img(findings_map_figure(sc.track, marks, windows), f"{gp}findings_map",
                         f"worst findings on the plan and elevation of {sc.track.name}"))
        body.append(f"<h3>Assessments{': ' + html.escape(sc.name) if len(scenarios) > 1 else ''}"
                    "</h3>" + _assessments_table(f"{gp}assessments", sc))
    return body


def _write_report_json(path, verdict, scenarios, by_the_run):
    """``report.json``: the page's verdict, whose assessments it shows (the
    run's own, or made here from the saved files) and each scenario's counts."""
    vd = verdict.to_dict()
    summary = dict(verdict=verdict.status, line=verdict.line(), reasons=list(verdict.reasons),
                   worst=vd["worst"], worst_label=vd["worst_label"],
                   assessed="by the run" if by_the_run else "from the saved files",
                   scenarios={sc.name: dict(
                       verdict=sc.verdict.status, failed=sc.verdict.n_failed,
                       assessments={k: sum(1 for f in a.findings if f.passed is False)
                                    for k, a in sc.assessments().items()})
                       for sc in scenarios})
    path.write_text(json.dumps(summary, indent=2, default=str))


def write_report(directory, out=None, limits=None, *, scenario=None, assessments=None) -> Path:
    """Write the HTML report of a run, a scenario's ``real/`` or a study
    directory; the path of the HTML file (:func:`report_with_verdict`)."""
    return report_with_verdict(directory, out, limits, scenario=scenario,
                               assessments=assessments)[0]


def report_with_verdict(directory, out=None, limits=None, *, scenario=None, assessments=None):
    """Write the HTML report of a run, a scenario's ``real/`` or a study directory.

    Parameters
    ----------
    directory : str or Path
        A run directory, the ``real/`` directory of a scenario run, or a
        study directory with runs below it.
    out : str or Path, optional
        Output file; default ``directory / "report.html"``.
    limits : str, Path or AssessmentLimits, optional
        Limits table; default the shipped one.
    scenario : ScenarioResult or dict, optional
        The scenario's summary when the caller has it before ``summary.json``
        is written (:func:`coaster_exudyn.app.scenario.run_scenario`); else
        ``summary.json`` is read if it belongs to this run.
    assessments : dict of str -> SeatAssessment, optional
        The assessments the caller has already computed of this one
        scenario, labelled as in its verdict (``"ideal (whole ride)"``,
        ``"real <case>"``): used instead of assessing the saved files again
        (the whole ride is the expensive one), so that the page shows the
        caller's verdict; a case missing from it is assessed from its
        files, a whole ride missing is not judged (a failure, as the
        caller's). Ignored for a directory of several scenarios.

    Returns
    -------
    path : Path
        The HTML file (and ``report.json`` beside it: the verdict).
    verdict : Verdict
        The verdict the page shows (:func:`coaster_exudyn.analysis.verdict.judge`).
    """
    from coaster_exudyn.analysis.assessment import AssessmentLimits
    from coaster_exudyn.analysis.verdict import judge
    directory = Path(directory)
    runs = find_runs(directory)
    L = limits if isinstance(limits, AssessmentLimits) else AssessmentLimits.from_file(limits)
    scenarios = _build_scenarios(directory, runs, L, scenario, assessments)
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    many = len(scenarios) > 1

    def gp_of(j):
        return f"case{j}." if many else ""

    if many:
        combined = {f"{sc.name}: {k}": a for sc in scenarios for k, a in sc.assessments().items()}
        stalls = "; ".join(f"{sc.name}: {sc.stall}" for sc in scenarios if sc.stall) or None
        fails = tuple(f"{sc.name}: {x}" for sc in scenarios for x in sc.failures)
        verdict = judge(combined, stall=stalls, failures=fails)
        title = directory.resolve().name
    else:
        verdict = scenarios[0].verdict
        title = scenarios[0].name
    sc0 = scenarios[0]
    sub = (f"{'study of ' + str(len(scenarios)) + ' cases' if many else 'scenario ' + html.escape(title)}"
           f" &middot; track <b>{html.escape(sc0.track.name)}</b> &middot; train "
           f"<b>{html.escape(sc0.train.name)}</b> &middot; limits "
           f"<code>{html.escape(Path(L.source).name or 'table')}</code> &middot; written {now}")
    body = [f"<h1>Ride report: {html.escape(title)}</h1>", f'<p class="sub">{sub}</p>']
    body += _top_html(scenarios, gp_of, verdict, "")
    if many:
        rows, classes = [], []
        for sc in scenarios:
            v, w = sc.verdict, sc.verdict.worst
            mx = max(float(np.max(c.comfort.total_rms)) for c in sc.cases)
            rows.append([_fmt(sc.name), _fmt(sc.axes or "-"),
                         v.status if v.status != "FAIL" else f"FAIL ({v.n_failed})",
                         _fmt(w.rule if w else "-"), _fmt(w.seat if w else "-"),
                         _fmt(w.value if w else None), _fmt(w.limit if w else None),
                         _fmt(w.unit if w else ""), _num(w.time if w else None, 2),
                         _fmt(w.element if w else "-"), _num(mx, 3),
                         _fmt(comfort_words(mx))])
            classes.append(["", "", "pass" if v.passed else "fail"] + [""] * 9)
        body.append("<h2>Cases</h2>")
        body.append(_table("cases", ["case", "parameters", "result", "worst rule", "seat",
                                     "value", "limit", "unit", "t [s]", "element",
                                     "max a_v [m/s^2]", "ISO 2631-1 Annex C"], rows, classes))
    body.append("<h2>Traceability</h2>")
    body.append(_table("traceability", ["item", "what", "SHA-256 (read now)",
                                        "SHA-256 (recorded by the run)", "agree"],
                       _trace_rows(scenarios, L, now),
                       None))
    for j, sc in enumerate(scenarios):
        if many:
            body.append(f'<h2 data-case="{html.escape(sc.name)}">Case {html.escape(sc.name)}</h2>')
            if sc.axes:
                body.append(f'<p class="note">Parameters: {html.escape(sc.axes)}</p>')
            body.append(_verdict_html(sc.verdict, f" {sc.name}"))
        body += _scenario_html(sc, gp_of(j), "h3" if many else "h2")
    body.append("<h2>Limits applied</h2>")
    body.append(f'<p class="note">Limits table <code>{html.escape(Path(L.source).name)}</code>. '
                "The shipped table holds the ASTM F2291 / EN 13814 figures as practised, from "
                "secondary sources (Rohde 2024; Cargill 2019), not checked against the "
                "standards' text; the restraint areas are illustrative. Replace it with the "
                "edition you must apply.</p>")
    body.append(_limits_html(L))
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<title>Ride report {html.escape(title)}</title><style>{_CSS}</style>"
           "</head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    out = directory / "report.html" if out is None else Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(doc, encoding="utf-8")
    _write_report_json(out.with_suffix(".json"), verdict, scenarios, assessments is not None)
    return out, verdict

"""The report's sections of an assessment and of one real run: the worst
findings, the per-rule and per-seat tables (every rule at every seat folded
in ``<details>``), restraint-class areas, the ride, seat g-loads, the
vibration (real minus ideal, in mg) and the ISO 2631-1 comfort table.

Units: g-loads in g, onset rate in g/s, times in s, stations in m, the
vibration band r.m.s. in mg; the ISO 2631-1 values stay in the standard's
m/s^2 (its comfort scale is given in them).
"""
from __future__ import annotations

import html

import numpy as np

from .cases import BANDS_HZ, CaseReport, comfort_words
from .markup import fmt, img, num, table

N_WORST = 6
"""Failing rules per assessment shown at the top (the per-rule tables hold all)."""
N_PASSING = 2
"""Rules with the least margin shown at the top for an assessment that passes."""


def representative(names):
    """Front, middle and last seat of the train."""
    idx = sorted({0, len(names) // 2, len(names) - 1})
    return [names[i] for i in idx]


def result_cell(f):
    """(text, CSS class) of a finding's result: pass, FAIL or info."""
    if f.passed is None:
        return "info", "info"
    return ("pass", "pass") if f.passed else ("FAIL", "fail")


_UNIT = {"-": "ratio"}
"""The combined rule's value is the ellipse ratio (a/A)^2 + (b/B)^2, no unit."""


def finding_cells(f) -> list:
    """value, limit, unit, margin, t, station, element of a finding."""
    return [fmt(f.value), fmt(f.limit), html.escape(_UNIT.get(f.unit, f.unit)), fmt(f.margin),
            num(f.time, 2), num(f.station, 1), fmt(f.element or "-")]


FINDING_HEAD = ["value", "limit", "unit", "margin", "t [s]", "station [m]", "element"]


def worst_rows(sc, prefix=""):
    """The top findings of each assessment: (label, Finding) pairs, worst first
    within each assessment (failing ones first by construction)."""
    from ...analysis.verdict import worst_by_rule
    rows = []
    for label, a in sc.assessments().items():
        ranked = worst_by_rule(a)
        failing = [f for f in ranked if f.passed is False]
        for f in (failing[:N_WORST] if failing else ranked[:N_PASSING]):
            rows.append((prefix + label, f))
    return rows


def worst_table(key, rows) -> str:
    """The numbered table of (assessment label, Finding) rows."""
    body, classes = [], []
    for n, (label, f) in enumerate(rows, 1):
        text, cls = result_cell(f)
        body.append([str(n), fmt(label), fmt(f.rule), fmt(f.seat), text] + finding_cells(f))
        classes.append(["", "", "", "", cls] + ["num"] * 6 + [""])
    return table(key, ["#", "assessment", "rule", "seat", "result"] + FINDING_HEAD, body,
                 classes)


def assessments_table(key, sc) -> str:
    """One row per assessment of a scenario: window, seats, checks, result,
    worst rule and seat, the highest restraint area."""
    rows, classes = [], []
    # a run stopped early judged only the part it ran: its rows say so
    partial = {f"real {c.name}" for c in sc.cases if getattr(c.result, "partial", False)}
    for label, a in sc.assessments().items():
        n_chk = sum(1 for f in a.findings if f.passed is not None)
        n_fail = sum(1 for f in a.findings if f.passed is False)
        w = a.worst()
        result = "pass" if n_fail == 0 else f"FAIL ({n_fail})"
        if label in partial:
            result += " of a partial window (the run stopped early)"
        rows.append([fmt(label), f"{a.t[0]:.2f} - {a.t[-1]:.2f}", str(len(a.names)),
                     str(n_chk), result,
                     fmt(w.rule if w else "-"), fmt(w.seat if w else "-"),
                     fmt(max(a.restraint_area.values(), key=str) if a.restraint_area else "-")])
        classes.append([""] * 4 + ["pass" if n_fail == 0 else "fail"] + [""] * 3)
    return table(key, ["assessment", "t [s]", "seats", "checks", "result", "worst rule",
                       "worst seat", "highest restraint area"], rows, classes)


def rule_tables(a, prefix) -> str:
    """Worst case per rule, worst case per seat and (folded) every rule at
    every seat of an assessment."""
    from ...analysis.verdict import worst_by_rule, worst_by_seat
    parts = ["<h4>Worst case per rule</h4>"]
    rows, classes = [], []
    for f in worst_by_rule(a):
        text, cls = result_cell(f)
        n_fail = sum(1 for g in a.findings if g.rule == f.rule and g.passed is False)
        rows.append([fmt(f.rule), text, str(n_fail), fmt(f.seat)] + finding_cells(f)
                    + [fmt(f.detail)])
        classes.append(["", cls, "num", ""] + ["num"] * 6 + ["", ""])
    parts.append(table(f"{prefix}by_rule", ["rule", "result", "seats failing", "worst seat"]
                       + FINDING_HEAD + ["detail"], rows, classes))
    parts.append("<h4>Worst case per seat</h4>")
    rows, classes = [], []
    for f in worst_by_seat(a):
        text, cls = result_cell(f)
        n_fail = sum(1 for g in a.findings if g.seat == f.seat and g.passed is False)
        rows.append([fmt(f.seat), text, str(n_fail), fmt(f.rule)] + finding_cells(f)
                    + [fmt(a.restraint_area.get(f.seat, "-"))])
        classes.append(["", cls, "num", ""] + ["num"] * 6 + ["", ""])
    parts.append(table(f"{prefix}by_seat", ["seat", "result", "rules failing", "worst rule"]
                       + FINDING_HEAD + ["restraint area"], rows, classes))
    rows, classes = [], []
    for f in a.findings:
        text, cls = result_cell(f)
        rows.append([fmt(f.seat), fmt(f.rule), text] + finding_cells(f) + [fmt(f.detail)])
        classes.append(["", "", cls] + ["num"] * 6 + ["", ""])
    parts.append(f"<details><summary>Every rule at every seat ({len(a.findings)} rows)</summary>"
                 + table(f"{prefix}rules", ["seat", "rule", "result"] + FINDING_HEAD
                         + ["detail"], rows, classes) + "</details>")
    return "\n".join(parts)


def restraint_html(a, prefix) -> str:
    """The restraint-class area each seat reaches, seats grouped by area."""
    by_area: dict = {}
    for seat, area in a.restraint_area.items():
        by_area.setdefault(str(area), []).append(seat)
    rows = [[fmt(area), str(len(seats)), fmt(", ".join(seats))]
            for area, seats in sorted(by_area.items())]
    return ("<p>Restraint-class diagram: the area each seat's 1 Hz (x, z) trace reaches; a "
            "higher area calls for a more demanding restraint. <b>The shipped areas are "
            "illustrative</b> (not the standard's diagram): read this against the diagram "
            "of the edition you apply.</p>"
            + table(f"{prefix}restraint", ["area reached", "seats", "which"], rows))


def ride_key(case):
    """What tells two runs' rides apart (samples, times, stations, speeds)."""
    r = case.result
    return (len(r.t), float(r.t[0]), float(r.t[-1]), float(r.s_z[0]), float(r.s_z[-1]),
            float(np.sum(r.v)))


def ride_html(case, key) -> str:
    """Speed and height of a run's window on the ride clock (a figure)."""
    from ...plotting import seat_plots as sp
    r, track = case.result, case.track
    sw = np.mod(r.s_z, track.length) if track.closed else r.s_z
    height = np.asarray(track.position(sw))[:, 2]
    return img(sp.ride_figure(r.ride_time, r.v, height), key,
               "speed and height of the real-run window (ride clock)")


def case_html(case: CaseReport, prefix: str, show_ride: bool) -> str:
    """The sections of one real run: its rule tables, ride, seat g-loads,
    restraint areas, vibration and comfort."""
    from ...plotting import seat_plots as sp
    r, a = case.result, case.assessment
    meta = r.metadata
    parts = [f"<p>Real run <code>{html.escape(case.run_dir.name)}</code>: "
             f"{len(case.seats)} seats, t = {a.t[0]:.2f} to {a.t[-1]:.2f} s (ride clock: the "
             "ideal ride's, as everywhere in this report), "
             f"s_z = {float(r.s_z[0]):.1f} to {float(r.s_z[-1]):.1f} m, contact "
             f"{'normal and tangential' if meta.get('options', {}).get('tangential', meta.get('tangential')) else 'normal only'}"
             f"{', <b class=fail>partial: ' + html.escape(r.message) + '</b>' if r.partial else ''}"
             ".</p>"]
    parts.append(rule_tables(a, prefix))
    if show_ride:
        parts.append("<h4>Ride</h4>" + ride_html(case, f"{prefix}ride"))
    rep = representative(case.seats)
    parts.append("<h4>Seat g-loads</h4><p>Front, middle and last seat of the train "
                 f"({', '.join(rep)}); the assessment covers every seat.</p>")
    parts.append(img(sp.seat_traces_figure(a, rep, "seat g-loads"), f"{prefix}seat_traces"))
    parts.append(img(sp.seat_envelope_figure(a, rep), f"{prefix}seat_envelopes"))
    parts.append("<h4>Restraint-class areas</h4>" + restraint_html(a, prefix))
    parts.append(img(sp.restraint_figure(a, rep), f"{prefix}restraint"))
    parts.append("<h4>Vibration (real minus ideal)</h4>")
    if case.vibration is None:
        parts.append("<p>no ideal comparison in this run (nan): vibration not shown.</p>")
    else:
        f, psd, rms = case.vibration
        idx = [case.seats.index(s) for s in rep]
        parts.append(img(sp.relative_psd_figure(f, psd[idx], rep), f"{prefix}vibration_psd"))
        header = ["seat"] + [f"{ax} {lo:g}-{hi:g} Hz [mg]" for ax in "yz" for lo, hi in BANDS_HZ]
        rows = [[fmt(s)] + [num(1e3 * rms[i, j, k], 3) for j in (1, 2)
                            for k in range(len(BANDS_HZ))]
                for i, s in enumerate(case.seats)]
        parts.append("<p>Band r.m.s. of the real minus the ideal seat g-load, in mg "
                     "(1 mg = 0.001 g).</p>")
        parts.append(table(f"{prefix}band_rms", header, rows,
                           [[""] + ["num"] * (len(header) - 1)] * len(rows)))
    parts.append(_comfort_html(case, prefix))
    return "\n".join(parts)


def _comfort_html(case, prefix) -> str:
    """The ISO 2631-1 table of a run (and of its vibration alone) with the
    standard's comfort words."""
    c, cv = case.comfort, case.comfort_vibration
    worst = int(np.argmax(c.total_rms))
    rows = []
    for i, s in enumerate(case.seats):
        row = [fmt(s)] + [num(v, 3) for v in c.rms[i]] + [
            num(c.total_rms[i], 3), fmt(comfort_words(c.total_rms[i]))]
        if cv is not None:
            row += [num(cv.total_rms[i], 3), fmt(comfort_words(cv.total_rms[i]))]
        rows.append(row + [num(v, 3) for v in c.vdv[i]])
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
    # informative: the verdict at the top judges the limits table's rules only
    return ("<h4>Comfort (ISO 2631-1; informative, not part of the verdict)</h4>"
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
            + table(f"{prefix}comfort", head, rows, classes))

"""The ride report: one self-contained HTML file of a run or a study.

``write_report(directory)`` reads a saved real-system run (a directory with
``arrays.npz`` and ``metadata.json``, see :class:`~coaster_exudyn.real.results.RideResult`)
or a study (a directory whose subdirectories hold runs, one per case) and
writes ``report.html``: the track, the ride (speed, height), per-seat g-load
traces against the limit curves, a table of every assessment rule per seat
with pass or fail and margin (:mod:`coaster_exudyn.analysis.assessment`),
where the worst margin occurs, the restraint-class areas, the vibration
(PSD of real minus ideal seat load and its r.m.s. per frequency band) and the
ISO 2631-1 comfort values (:mod:`coaster_exudyn.analysis.comfort`). For a
study the report starts with one row per case. Figures are embedded as
base64 PNG, so the file opens in a browser without a server.

Elements carry ``data-figure`` / ``data-table`` attributes naming what they
are, for tests and for tools that read the report.
"""
from __future__ import annotations

import base64
import html
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError

BANDS_HZ = ((0.5, 5.0), (5.0, 20.0), (20.0, 80.0))
"""Frequency bands [Hz] of the vibration r.m.s.: body motion below 5 Hz,
the 5-20 Hz range of the seated body's resonances, and wheel/track content
up to 80 Hz."""
PSD_SEGMENT_S = 1.0
"""[s] Welch segment length of the relative PSD (1 Hz resolution)."""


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
    from .real.results import RideResult
    from .tracks import Track
    from .train import Train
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


def relative_vibration(t, real, ideal, bands=BANDS_HZ, segment_s=PSD_SEGMENT_S):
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
    from .analysis.signals import band_rms, resample_uniform, welch_psd
    d = np.asarray(real, float) - np.asarray(ideal, float)
    tu, du = resample_uniform(t, d)
    fs = 1.0 / float(np.median(np.diff(tu)))
    # one segment when the record is shorter than segment_s
    f, p, _, _ = welch_psd(du, fs, window_s=min(segment_s, len(tu) / fs), overlap=0.5, axis=0)
    rms = np.moveaxis(band_rms(t, d, bands), 0, -1)          # (n, 3, n_bands)
    return f, p, rms


# ---------------------------------------------------------------- one case
@dataclass(eq=False)
class CaseReport:
    """Everything the report shows of one run."""
    name: str
    run_dir: Path
    result: object
    track: object
    train: object
    assessment: object
    vibration: tuple
    comfort: object
    seats: list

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


def analyse_case(run_dir, name=None, limits=None) -> CaseReport:
    """Load a run and compute its assessment, vibration and comfort values."""
    from .analysis.assessment import AssessmentLimits, assess_seats, nominal_seat_stations
    from .analysis.comfort import comfort_values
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
    a = assess_seats(result.t, acc, names, limits, stations=stations, track=track,
                     head_sideways=head)
    vib = relative_vibration(result.t, acc, ideal) if np.all(np.isfinite(ideal)) else None
    comfort = comfort_values(result.t, acc)
    return CaseReport(name or Path(run_dir).name, Path(run_dir), result, track, train, a, vib,
                      comfort, names)


# ---------------------------------------------------------------- HTML
_CSS = """
body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em 0;font-size:0.85em}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:left}
th{background:#eee}
td.pass{color:#176117}
td.fail{color:#b00020;font-weight:bold}
td.info{color:#555}
img{max-width:100%;display:block;margin:0.5em 0}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:0.4em 0.8em}
.worst{background:#fde8ea;border-left:4px solid #b00020;padding:0.4em 0.8em}
"""


def _img(fig, key) -> str:
    from .plotting.seat_plots import png_bytes
    data = base64.b64encode(png_bytes(fig)).decode("ascii")
    return f'<img data-figure="{html.escape(key)}" alt="{html.escape(key)}" ' \
           f'src="data:image/png;base64,{data}">'


def _fmt(x, digits=3) -> str:
    if isinstance(x, str):
        return html.escape(x)
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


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


def _verdict(f):
    if f.passed is None:
        return "info", "info"
    return ("pass", "pass") if f.passed else ("FAIL", "fail")


def _case_html(case: CaseReport, prefix: str) -> str:
    from .plotting import seat_plots as sp
    r, a, track = case.result, case.assessment, case.track
    parts = []
    s0, s1 = float(r.s_z[0]), float(r.s_z[-1])
    meta = r.metadata
    parts.append(f"<p>run <code>{html.escape(str(case.run_dir))}</code>: track "
                 f"<b>{html.escape(str(meta.get('track', track.name)))}</b>, train "
                 f"<b>{html.escape(str(meta.get('train', case.train.name)))}</b>, "
                 f"{len(case.seats)} seats, t = {r.t[0]:.2f} to {r.t[-1]:.2f} s, "
                 f"s_z = {s0:.1f} to {s1:.1f} m, "
                 f"contact {'normal and tangential' if meta.get('tangential') else 'as run'}"
                 f"{', <b>partial: ' + html.escape(r.message) + '</b>' if r.partial else ''}.</p>")
    parts.append("<h3>Track</h3>" + _img(sp.track_figure(track, s0, s1), f"{prefix}track"))
    sw = np.mod(r.s_z, track.length) if track.closed else r.s_z
    height = np.asarray(track.position(sw))[:, 2]
    parts.append("<h3>Ride</h3>" + _img(sp.ride_figure(r.t, r.v, height), f"{prefix}ride"))
    rep = _representative(case.seats)
    parts.append("<h3>Seat g-loads</h3><p>Front, middle and last seat of the train "
                 f"({', '.join(rep)}); the assessment covers every seat.</p>")
    parts.append(_img(sp.seat_traces_figure(a, rep, "seat g-loads"), f"{prefix}seat_traces"))
    parts.append(_img(sp.seat_envelope_figure(a, rep), f"{prefix}seat_envelopes"))

    parts.append("<h3>Assessment</h3>")
    w = a.worst()
    if w is not None:
        parts.append(f'<p class="worst" data-worst="{html.escape(w.seat)}|{html.escape(w.rule)}">'
                     f"Worst margin: <b>{html.escape(w.rule)}</b> at seat "
                     f"<b>{html.escape(w.seat)}</b>, {_fmt(w.margin)} {html.escape(w.unit)} "
                     f"({'pass' if w.passed else 'FAIL'}) at t = {_fmt(w.time, 4)} s, station "
                     f"{_fmt(w.station, 5)} m, element {html.escape(w.element or '-')}: "
                     f"{html.escape(w.detail)}.</p>")
    n_fail = case.n_failed
    parts.append(f"<p>{n_fail} of {sum(1 for f in a.findings if f.passed is not None)} checks "
                 f"fail. Margin: distance to the limit at the worst point, positive = pass.</p>")
    rows, classes = [], []
    for f in a.findings:
        text, cls = _verdict(f)
        rows.append([_fmt(f.seat), _fmt(f.rule), text, _fmt(f.margin), _fmt(f.unit),
                     _fmt(f.value), _fmt(f.limit), _fmt(f.time, 4), _fmt(f.station, 5),
                     _fmt(f.element or "-"), _fmt(f.detail)])
        classes.append([""] * 2 + [cls] + [""] * 8)
    parts.append(_table(f"{prefix}rules", ["seat", "rule", "result", "margin", "unit", "value",
                                           "limit", "t [s]", "station [m]", "element",
                                           "detail"], rows, classes))
    parts.append("<h3>Restraint-class areas</h3>")
    parts.append(_table(f"{prefix}restraint", ["seat", "area reached"],
                        [[_fmt(s), _fmt(a.restraint_area[s])] for s in case.seats]))
    parts.append(_img(sp.restraint_figure(a, rep), f"{prefix}restraint"))

    parts.append("<h3>Vibration (real minus ideal)</h3>")
    if case.vibration is None:
        parts.append("<p>no ideal comparison in this run (nan): vibration not shown.</p>")
    else:
        f, psd, rms = case.vibration
        idx = [case.seats.index(s) for s in rep]
        parts.append(_img(sp.relative_psd_figure(f, psd[idx], rep), f"{prefix}vibration_psd"))
        header = ["seat"] + [f"{ax} {lo:g}-{hi:g} Hz [g]" for ax in "yz" for lo, hi in BANDS_HZ]
        rows = [[_fmt(s)] + [_fmt(rms[i, j, k]) for j in (1, 2) for k in range(len(BANDS_HZ))]
                for i, s in enumerate(case.seats)]
        parts.append(_table(f"{prefix}band_rms", header, rows))
    parts.append("<h3>Comfort (ISO 2631-1)</h3>")
    c = case.comfort
    rows = [[_fmt(s)] + [_fmt(v) for v in c.rms[i]] + [_fmt(v) for v in c.vdv[i]]
            + [_fmt(c.total_rms[i])] for i, s in enumerate(case.seats)]
    parts.append(_table(f"{prefix}comfort", ["seat", "rms x [m/s^2]", "rms y [m/s^2]",
                                             "rms z [m/s^2]", "VDV x [m/s^1.75]",
                                             "VDV y [m/s^1.75]", "VDV z [m/s^1.75]",
                                             "total rms [m/s^2]"], rows))
    return "\n".join(parts)


def _case_axes(run_dir, top) -> str:
    """The study axes' values of the case a run belongs to ("key = value, ...",
    from the nearest ``case.json`` between the run and ``top``), or ""."""
    run_dir, top = Path(run_dir).resolve(), Path(top).resolve()
    for d in [run_dir, *run_dir.parents]:
        f = d / "case.json"
        if f.is_file():
            try:
                axes = json.loads(f.read_text()).get("axes") or {}
            except (OSError, ValueError):
                return ""
            return ", ".join(f"{k} = {v}" for k, v in axes.items())
        if d == top:
            break
    return ""


def write_report(directory, out=None, limits=None) -> Path:
    """Write the HTML report of a run or study directory.

    Parameters
    ----------
    directory : str or Path
        A run directory, or a study directory with one run per subdirectory.
    out : str or Path, optional
        Output file; default ``directory / "report.html"``.
    limits : str, Path or AssessmentLimits, optional
        Limits table; default the shipped one.

    Returns
    -------
    Path of the HTML file.
    """
    from .analysis.assessment import AssessmentLimits
    directory = Path(directory)
    runs = find_runs(directory)
    L = limits if isinstance(limits, AssessmentLimits) else AssessmentLimits.from_file(limits)
    names = [str(r.relative_to(directory)) if r != directory else r.name for r in runs]
    cases = [analyse_case(r, n, L) for r, n in zip(runs, names)]
    params = [_case_axes(r, directory) for r in runs]
    body = [f"<h1>Ride report: {html.escape(directory.name)}</h1>",
            f'<p class="note">Limits: <code>{html.escape(L.source)}</code>. The shipped table '
            "holds the ASTM F2291 / EN 13814 figures as practised, from secondary sources "
            "(Rohde 2024; Cargill 2019), not checked against the standards' text; the "
            "restraint areas are illustrative. Replace it with the edition you must apply.</p>"]
    if len(cases) > 1:
        rows, classes = [], []
        for c, pv in zip(cases, params):
            w = c.worst
            rows.append([_fmt(c.name), _fmt(pv or "-"),
                         "pass" if c.n_failed == 0 else f"FAIL ({c.n_failed})",
                         _fmt(w.rule if w else "-"), _fmt(w.seat if w else "-"),
                         _fmt(w.margin if w else None), _fmt(w.unit if w else ""),
                         _fmt(w.time if w else None, 4), _fmt(w.element if w else "-"),
                         _fmt(float(np.max(c.comfort.total_rms)))])
            classes.append(["", "", "pass" if c.n_failed == 0 else "fail"] + [""] * 7)
        body.append("<h2>Cases</h2>")
        body.append(_table("cases", ["case", "parameters", "result", "worst rule", "seat",
                                     "margin", "unit",
                                     "t [s]", "element", "max total rms [m/s^2]"], rows,
                           classes))
    for k, (c, pv) in enumerate(zip(cases, params)):
        prefix = f"case{k}." if len(cases) > 1 else ""
        body.append(f'<h2 data-case="{html.escape(c.name)}">Case {html.escape(c.name)}</h2>')
        if pv:
            body.append(f'<p class="note">Parameters: {html.escape(pv)}</p>')
        body.append(_case_html(c, prefix))
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<title>Ride report {html.escape(directory.name)}</title><style>{_CSS}</style>"
           "</head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    out = directory / "report.html" if out is None else Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(doc, encoding="utf-8")
    summary = {c.name: dict(failed=c.n_failed, worst=None if c.worst is None else dict(
        rule=c.worst.rule, seat=c.worst.seat, margin=c.worst.margin, unit=c.worst.unit))
        for c in cases}
    out.with_suffix(".json").write_text(json.dumps(summary, indent=2, default=str))
    return out

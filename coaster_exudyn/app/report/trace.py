"""The report's traceability and limits sections: package and Exudyn
versions, dates, the scenario, train, track and limits files by name with
SHA-256 content hashes (as read now and, when the run recorded them, as
recorded), and the limits table with its sources."""
from __future__ import annotations

import datetime as _dt
import html
from pathlib import Path

from ..records import sha256_file
from .markup import fmt, table


def _recorded_hash(meta: dict, summary: dict, kind: str):
    """The SHA-256 of an input file as the run (metadata) or its summary
    recorded it, or None."""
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
    """A file's modification time (UTC, to the minute), "-" when it is gone."""
    try:
        ts = Path(path).stat().st_mtime
    except OSError:
        return "-"
    return _dt.datetime.fromtimestamp(ts, _dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def trace_rows(scenarios, L, now) -> list:
    """Rows (item, value, SHA-256 now, SHA-256 recorded, agree) of the traceability table."""
    from ... import __version__
    from ...analysis.assessment import default_limits_path
    try:
        from importlib.metadata import version
        exu_now = version("exudyn")
    except Exception:                       # noqa: BLE001 - not installed: say so
        exu_now = "not installed"
    rows = []
    metas = [c.result.metadata for sc in scenarios for c in sc.cases]
    from ...revision import source_revision

    def named(version, revision):
        return f"{version} (git {revision})" if revision else str(version)
    runs_v = sorted({named(m.get("coaster_exudyn", "?"), m.get("coaster_exudyn_revision") or
                           ("not recorded" if "coaster_exudyn_revision" not in m else ""))
                     for m in metas})
    runs_e = sorted({str(m.get("exudyn", "?")) for m in metas})
    esc = html.escape
    rows.append(["coaster-exudyn", esc(f"run with {', '.join(runs_v)}; report by "
                                       f"{named(__version__, source_revision())}"),
                 "", "", ""])
    rows.append(["Exudyn", esc(f"run with {', '.join(runs_e)}; installed now {exu_now}"),
                 "", "", ""])
    py = sorted({f"Python {m.get('python', '?')}, NumPy {m.get('numpy', '?')}" for m in metas})
    rows.append(["Python, NumPy (run)", esc("; ".join(py)), "", "", ""])
    rows.append(["report written", now, "", "", ""])
    dates = sorted({_date(c.run_dir / "metadata.json") for sc in scenarios for c in sc.cases})
    rows.append(["runs saved", ", ".join(dates), "", "", ""])
    seen = set()

    def add(kind, label, path, recorded, differs="NO: the file changed since the run"):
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
            "yes" if recorded == now_h else differs)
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
    recorded = {_recorded_hash(sc.cases[0].result.metadata, sc.summary, "limits") for sc in scenarios}
    recorded.discard(None)
    add("limits", "the shipped practised table" if shipped else "the user's table",
        L.source or None, recorded.pop() if len(recorded) == 1 else None,
        # the run records the hash of its table, not its path: this may be another file
        "NO: not the table the run applied (another table given, or its file changed since)")
    return rows


def limits_html(L) -> str:
    """The limit curves by direction and the settings of each rule, with sources."""
    from ...analysis.assessment import MAX_DURATION_S
    rows = []
    for d in L.directions:
        pts = ", ".join(f"{T:g} s: {g:g}" for T, g in zip(d.durations_s, d.limits_g))
        rows.append([fmt(d.direction), fmt(getattr(d, "description", "") or "-"),
                     html.escape(pts), fmt(L.sources.get(d.direction) or "-")])
    parts = [f"<p>Duration limits [g] against event duration [s], linear between the points, "
             f"the last value held to {MAX_DURATION_S:g} s. Events shorter than "
             f"{L.min_duration_s:g} s are not assessed; traces low-passed at "
             f"{L.lowpass_hz:g} Hz ({L.lowpass_order} poles, "
             f"{'zero phase' if L.zero_phase else 'single pass'}), sliced every "
             f"{L.level_step_g:g} g.</p>",
             table("limits", ["direction", "meaning", "limit curve (duration: g)", "source"],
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
    parts.append(table("rule_settings", ["rule", "setting", "source"],
                       [[fmt(k), html.escape(v), fmt(L.sources.get(k) or "-")]
                        for k, v in rules]))
    return "\n".join(parts)

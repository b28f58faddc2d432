"""Figures of a study: each metric against each varied parameter."""
from __future__ import annotations

import math
import re
from pathlib import Path

from matplotlib.figure import Figure

from ..schema import is_numeric

_UNITS = (("_m_s2", "m/s^2"), ("_hz_g", "g"), ("_g", "g"), ("_n", "N"), ("_m", "m"),
          ("_j", "J"), ("_s", "s"))


def _unit(metric: str) -> str:
    if metric.endswith("_rel") or metric in ("verdict_passed", "findings_failed", "real_time_factor"):
        return "-"
    for suffix, unit in _UNITS:
        if metric.endswith(suffix):
            return unit
    return "-"


_COSTS = ("wall_time_s", "real_time_factor", "simulated_s")
"""The cost of a case, not a result of it: in the table, not plotted against
the parameters (the README walk: wall_time_s against mu0)."""

SPREAD_FLOOR = 0.01
"""A panel's y axis spans at least this fraction of its values' magnitude,
so that a spread of 0.04 % (the README walk: vib_rms_x over the creep
study) does not fill the panel as if the parameter mattered."""


def summary_metrics(names) -> list:
    """The metrics plotted: those not per car and not a case's cost (the
    table has all of them)."""
    return [m for m in names if not re.search(r"_car\d+", m) and m not in _COSTS]


def plot_metrics_vs_parameters(result, out_dir) -> list:
    """One PNG per parameter, one panel per summary metric, a line per contact case.

    Parameters
    ----------
    result : StudyResult
    out_dir : path

    Returns
    -------
    list of Path
        ``out_dir/<parameter>.png`` (:func:`figure_name`).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if not summary_metrics(result.metric_names):
        return []
    files = []
    for p in result.parameters:
        path = out / figure_name(p)
        parameter_figure(result, p).savefig(path, dpi=80)
        files.append(path)
    return files


def figure_name(parameter: str) -> str:
    """The file name of a parameter's figure: ``*`` as ``all``, characters
    other than letters, digits, ``_.-`` as ``_`` (``train.wheel_types.all.mu0.png``)."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", parameter.replace("*", "all")) + ".png"


def parameter_figure(result, p) -> Figure:
    """The figure of the summary metrics of ``result`` against parameter ``p``;
    the x label carries the parameter's unit (``result.units``) when known."""
    metrics = summary_metrics(result.metric_names)
    contacts = sorted({r["contact"] for r in result.rows})
    values = [r.get(p) for r in result.rows]
    numeric = is_numeric(values)
    labels = sorted({str(v) for v in values}) if not numeric else None
    ncol = 4
    nrow = math.ceil(len(metrics) / ncol)
    # a fixed grid: constrained layout took ~20 s per figure of 17 panels
    fig = Figure(figsize=(4.0 * ncol, 2.6 * nrow))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.08, top=0.92, wspace=0.45,
                        hspace=0.6)
    unit = result.units.get(p, "")
    colours = {c: f"C{k}" for k, c in enumerate(contacts)}
    shown = set()
    for ax, m in zip(axes.flat, metrics):
        ys = []
        for contact in contacts:
            rows = [r for r in result.rows if r["contact"] == contact
                    and isinstance(r.get(m), (int, float)) and math.isfinite(r[m])
                    and (not numeric or r.get(p) is not None)]
            if not rows:            # no point of this contact case: no legend entry for it
                continue
            x = [r[p] if numeric else labels.index(str(r[p])) for r in rows]
            y = [float(r[m]) for r in rows]
            ax.plot(x, y, "o", color=colours[contact], label=contact or "case", alpha=0.8)
            shown.add(contact)
            ys += y
        _floor_spread(ax, ys)
        ax.set_ylabel(f"{m} [{_unit(m)}]", fontsize=7)
        ax.set_xlabel(f"{p} {unit}" if unit else p, fontsize=7)
        # plain tick values: an offset made 1e-5 differences look large
        ax.ticklabel_format(axis="y", useOffset=False)
        if not numeric:
            ax.set_xticks(range(len(labels)), labels, fontsize=7)
        else:
            ax.ticklabel_format(axis="x", useOffset=False)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(metrics):]:
        ax.set_visible(False)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], ls="", marker="o", color=colours[c], label=c or "case")
               for c in contacts if c in shown]
    fig.legend(handles=handles, loc="upper right", fontsize=7, title="contact case",
               title_fontsize=7)
    fig.suptitle(f"{result.name}: metrics against {p}")
    return fig


def _floor_spread(ax, ys) -> None:
    """At least :data:`SPREAD_FLOOR` of the values' magnitude on the y axis."""
    if not ys:
        return
    lo, hi = min(ys), max(ys)
    span = SPREAD_FLOOR * max(abs(lo), abs(hi))
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - span, mid + span)

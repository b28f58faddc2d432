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


def summary_metrics(names) -> list:
    """The metrics plotted: those not per car (the table has all of them)."""
    return [m for m in names if not re.search(r"_car\d+", m)]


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
    for ax, m in zip(axes.flat, metrics):
        for contact in contacts:
            rows = [r for r in result.rows if r["contact"] == contact
                    and isinstance(r.get(m), (int, float))
                    and (not numeric or r.get(p) is not None)]
            x = [r[p] if numeric else labels.index(str(r[p])) for r in rows]
            y = [float(r[m]) for r in rows]
            ax.plot(x, y, "o", label=contact or "case", alpha=0.8)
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
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{result.name}: metrics against {p}")
    return fig

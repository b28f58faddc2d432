"""Which figures a run draws: the figure names and the sets ``--figures`` chooses.

Figures cost more than a short simulation (a 0.3 s case drew 11 figures in
12.9 s), so they are a choice: ``none`` (no figure, matplotlib not even
imported, and no report; the verdict, ``summary.json`` and the
``assessment.csv`` files, is written all the same), ``summary`` (the
scenario's ``analysis.figures``, by default :data:`SUMMARY_FIGURES`, the
report among them) or ``all`` (:data:`FIGURES`). ``run`` draws the
summary by default; ``study`` and ``decay-map`` draw no per-case figure
unless asked; ``plot DIR`` draws any set afterwards from the saved arrays.
A comma-separated list of names chooses exactly those.
"""
from __future__ import annotations

from ..errors import InputError

FIGURES = ("max_psd_vs_time", "max_psd_vs_frequency", "g_loads", "envelope", "spectrograms",
           "track", "ideal_ride", "real_vs_ideal", "wheel_forces", "energy_balance",
           "relative_vibration", "report", "animation")
"""Figure names of ``analysis.figures``.

``relative_vibration``: the vibration as real minus ideal acceleration and the
paper's high-pass method side by side (``vibration/``,
:func:`coaster_exudyn.plotting.vibration_plots.write_relative_vibration`);
``report``: the HTML report of the run (``real/report.html``); ``animation``:
a 50-frame GIF of the last contact case (``animation.gif``)."""

SUMMARY_FIGURES = ("ideal_ride", "real_vs_ideal", "wheel_forces", "max_psd_vs_time",
                   "max_psd_vs_frequency", "report")
"""What a ride engineer looks at first, the default of ``analysis.figures``:
the report to sign (``real/report.html``: the verdict at the top, every
assessment, the files traced), the whole ideal ride (speed and g-loads per
car over the lap), the real against the ideal g-loads of each car in the
window, the wheel forces by wheel group (lift-off, upstop contact) and the
vibration (a_rel, maximum PSD vs time and vs frequency, all cases side by
side). Seven figures and the report for a two-case scenario. The verdict
itself (``summary.json``, the ``assessment.csv`` files) is written whatever
the figures, also with ``none``."""

FIGURE_SETS = ("none", "summary", "all")
"""The choices of ``--figures`` (or a comma-separated list of names)."""

FIGURE_CHOICE_HELP = ("none | summary | all, or a comma-separated list of figure names "
                      f"({', '.join(FIGURES)}); summary: the scenario's analysis.figures, "
                      f"by default {', '.join(SUMMARY_FIGURES)}; none: no figure and no "
                      "report (real/report.html), the verdict (summary.json, "
                      "assessment.csv) is still written")


def figure_names(choice, summary) -> tuple:
    """The figure names of a ``--figures`` choice.

    Parameters
    ----------
    choice : str, sequence of str or None
        ``"none"``, ``"summary"``, ``"all"``, a comma-separated list of
        names or a sequence of names; None keeps ``summary``.
    summary : sequence of str
        The scenario's own list (``analysis.figures``).

    Raises
    ------
    InputError
        An unknown name (where ``--figures``).
    """
    if choice is None or choice == "summary":
        return tuple(summary)
    if not isinstance(choice, str):          # names already chosen (a study's case spec)
        choice = ",".join(choice) or "none"
    if choice == "none":
        return ()
    if choice == "all":
        return FIGURES
    names = tuple(n.strip() for n in str(choice).split(",") if n.strip())
    bad = [n for n in names if n not in FIGURES]
    if bad or not names:
        raise InputError(f"unknown figure name(s) {bad or [choice]}; give one of "
                         f"{', '.join(FIGURE_SETS)} or names from {', '.join(FIGURES)}",
                         where="--figures")
    return names

"""Fixed figure layouts: margins in inches.

A constrained or tight layout measures the extent of every text of a figure
at each draw, about a third of a many-panel figure's time (a 12-panel wheel
force figure of a 0.3 s run); the figures drawn for every case use fixed
margins instead, sized for their titles and the element names on top
(:mod:`.elements`).
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path


def fixed_layout(fig, *, top, bottom=0.55, left=0.85, right=0.15, hspace=0.25, wspace=0.3):
    """Set the subplot margins of ``fig`` from inches (``hspace``/``wspace``
    as fractions of the mean panel height/width, as matplotlib's)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1.0 - right / w, bottom=bottom / h,
                        top=1.0 - top / h, hspace=hspace, wspace=wspace)


CHAR_EM = 0.62
"""The widest character of the default sans-serif, in em: the estimate of a
text's width without a renderer (no layout engine measures it)."""

LINE_EM = 1.25
"""A line of text's height, in em."""

NAME_PT = 7.0
"""Font size of the element names along the top axis [pt]."""


def text_width_pt(text, fontsize=NAME_PT) -> float:
    """Estimated width of ``text`` at ``fontsize`` [pt] (at most; :data:`CHAR_EM`)."""
    return CHAR_EM * fontsize * len(text)


def top_margin(named, titled=False, suptitle=True) -> float:
    """Inches above the top panels for the suptitle, a panel title and the
    element names ``named`` (the spans :func:`.elements.label_elements`
    drew, (name, start, end) each; upright when there are more than six, as
    tall as the longest name, :func:`text_width_pt`)."""
    names = 0.0
    if named:
        longest = max(text_width_pt(n) for n, _, _ in named)
        names = max(1.1, 0.26 + longest / 72.0) if len(named) > 6 else 0.5
    return (0.45 if suptitle else 0.1) + (0.3 if titled else 0.0) + names


_recorders: list = []
"""The lists of :func:`files_written` blocks open in this process (innermost last)."""


@contextmanager
def files_written():
    """``with files_written() as paths:``: ``paths`` collects every file that
    :func:`written_whole` completes inside the block, in this process (the
    drawing process lists a job's figures with it, also of a job cut short)."""
    paths = []
    _recorders.append(paths)
    try:
        yield paths
    finally:
        _recorders.remove(paths)


@contextmanager
def written_whole(path):
    """``with written_whole(path) as tmp: write tmp``: the file appears under
    ``path`` only when complete (written to ``NAME.part.EXT`` beside it, then
    renamed; removed when the writing fails or is interrupted, e.g. by the
    end of the drawing process). Yields the temporary path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.stem}.part{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
        for paths in _recorders:
            paths.append(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def save_figure(fig, path, dpi) -> Path:
    """Write ``fig`` to ``path`` (format from its suffix), whole or not at all
    (:func:`written_whole`); returns the path."""
    with written_whole(path) as tmp:
        fig.savefig(tmp, dpi=dpi)
    return Path(path)

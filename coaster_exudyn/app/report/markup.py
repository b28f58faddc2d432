"""The report's HTML pieces: the page's style sheet, number cells, tables,
the verdict box and figures embedded as PNG data.

The page is built with f-strings and :func:`html.escape` (no template
engine: one page, no inheritance or loops a template would make clearer,
and no dependency to add). Elements carry ``data-figure`` / ``data-table``
attributes naming what they are, for tests and for tools that read the report.
"""
from __future__ import annotations

import base64
import html
import math

import numpy as np

CSS = """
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
"""The page's style sheet (inside its ``<style>``: the file stands alone)."""


def img(fig, key, alt=None) -> str:
    """A matplotlib figure as an ``<img>`` with its PNG inline (base64), named
    ``data-figure=key``."""
    from ...plotting.seat_plots import png_bytes
    data = base64.b64encode(png_bytes(fig)).decode("ascii")
    return f'<img data-figure="{html.escape(key)}" alt="{html.escape(alt or key)}" ' \
           f'src="data:image/png;base64,{data}">'


def fmt(x, digits=3) -> str:
    """A table cell: text escaped, a number to ``digits`` significant digits,
    "-" for None or a non-finite float."""
    if isinstance(x, str):
        return html.escape(x)
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def num(x, decimals) -> str:
    """A number cell to ``decimals`` decimals, "-" for None or nan."""
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.{decimals}f}"


def table(key, header, rows, classes=None) -> str:
    """A ``<table data-table=key>``: escaped header texts, cells as given (HTML),
    ``classes`` per row and cell ("" for none)."""
    out = [f'<table data-table="{html.escape(key)}"><tr>'
           + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"]
    for r, row in enumerate(rows):
        cls = classes[r] if classes else [""] * len(row)
        out.append("<tr>" + "".join(
            f'<td class="{c}">{v}</td>' if c else f"<td>{v}</td>" for v, c in zip(row, cls))
                   + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def verdict_box(v, title_note="", extra=()) -> str:
    """The box of a :class:`~coaster_exudyn.analysis.verdict.Verdict`: its
    status large, its one line, its reasons and the ``extra`` notes listed."""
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

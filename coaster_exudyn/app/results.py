"""Study results: one row per (study case, contact case), as CSV and netCDF.

``collect`` reads every case's ``case.json`` and writes into the study
directory ``results.csv`` (one row per case and contact case: index, key,
status, verdict, error, the parameters, the metrics of :mod:`.metrics`),
``results.nc`` (an xarray Dataset, dimension ``case``, the parameters,
contact case and status as coordinates, one variable per metric; netCDF3
through scipy) and ``failed.txt`` (the failed cases with their errors; not
the interrupted ones or those not run, which the next start runs).
Plots of each metric against each parameter are written by
:func:`coaster_exudyn.plotting.study_plots.plot_metrics_vs_parameters`.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..schema import is_numeric


@dataclass
class StudyResult:
    """The table of a study.

    Attributes
    ----------
    name : str
    parameters : list of str
        Varied dotted keys.
    rows : list of dict
        One per (case, contact case): ``case``, ``key``, ``contact``,
        ``status``, ``verdict`` (the case's one verdict: "pass", "FAIL",
        "stalled", "failed", "" when not judged; its numbers are the metrics
        ``verdict_passed``, ``worst_margin_rel``, ``findings_failed``),
        ``error``, the parameters, the metrics.
    failed : list of dict
        ``index``, ``key``, ``status``, ``error`` of every case that failed
        (not done, not interrupted).
    interrupted : list of dict
        The same of every case interrupted or not run (a stopped study;
        the next start runs them).
    directory : str
    units : dict
        Parameter -> its unit (``"[m/s]"``, :func:`coaster_exudyn.app.study.parameter_unit`;
        "" where none is known).
    verdicts : list of dict
        Per row with a verdict: ``case``, ``key``, ``contact`` and its
        ``verdict`` (:meth:`coaster_exudyn.analysis.verdict.Verdict.to_dict`).
    """

    name: str
    parameters: list
    rows: list = field(default_factory=list)
    failed: list = field(default_factory=list)
    directory: str = ""
    interrupted: list = field(default_factory=list)
    units: dict = field(default_factory=dict)
    verdicts: list = field(default_factory=list)

    @property
    def metric_names(self) -> list:
        names = []
        skip = {"case", "key", "contact", "status", "verdict", "error", *self.parameters}
        for r in self.rows:
            names += [k for k in r if k not in skip and k not in names]
        return names

    def to_csv(self, path) -> Path:
        path = Path(path)
        cols = ["case", "key", "contact", "status", "verdict", "error", *self.parameters,
                *self.metric_names]
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
            w.writeheader()
            for r in self.rows:
                w.writerow({k: _cell(r.get(k, "")) for k in cols})
        return path

    def to_dataset(self):
        """xarray Dataset: dimension ``case``, parameters as coordinates."""
        import numpy as np
        import xarray as xr
        coords = {"case": ("case", np.array([r["case"] for r in self.rows], int)),
                  "key": ("case", np.array([r["key"] for r in self.rows], str)),
                  "contact": ("case", np.array([r["contact"] for r in self.rows], str)),
                  "status": ("case", np.array([r["status"] for r in self.rows], str)),
                  "verdict": ("case", np.array([r.get("verdict", "") for r in self.rows], str))}
        for p in self.parameters:
            vals = [r.get(p) for r in self.rows]
            if is_numeric(vals):                       # a case without this key: nan
                arr = np.array([math.nan if v is None else v for v in vals], float)
            else:
                arr = np.array([str(v) for v in vals], str)
            coords[_var(p)] = ("case", arr)
        data = {_var(m): ("case", np.array([_num(r.get(m)) for r in self.rows], float))
                for m in self.metric_names}
        ds = xr.Dataset(data, coords=coords, attrs=dict(study=self.name,
                                                        parameters=", ".join(self.parameters)))
        for p in self.parameters:
            ds[_var(p)].attrs["dotted_key"] = p
        return ds

    def to_netcdf(self, path) -> Path:
        """Write :meth:`to_dataset` as netCDF3 (64-bit offsets) through scipy.

        The same bytes as ``Dataset.to_netcdf(path, engine="scipy")``, but
        written through the scipy store without a write lock (one writer):
        the lock lookup imports ``distributed`` (about 1 s, measured with
        ``python -X importtime``), a large part of a short study's table time.
        """
        from xarray.backends import ScipyDataStore
        path = Path(path)
        store = ScipyDataStore(str(path), mode="w", format="NETCDF3_64BIT", lock=False)
        try:
            self.to_dataset().dump_to_store(store)
        finally:
            store.close()
        return path


def _cell(v):
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, dict)):
        return str(v)
    return v


def _num(v):
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    return math.nan


def _var(name: str) -> str:
    """A netCDF-safe variable name for a dotted key (``*`` -> ``all``)."""
    s = name.replace("*", "all")
    s = re.sub(r"[^A-Za-z0-9_.]", "_", s)
    return s if s[:1].isalpha() or s[:1] == "_" else f"p_{s}"


def _verdicts(directory) -> dict:
    """Contact case -> its verdict dict, from the case's ``summary.json``
    (written by the scenario run; {} when there is none)."""
    import json
    try:
        data = json.loads((Path(directory) / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    return {k: c.get("verdict") or {} for k, c in (data.get("cases") or {}).items()}


def verdict(result: StudyResult):
    """The study's one :class:`~coaster_exudyn.analysis.verdict.Verdict`:
    the gravest of its cases' (a failed or not-run case counts as failed)."""
    from ..analysis.verdict import Verdict, combine
    vs = []
    for r in result.verdicts:
        v = Verdict.from_dict(r["verdict"])
        label = f"case {r['case']} {r['contact']}".rstrip()
        vs.append(Verdict(v.passed, v.status, v.worst, v.n_failed,
                          tuple(f"case {r['case']}: {x}" for x in v.reasons),
                          f"{label}, {v.worst_label}" if v.worst_label else label))
    judged = {r["case"] for r in result.verdicts}
    for f in result.failed:
        if f["index"] in judged:
            continue
        vs.append(Verdict(False, "failed", None, 0,
                          (f"case {f['index']} ({f['key']}): {f['status']}: {f['error']}",)))
    return combine(vs)


def collect(study, specs, out_dir, contact_of=lambda spec: "") -> StudyResult:
    """Gather every case's record into the study table and write it (see module doc).

    ``contact_of(spec)``: the contact case a row of a case without a record
    of its cases stands for ("" for a scenario's; a stability study's is its
    one contact case)."""
    from .records import DONE, INTERRUPTED, read_case
    from .study import parameter_unit
    out = Path(out_dir)
    res = StudyResult(name=study.name, parameters=study.parameter_names, directory=str(out),
                      units={p: parameter_unit(p) for p in study.parameter_names})
    for spec in specs:
        rec = read_case(spec.directory) or dict(status="missing", error="not run", cases={})
        status = rec.get("status", "missing")
        if status != DONE:
            (res.interrupted if status in (INTERRUPTED, "missing") else res.failed).append(
                dict(index=spec.index, key=spec.key, status=status, error=rec.get("error", "")))
        cases = rec.get("cases") or {contact_of(spec): {}}
        judged = _verdicts(spec.directory)
        for contact, c in cases.items():
            v = judged.get(contact, {})
            row = dict(case=spec.index, key=spec.key, contact=contact,
                       status=c.get("status", status) if status == DONE else status,
                       verdict=v.get("status", ""), error=rec.get("error", ""))
            if v:
                res.verdicts.append(dict(case=spec.index, key=spec.key, contact=contact,
                                         verdict=v))
            row.update({p: spec.axes.get(p, spec.parameters.get(p)) for p in res.parameters})
            # a metric saved as null (no value: coaster_exudyn.jsonfile) is NaN
            row.update({k: math.nan if m is None else m
                        for k, m in c.get("metrics", {}).items()})
            if status != DONE and row["verdict"] == "pass":
                # a case not done does not pass, whatever a contact case of it
                # judged before the stop (the README walk: a row "interrupted"
                # and "pass" at once); a stall or a FAIL stays what it is
                row["verdict"] = "failed"
                for k in ("verdict_passed", "window_verdict_passed"):
                    if k in row:
                        row[k] = 0.0
            res.rows.append(row)
    res.to_csv(out / "results.csv")
    res.to_netcdf(out / "results.nc")
    lines = [f"case {f['index']} ({f['key']}): {f['status']}: {f['error']}" for f in res.failed]
    (out / "failed.txt").write_text("\n".join(lines) + ("\n" if lines else ""))
    return res

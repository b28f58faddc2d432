"""One band RMS everywhere: the study metric (summary.json, the study
table), the vibration analysis (band_rms.csv, its figures) and the report's
table give the same numbers for the same record."""
from __future__ import annotations

import csv

import numpy as np

from coaster_exudyn.analysis import vibration as vib
from coaster_exudyn.app.metrics import AXES, case_metrics
from coaster_exudyn.real.results import RideResult
from coaster_exudyn.app.report import BANDS_HZ, seat_vibration


def _result():
    """Three cars, a run's time grid (first output step 3 ms, then 2 ms: not
    uniform, so every consumer resamples), a_rel of sines off the record's
    bins plus noise, a start step like a real run's; seats = the cars."""
    t = np.concatenate([[0.0], 0.003 + 0.002 * np.arange(6000)])
    n, nc = t.size, 3
    rng = np.random.default_rng(12)
    ideal = np.zeros((n, nc, 3))
    ideal[:, :, 2] = 1.0 + 0.2 * np.sin(2 * np.pi * 0.3 * t)[:, None]
    rel = 1e-3 * rng.normal(size=(n, nc, 3))
    for c, f0 in enumerate((1.7, 9.2, 33.3)):
        rel[:, c, 1] += 2e-3 * (c + 1) * np.sin(2 * np.pi * f0 * t + c)
        rel[:, c, 2] += 3e-3 * np.cos(2 * np.pi * (f0 + 0.4) * t)
    rel[1:, :, 2] += 4e-3                                   # the start step
    real = ideal + rel
    z = np.zeros(n)
    return RideResult(t=t, s_z=10.0 * t, v=z + 10.0, car_acc=real, car_acc_ideal=ideal,
                      wheel_diag=np.zeros((n, 1, 14)), kinetic=z + 1.0, potential=z,
                      elastic=z, dissipated=z, drive_work=z, drive_force=z,
                      constraint_residual=z, wheel_labels=[(1, "left", "running", "front")],
                      seat_names=[f"car{c + 1}.cm" for c in range(nc)], seat_acc=real.copy(),
                      seat_acc_ideal=ideal.copy())


def test_summary_csv_and_report_give_the_same_band_rms(tmp_path):
    r = _result()
    bands = tuple((f"{lo:g}-{hi:g} Hz", lo, hi) for lo, hi in BANDS_HZ)
    # band_rms.csv (written by the scenario's vibration analysis)
    res = vib.RelativeVibration.from_result(r, bands=bands)
    res.to_csv(tmp_path)
    with (tmp_path / "band_rms.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 * 3 * 3
    table = np.empty((3, 3, 3))                             # (band, car, axis)
    for row in rows:
        b = [nm for nm, _, _ in bands].index(row["band"])
        table[b, int(row["car"]) - 1, AXES.index(row["axis"])] = float(row["rms_g"])
    assert np.all(table > 1e-4)
    np.testing.assert_allclose(table, res.band_rms, rtol=1e-8)        # the CSV's 9 digits
    # the report's table: per seat (here the cars' CM), axis, band
    _, _, rep = seat_vibration(r.t, r.seat_acc, r.seat_acc_ideal)
    np.testing.assert_allclose(np.moveaxis(rep, -1, 0), res.band_rms, rtol=1e-14)
    # summary.json / the study table: the largest over the cars
    m = case_metrics(r, bands_hz=BANDS_HZ)
    got = np.array([[m[f"vib_rms_{ax}_{lo:g}_{hi:g}hz_g"] for ax in AXES]
                    for lo, hi in BANDS_HZ])
    np.testing.assert_allclose(got, res.band_rms.max(axis=1), rtol=1e-14)

"""Does creep change the train's vibration? One ride section, two cases.

Runs the real system over a section of the demo track (default: the paper's
window s_z 117 -> 525 m, default train, front-axle pitch joint) with normal
contact only and with creep (Polach parameters of the train file, or the
given ones for all wheel types), and prints as JSON, for every car and axis
(x, y, z):

- the primary signal a_rel = car_acc - car_acc_ideal (the vibration; the
  rigid ride removed exactly): band RMS [g] of each case in half-open bands
  [lo, hi) (default 0.5-5, 5-20, 20-80 Hz, plus 5-40 Hz, the band this
  script used to report) and the ratio creep / normal per band;
- for comparison the paper's method, the 0.5 Hz high-passed car_acc: the
  ratio creep / normal of the peak of the max-PSD-vs-time curve (Fig. 4
  maximum) and of the band RMS.

Half-open bands: a bin at 5 Hz belongs to [5, 20), never to [0.5, 5); the
earlier "> 5 Hz" band counted the 5 Hz bin, which held 24-39 % of its value
(rigid-ride leakage of the high pass).

Usage: ``python scripts/creep_sensitivity.py [--mu0 0.6 --kA 1.0 --kS 0.4]
[--s-from 117 --s-to 525] [--out DIR]`` (wet steel: 0.3 0.3 0.1). With
``--out`` the CSV tables and figures of
:func:`coaster_exudyn.plotting.vibration_plots.write_relative_vibration`
are written there too.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]

BANDS = (("0.5-5 Hz", 0.5, 5.0), ("5-20 Hz", 5.0, 20.0), ("20-80 Hz", 20.0, 80.0),
         ("5-40 Hz", 5.0, 40.0))


def _creep_train(train, change):
    """The train with the given Polach parameters on every wheel type, each
    checked by PolachParameters (kS <= kA <= 1, mu0 > 0)."""
    from coaster_exudyn.contact.polach import PolachParameters
    from coaster_exudyn.errors import InputError
    types = {}
    for name, w in train.wheel_types.items():
        w2 = dataclasses.replace(w, **change)
        try:
            PolachParameters(mu0=w2.mu0, A=w2.A, B=w2.B, kA=w2.kA, kS=w2.kS)
        except InputError as exc:
            key = str(exc.where).rsplit(".", 1)[-1]
            raise InputError(f"--{key}: {exc.detail}", source="command line",
                             where=f"wheel_types.{name}.{key}") from None
        types[name] = w2
    return dataclasses.replace(train, wheel_types=types)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mu0", type=float, default=None)
    p.add_argument("--kA", type=float, default=None)
    p.add_argument("--kS", type=float, default=None)
    p.add_argument("--s-from", type=float, default=117.0, help="section start s_z [m]")
    p.add_argument("--s-to", type=float, default=525.0, help="section end s_z [m]")
    p.add_argument("--track", type=Path, default=ROOT / "tracks" / "demo.toml")
    p.add_argument("--train", type=Path, default=ROOT / "models" / "default.toml")
    p.add_argument("--window-s", type=float, default=1.0,
                   help="spectrogram / Welch window [s] (at most the run's length)")
    p.add_argument("--out", type=Path, default=None, help="also write CSV and figures here")
    args = p.parse_args(argv)
    from coaster_exudyn.analysis.vibration import AXES, RelativeVibration, car_stations
    from coaster_exudyn.errors import CoasterError
    from coaster_exudyn.ideal.dynamics import simulate_ride
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train

    try:
        track = Track.from_file(args.track)
        train = Train.from_file(args.train)
        change = {k: v for k, v in (("mu0", args.mu0), ("kA", args.kA), ("kS", args.kS))
                  if v is not None}
        creep_train = _creep_train(train, change)
    except CoasterError as exc:
        print(f"creep_sensitivity: error: {exc}", file=sys.stderr)
        return 2
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
    t0, t1 = np.interp([args.s_from, args.s_to], ride.s_z, ride.t)
    runs, rel, hp = {}, {}, {}
    for name, tangential, model in (("normal", False, train), ("creep", True, creep_train)):
        r = simulate(track, model, ride=ride, t_start=float(t0), duration=float(t1 - t0),
                     tangential=tangential, progress=False,
                     options=RealOptions(front_axle_bogie_pitch=True))
        runs[name] = r
        st = car_stations(r, track, train)
        window_s = min(args.window_s, float(r.t[-1] - r.t[0]))
        rel[name] = RelativeVibration.from_result(r, track, train=train, bands=BANDS,
                                                  stations=st, window_s=window_s)
        hp[name] = RelativeVibration.from_result(r, track, train=train, bands=BANDS,
                                                 stations=st, window_s=window_s,
                                                 method="paper_highpass")

    def ratio(a, b):
        return np.round(np.where(b > 0, a / np.where(b > 0, b, 1.0), np.nan), 3).tolist()

    def per_band(values):
        return {nm: np.asarray(values[i]).tolist() for i, (nm, _, _) in enumerate(BANDS)}

    out = dict(
        polach_change=change, s_from_m=args.s_from, s_to_m=args.s_to,
        layout="[car][axis], cars 1..n, axes " + ",".join(AXES),
        band_edges="half-open [lo, hi) Hz",
        a_rel_band_rms_g={c: per_band(np.round(rel[c].band_rms, 6)) for c in rel},
        a_rel_ratio_creep_over_normal={
            nm: ratio(rel["creep"].band_rms[i], rel["normal"].band_rms[i])
            for i, (nm, _, _) in enumerate(BANDS)},
        a_rel_largest_element={
            c: {nm: [[rel[c].largest_element(nm, car + 1, ax)[0] for ax in AXES]
                     for car in range(rel[c].n_cars)] for nm, _, _ in BANDS} for c in rel},
        paper_highpass_peak_ratio=ratio(hp["creep"].max_psd_vs_time.max(axis=2),
                                        hp["normal"].max_psd_vs_time.max(axis=2)),
        paper_highpass_band_ratio={
            nm: ratio(hp["creep"].band_rms[i], hp["normal"].band_rms[i])
            for i, (nm, _, _) in enumerate(BANDS)},
        partial={c: bool(r.partial) for c, r in runs.items()})
    # one key per line, valid JSON
    print("{\n" + ",\n".join(f" {json.dumps(k)}: {json.dumps(v)}" for k, v in out.items())
          + "\n}")
    if args.out is not None:
        from coaster_exudyn.plotting.vibration_plots import write_relative_vibration
        files = write_relative_vibration(runs, track, args.out, train=train, bands=BANDS,
                                         window_s=window_s)
        print(f"wrote {len(files)} files under {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

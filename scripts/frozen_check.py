"""The frozen map's positive real eigenvalues checked in the time domain.

Usage: ``python scripts/frozen_check.py [--s-from 200] [--s-to 330] [--step 2]
[--cases normal,tangential] [--out out/frozen_check] [--quick]``.

The frozen-configuration map (:func:`coaster_exudyn.real.linearize.stability_along_track`,
``scripts/stability_map.py``) linearizes the real system held at a station
with the ride's speed. In the demo track's turnaround transitions it gives
positive real eigenvalues (a divergence of the frozen system) where the
decay map, whose fit seeks oscillations only, cannot look. This script

1. scans the frozen map every ``--step`` m from ``--s-from`` to ``--s-to``
   (the default train, each case in ``--cases``) and keeps the stations
   whose largest eigenvalue is real and positive;
2. names the mode there: the body holding most of its kinetic energy
   (q^H M q of its coordinates, from the mode's shape on Exudyn's mass
   matrix) and its largest motions (:func:`coaster_exudyn.stability.steady.describe_shape`);
3. rides through that station: a baseline and three runs with a half-sine
   torque pulse (``--torque`` N m peak, 20 ms) on that body about the track
   frame's axes at the station (t, b, n: together every rotation), each
   ``simulate()`` from 0.3 s before the front axle reaches the station for
   1.5 s, the ideal ride of ``scripts/stability_map.py``;
4. measures the response of the body's wheels (for a bogie the car's wheels
   on its side, else all the car's): the RMS of their penetration change
   (pulse minus baseline) in 0.1 s windows from 0.05 s after the pulse, and
   the slope of its logarithm [1/s], the time domain's growth rate. A
   divergence the ride shares would make the slope positive, at least
   while the train is in the region (a few tenths of a second).

Prints one line per station and pulse and writes ``frozen_check.csv``.
``--quick``: one station (306 m, creep; the plumbing only).
"""
from __future__ import annotations

import argparse
import csv
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
PRE, DURATION, PULSE = 0.3, 1.5, 0.02          # [s]
WINDOWS = np.arange(PRE + 0.05, PRE + 1.15, 0.1)   # starts of the 0.1 s windows [s]
AXES = ("t", "b", "n")


def dominant_body(lin, shape):
    """(body, share of the mode's kinetic energy) of the body holding most of it."""
    mq = lin.M_full @ shape
    energy = {b: float(np.real(np.vdot(shape[list(i)], mq[list(i)])))
              for b, i in lin.coordinates.items() if b != "spin"}
    total = sum(energy.values()) + float(np.real(np.vdot(
        shape[list(lin.coordinates["spin"])], mq[list(lin.coordinates["spin"])])))
    body = max(energy, key=energy.get)
    return body, energy[body] / total


def body_wheels(labels, body):
    """Indices of the wheels that carry ``body`` (``carN``, ``carN.bogie_side``, ``front_axle``)."""
    car, _, bogie = body.partition(".bogie_")
    n = 1 if car == "front_axle" else int(car[3:])
    return [i for i, lab in enumerate(labels)
            if int(lab[0]) == n and (not bogie or lab[1] == bogie)]


def response_slope(base, pert, wheels):
    """RMS [m] of the wheels' penetration change per window and its log slope [1/s]."""
    from coaster_exudyn.contact import kernel as ck
    d = pert.wheel_diag[:, wheels, ck.D_DELTA] - base.wheel_diag[:, wheels, ck.D_DELTA]
    t = base.t
    rms = np.array([np.sqrt(np.mean(d[(t >= a) & (t < a + 0.1)] ** 2)) for a in WINDOWS])
    return rms, float(np.polyfit(WINDOWS, np.log(rms), 1)[0])


def scan(track, train, ride, stations, tangential):
    """The stations of ``stations`` whose largest frozen eigenvalue is real and
    positive: [(s, lambda, body, share, label)]."""
    from coaster_exudyn.real.linearize import stability_along_track
    from coaster_exudyn.stability.steady import describe_shape, shape_label
    details = []
    stability_along_track(track, train, ride, stations, tangential=tangential, details=details)
    out = []
    for s, lin in zip(stations, details):
        lam, shapes = lin.modes()
        k = int(np.argmax(lam.real))
        if lam[k].real > 0.0 and abs(lam[k].imag) < 1e-9 * max(1.0, abs(lam[k])):
            body, share = dominant_body(lin, shapes[:, k])
            label = shape_label(describe_shape(shapes[:, k], lin.coordinates))
            out.append((float(s), float(lam[k].real), body, share, label))
    return out


def ride_through(track, train, ride, s, body, torque, tangential):
    """Baseline and the three torque pulses at ``s``: [(axis, rms, slope)]."""
    from coaster_exudyn.excitation.impulse import Impulse
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    t_start = float(np.interp(s, ride.s_z, ride.t)) - PRE
    opts = RealOptions(tangential=tangential)
    kw = dict(ride=ride, t_start=t_start, duration=DURATION, options=opts, progress=False)
    base = simulate(track, train, **kw)
    wheels = body_wheels(base.wheel_labels, body)
    frame = np.asarray(track.frame(s), float)
    rows = []
    for j, axis in enumerate(AXES):
        pulse = Impulse(body=body, s_position=s, duration=PULSE,
                        torque=tuple(float(x) for x in torque * frame[:, j]))
        pert = simulate(track, train, impulses=[pulse], **kw)
        rms, slope = response_slope(base, pert, wheels)
        rows.append((axis, rms, slope))
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--track", type=Path, default=ROOT / "tracks" / "demo.toml")
    p.add_argument("--train", type=Path, default=ROOT / "models" / "default.toml")
    p.add_argument("--s-from", type=float, default=200.0, help="first station [m]")
    p.add_argument("--s-to", type=float, default=330.0, help="last station [m]")
    p.add_argument("--step", type=float, default=2.0, help="station spacing [m]")
    p.add_argument("--cases", default="normal,tangential",
                   help="comma list of normal,tangential (creep forces off / on)")
    p.add_argument("--torque", type=float, default=200.0, help="pulse peak [N m]")
    p.add_argument("--out", type=Path, default=Path("out/frozen_check"), help="output directory")
    p.add_argument("--quick", action="store_true", help="one station (306 m, creep)")
    args = p.parse_args(argv)
    if args.quick:
        args.s_from, args.s_to, args.step, args.cases = 306.0, 306.0, 1.0, "tangential"
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    if not cases or any(c not in ("normal", "tangential") for c in cases) or args.step <= 0:
        print(f"frozen_check: error: --cases from normal,tangential (got {args.cases!r}), "
              f"--step > 0", file=sys.stderr)
        return 2
    from coaster_exudyn.ideal.dynamics import simulate_ride
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train
    track, train = Track.from_file(args.track), Train.from_file(args.train)
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
    stations = np.arange(args.s_from, args.s_to + 0.5 * args.step, args.step)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for case in cases:
        found = scan(track, train, ride, stations, case == "tangential")
        print(f"{case}: {len(found)} of {len(stations)} stations with a positive real "
              f"eigenvalue in {args.s_from:g}-{args.s_to:g} m", flush=True)
        for s, lam, body, share, label in found:
            for axis, rms, slope in ride_through(track, train, ride, s, body, args.torque,
                                                 case == "tangential"):
                print(f"  s = {s:6.1f} m: frozen {lam:+.3f} 1/s ({body}, {share:.2f} of the "
                      f"mode's kinetic energy; {label}); ride, torque about {axis}: "
                      f"{rms[0] * 1e6:.2f} -> {rms[-1] * 1e6:.3f} um, {slope:+.2f} 1/s",
                      flush=True)
                rows.append([case, f"{s:g}", f"{lam:.6g}", body, f"{share:.4g}", label, axis,
                             f"{slope:.6g}"] + [f"{x:.6g}" for x in rms])
    path = args.out / "frozen_check.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "s_m", "frozen_lambda_1_s", "body", "energy_share", "shape",
                    "torque_axis", "ride_slope_1_s"]
                   + [f"rms_m_{a - PRE:.2f}s" for a in WINDOWS])
        w.writerows(rows)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The frozen map's positive real eigenvalues, and the ride through them.

Usage: ``python scripts/frozen_check.py [--s-from 200] [--s-to 330] [--step 0.5]
[--cases normal,tangential] [--out out/frozen_check] [--quick]``.

The frozen-configuration map (:func:`coaster_exudyn.real.linearize.stability_along_track`,
``scripts/stability_map.py``) linearizes the real system held at a station
with the ride's speed. In the demo track's turnaround transitions it gives
positive real eigenvalues (a divergence of the frozen system) where the
decay map, whose fit seeks oscillations only, cannot look. This script

1. scans the frozen map every ``--step`` m of the front axle's station
   from ``--s-from`` to ``--s-to`` (the default train, each case in
   ``--cases``) and keeps the stations whose largest eigenvalue is real and
   positive;
2. names the mode there: the body holding most of its kinetic energy
   (q^H M q of its coordinates, from the mode's shape on Exudyn's mass
   matrix) and its largest motions (:func:`coaster_exudyn.stability.steady.describe_shape`),
   and groups consecutive stations of the same body into its *zone*: how
   long the body is in it at the ride's speed (``residence``, the zone's
   length plus one step over v) and the growth the largest rate there
   could give in that time, exp(lambda residence) (``bound``);
3. rides into each zone: a baseline and three runs with a half-sine torque
   pulse (``--torque`` N m peak, 20 ms) on that body about its own axes
   (x, y, z of its ideal orientation: roll, pitch, yaw) when the front axle
   reaches the zone's first station, each ``simulate()`` from 0.3 s before
   for 1.5 s, the ideal ride of ``scripts/stability_map.py``;
4. measures the response of the body's wheels (for a bogie the car's wheels
   on its side, else all the car's): the RMS of their penetration change
   (pulse minus baseline) in 0.05 s windows from 0.025 s after the pulse's
   end, for 0.5 s (the transition and the straight after it); ``growth``
   is the largest ratio of a later window to the first, ``slope`` the slope
   of the RMS's logarithm over the 0.5 s [1/s].

What it can tell: a divergence that lasts would make the slope positive.
What it cannot: a real divergence at the frozen rate during the body's
stay in its zone, at most ``bound``, is hidden by the pulse's own
transients decaying; so the rides cannot tell a frozen-state artefact
from a brief real divergence, only that either is harmless.

Prints one line per zone and pulse and writes ``frozen_check.csv``.
``--quick``: stations 305-307 m with creep (the plumbing only).
"""
from __future__ import annotations

import csv
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _stationargs import station_parser  # noqa: E402

PRE, DURATION, PULSE = 0.3, 1.5, 0.02          # [s]
WINDOW = 0.05                                   # [s]
WINDOWS = PRE + PULSE + 0.025 + WINDOW * np.arange(10)   # window starts [s], 0.5 s
AXES = ("x", "y", "z")


def dominant_body(lin, shape):
    """(body, share of the mode's kinetic energy) of the body holding most of it."""
    mq = lin.M_full @ shape

    def energy(idx):
        idx = list(idx)
        return float(np.real(np.vdot(shape[idx], mq[idx])))
    bodies = {b: energy(i) for b, i in lin.coordinates.items() if b != "spin"}
    total = sum(bodies.values()) + energy(lin.coordinates["spin"])
    body = max(bodies, key=bodies.get)
    return body, bodies[body] / total


def body_wheels(labels, body):
    """Indices of the wheels that carry ``body`` (``carN``, ``carN.bogie_side``,
    ``front_axle``: the wheel labels' car 0)."""
    car, _, bogie = body.partition(".bogie_")
    n = 0 if car == "front_axle" else int(car[3:])
    return [i for i, lab in enumerate(labels)
            if int(lab[0]) == n and (not bogie or lab[1] == bogie)]


def response(base, pert, wheels):
    """RMS [m] of the wheels' penetration change per window, its growth (the
    largest later window over the first) and its log slope [1/s]."""
    from coaster_exudyn.contact import kernel as ck
    d = pert.wheel_diag[:, wheels, ck.D_DELTA] - base.wheel_diag[:, wheels, ck.D_DELTA]
    t = base.t
    rms = np.array([np.sqrt(np.mean(d[(t >= a - 1e-9) & (t < a + WINDOW - 1e-9)] ** 2))
                    for a in WINDOWS])
    return rms, float(rms[1:].max() / rms[0]), float(np.polyfit(WINDOWS, np.log(rms), 1)[0])


def scan(track, train, ride, stations, tangential):
    """[(s, lambda, body, share, label)] of the stations whose largest frozen
    eigenvalue is real and positive."""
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


def zones(found, step, ride):
    """Consecutive stations of one body: dicts of body, s_first, s_last,
    lambda (the largest), share, label, residence [s] and bound [-]."""
    out = []
    for s, lam, body, share, label in found:
        z = out[-1] if out else None
        if z is not None and z["body"] == body and s - z["s_last"] <= 1.5 * step:
            z["s_last"] = s
            if lam > z["lambda"]:
                z.update({"lambda": lam, "share": share, "label": label})
        else:
            out.append({"body": body, "s_first": s, "s_last": s, "lambda": lam, "share": share,
                        "label": label})
    for z in out:
        v = float(np.interp(z["s_first"], ride.s_z, ride.v))
        z["residence"] = (z["s_last"] - z["s_first"] + step) / v
        z["bound"] = float(np.exp(z["lambda"] * z["residence"]))
    return out


def ride_into(track, train, ride, zone, torque, tangential):
    """Baseline and the three torque pulses at the zone's first station:
    [(axis, rms, growth, slope)]."""
    from coaster_exudyn.excitation.impulse import Impulse
    from coaster_exudyn.ideal.kinematics import body_index, solve_kinematics
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    s, body = zone["s_first"], zone["body"]
    t_start = float(np.interp(s, ride.s_z, ride.t)) - PRE
    kw = dict(ride=ride, t_start=t_start, duration=DURATION,
              options=RealOptions(tangential=tangential), progress=False)
    base = simulate(track, train, **kw)
    wheels = body_wheels(base.wheel_labels, body)
    axes = solve_kinematics(track, train, np.array([s])).body_rotation[0, body_index(body)]
    rows = []
    for j, axis in enumerate(AXES):
        pulse = Impulse(body=body, s_position=s, duration=PULSE,
                        torque=tuple(float(x) for x in torque * axes[:, j]))
        pert = simulate(track, train, impulses=[pulse], **kw)
        rows.append((axis, *response(base, pert, wheels)))
    return rows


def main(argv=None) -> int:
    p = station_parser(__doc__.splitlines()[0], s_from=200.0, s_to=330.0,
                       cases="normal,tangential", out="out/frozen_check")
    p.add_argument("--step", type=float, default=0.5, help="station spacing [m]")
    p.add_argument("--torque", type=float, default=200.0, help="pulse peak [N m]")
    p.add_argument("--quick", action="store_true", help="stations 305-307 m, creep")
    args = p.parse_args(argv)
    if args.quick:
        args.s_from, args.s_to, args.step, args.cases = 305.0, 307.0, 0.5, "tangential"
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
        zs = zones(found, args.step, ride)
        print(f"{case}: {len(found)} of {len(stations)} stations with a positive real "
              f"eigenvalue in {args.s_from:g}-{args.s_to:g} m, {len(zs)} zones", flush=True)
        for z in zs:
            print(f"  {z['body']} at s = {z['s_first']:g}-{z['s_last']:g} m: frozen up to "
                  f"{z['lambda']:+.3f} 1/s ({z['share']:.2f} of the mode's kinetic energy; "
                  f"{z['label']}), {z['residence']:.3f} s in it: at most x{z['bound']:.2f}",
                  flush=True)
            for axis, rms, growth, slope in ride_into(track, train, ride, z, args.torque,
                                                      case == "tangential"):
                print(f"    ride, torque about its {axis}: {rms[0] * 1e6:.2f} -> "
                      f"{rms[-1] * 1e6:.3f} um in 0.5 s, growth x{growth:.2f}, "
                      f"slope {slope:+.2f} 1/s", flush=True)
                rows.append([case, z["body"], f"{z['s_first']:g}", f"{z['s_last']:g}",
                             f"{z['lambda']:.6g}", f"{z['share']:.4g}", z["label"],
                             f"{z['residence']:.4g}", f"{z['bound']:.4g}", axis,
                             f"{growth:.4g}", f"{slope:.6g}"] + [f"{x:.6g}" for x in rms])
    path = args.out / "frozen_check.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "body", "s_first_m", "s_last_m", "frozen_lambda_1_s",
                    "energy_share", "shape", "residence_s", "bound", "torque_axis", "growth",
                    "slope_1_s"] + [f"rms_m_{a - PRE:.3f}s" for a in WINDOWS])
        w.writerows(rows)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The ride-frame eigenvalues of a steady circle against a constant-speed ride on it (issue 28).

Usage: ``python scripts/circle_ride.py [--speeds 15,20] [--duration 30] [--no-creep] [--quick]``.

On a level circle (``Track.circle(--radius)``, default train) at constant
speed the real system is time-invariant in the frame rotating at v / R.
:func:`coaster_exudyn.real.ride_frame.linearize_in_ride_frame` (the train
settled with normal contact only, creep forces entering K and D there)
leaves one positive real eigenvalue with creep at 20 m/s, +0.030 1/s, car
2's right bogie yawing about its kingpin (docs/stability.md). For each speed
this script prints

1. that linearization: its largest real eigenvalue with its shape, and the
   least damped oscillatory mode in ``--band``;
2. :func:`coaster_exudyn.stability.circle.steady_state_linearization`: the
   same terms at the state a stationary ride on the circle reached after
   ``--settle`` s (creep forces in the state, not only in K and D), with
   the modes in which ``--body`` yaws most;
3. the time domain: two stationary rides of ``--duration`` s that wrap
   around the circle, one with a half-sine yaw torque pulse (``--torque``
   N m peak, 10 ms) on ``--body`` at ``--t-pulse``; the body's yaw relative
   to its ideal motion, perturbed minus unperturbed (``dyaw``): its peak,
   its largest value from 3 s after the pulse to the end (what is left of a
   slow mode), the matrix pencil of ``dyaw`` in ``--band`` from 2 ms after
   the pulse over 0.5 s, and, in ``--slow-band`` over the rest of the run,
   the slow yaw oscillation (the no-creep case's centrifugal pendulum);
4. :func:`coaster_exudyn.stability.steady.impulse_measure` with its pulses
   after ``--settle`` s (each car's a_rel, matrix pencil in ``--band`` over
   ``--fit-window`` s) against the nearest eigenvalue of 1. and of 2.;
5. the least damped mode of 1. and 2. in ``--band`` is the front axle's
   (10.4 Hz), which no car's a_rel shows: a yaw pulse (``--mode-torque``) on
   ``--mode-body`` after ``--settle`` s, its yaw fitted the same way.

Prints the numbers (``--out``: also ``circle_ride.json``). ``--quick``: one
speed, short runs, the plumbing only.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]


def modes_summary(lin, band, body):
    """Largest real part, least damped in band and the modes where ``body`` yaws most."""
    from coaster_exudyn.stability.critical import least_damped
    from coaster_exudyn.stability.steady import body_motions, describe_shape, shape_label
    lam, shapes = lin.modes()
    i = int(np.argmax(lam.real))
    p = least_damped(lam, f_min=band[0], f_max=band[1])
    share = []
    for k in range(len(lam)):
        m = body_motions(shapes[:, k], lin.coordinates)
        total = sum(float(np.sum(x ** 2)) for x in m.values()) or 1.0
        share.append(float(m[body][5] ** 2) / total)
    yaw = [int(k) for k in np.argsort(share)[::-1][:3]]
    return dict(lam=lam, max=complex(lam[i]),
                max_shape=shape_label(describe_shape(shapes[:, i], lin.coordinates)),
                least=(p.sigma, p.frequency, shape_label(describe_shape(shapes[:, p.index], lin.coordinates))),
                yaw=[(complex(lam[k]), share[k]) for k in yaw], wall_s=lin.wall_time_s)


def nearest(lam, sigma, f):
    k = int(np.argmin(np.abs(lam - complex(sigma, 2 * math.pi * f))))
    return float(lam[k].real), float(lam[k].imag / (2 * math.pi))


def time_domain(track, train, v, args, opts, band, slow_band):
    from coaster_exudyn.analysis.decay import fit_decay
    from coaster_exudyn.stability.circle import yaw_pulse_response
    t, base, dyaw = yaw_pulse_response(track, train, v, args.body, torque=args.torque,
                                       t_pulse=args.t_pulse, duration=args.duration, options=opts)
    after = t >= args.t_pulse
    late = t >= args.t_pulse + 3.0
    peak = float(np.abs(dyaw[after]).max())
    t0 = args.t_pulse + 0.012
    fast = fit_decay(t, dyaw, t_from=t0, window=min(0.5, t[-1] - t0), f_min=band[0], f_max=band[1],
                     where="dyaw")
    slow = None
    if t[-1] - (args.t_pulse + 1.0) >= 1.0 / slow_band[0]:
        slow = fit_decay(t, dyaw, t_from=args.t_pulse + 1.0, f_min=slow_band[0], f_max=slow_band[1],
                         max_samples=2000, where="dyaw")
    marks = [args.t_pulse + x for x in (0.01, 0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0)]
    samples = [(float(t[k]), float(dyaw[k])) for k in
               sorted({int(np.argmin(np.abs(t - m))) for m in marks if m <= t[-1]})]
    return dict(peak=peak, late_max=float(np.abs(dyaw[late]).max()) if late.any() else math.nan,
                base_mean=float(base[after].mean()), base_ptp=float(np.ptp(base[after])),
                fast=(fast.sigma, fast.frequency, fast.energy_fraction),
                slow=(slow.sigma, slow.frequency, slow.energy_fraction) if slow is not None else None,
                samples=samples)


def least_damped_pulse(track, train, v, args, opts, band, lins):
    """Step 5: a yaw pulse on ``--mode-body`` (the body of the least damped
    mode, which no car's a_rel shows), its yaw's pencil against both
    linearizations' least damped mode."""
    from coaster_exudyn.analysis.decay import fit_decay
    from coaster_exudyn.stability.circle import yaw_pulse_response
    t_pulse = args.settle
    t, _, dyaw = yaw_pulse_response(track, train, v, args.mode_body, torque=args.mode_torque, t_pulse=t_pulse,
                                    duration=t_pulse + 0.3 + args.fit_window, options=opts)
    fit = fit_decay(t, dyaw, t_from=t_pulse + 0.3, f_min=band[0], f_max=band[1], where="dyaw")
    print(f"  yaw pulse {args.mode_torque:g} N m on {args.mode_body} at {t_pulse:g} s, its yaw fitted "
          f"{t_pulse + 0.3:g} s + {args.fit_window:g} s: {fit.sigma:+.3f} 1/s {fit.frequency:.3f} Hz "
          f"(energy {fit.energy_fraction:.2f}); least damped "
          + ", ".join(f"{k} {d['least'][0]:+.3f} 1/s {d['least'][1]:.3f} Hz (d sigma "
                      f"{fit.sigma / d['least'][0] - 1:+.1%}, d f {fit.frequency / d['least'][1] - 1:+.2%})"
                      for k, d in lins.items()))
    return dict(sigma=fit.sigma, f=fit.frequency, energy=fit.energy_fraction)


def a_rel_pulses(track, train, v, args, opts, band, lins):
    """Step 4: every channel's fit against the nearest eigenvalue of each linearization."""
    from coaster_exudyn.stability.steady import impulse_measure
    t_pulse = args.settle + 0.3
    fits = impulse_measure(track, train, v, options=opts, band=band, t_pulse=t_pulse, t_fit=t_pulse + 0.3,
                           duration=t_pulse + 0.3 + args.fit_window)
    best = fits.least_damped()
    print(f"  a_rel pulses at {t_pulse:g} s, fitted {t_pulse + 0.3:g} s + {args.fit_window:g} s "
          f"(* the least damped with energy >= 0.5, the straight's rule):")
    out = {}
    for ch, fit in fits.fits.items():
        if not np.isfinite(fit.sigma):
            continue
        near = {k: nearest(d["lam"], fit.sigma, fit.frequency) for k, d in lins.items()}
        mark = "*" if fit.sigma == best.sigma else " "
        print(f"   {mark}{ch}: {fit.sigma:+.3f} 1/s {fit.frequency:.3f} Hz (energy {fit.energy_fraction:.2f}); "
              + ", ".join(f"{k} {a:+.3f} 1/s {b:.3f} Hz (d sigma {fit.sigma / a - 1:+.1%}, "
                          f"d f {fit.frequency / b - 1:+.2%})" for k, (a, b) in near.items()))
        out[ch] = dict(sigma=fit.sigma, f=fit.frequency, energy=fit.energy_fraction, nearest=near,
                       least_damped=mark == "*")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--train", type=Path, default=ROOT / "models" / "default.toml")
    p.add_argument("--radius", type=float, default=30.0, help="circle radius [m]")
    p.add_argument("--speeds", default="15,20", help="comma list [m/s]")
    p.add_argument("--duration", type=float, default=30.0, help="simulated time of each pulse run [s]")
    p.add_argument("--settle", type=float, default=3.0,
                   help="ride time before the steady state is linearized and the a_rel pulses act [s]")
    p.add_argument("--body", default="car2.bogie_right", help="the body pulsed and watched")
    p.add_argument("--torque", type=float, default=0.5,
                   help="yaw pulse peak [N m] (10 ms half sine; 0.5 keeps the no-creep yaw linear)")
    p.add_argument("--t-pulse", type=float, default=3.0, help="yaw pulse time [s] (after the start transient)")
    p.add_argument("--s-lin", type=float, default=50.0, help="station of step 1's linearization [m]")
    p.add_argument("--band", default="2,60", help="oscillatory band f_min,f_max [Hz]")
    p.add_argument("--slow-band", default="0.1,2", help="band of the slow yaw fit [Hz]")
    p.add_argument("--fit-window", type=float, default=1.2,
                   help="step 4's fitted window [s] (1.2: the straight's check)")
    p.add_argument("--mode-body", default="front_axle",
                   help="step 5's body: the least damped mode's (the front axle's 10.4 Hz on the circle)")
    p.add_argument("--mode-torque", type=float, default=50.0, help="step 5's yaw pulse peak [N m]")
    p.add_argument("--no-creep", action="store_true", help="normal contact only")
    p.add_argument("--no-impulse-measure", action="store_true", help="skip steps 4 and 5")
    p.add_argument("--out", type=Path, default=None, help="write circle_ride.json there")
    p.add_argument("--quick", action="store_true", help="one speed (20 m/s), 1.5 s runs, no step 4")
    args = p.parse_args(argv)
    speeds = [float(x) for x in args.speeds.split(",")]
    band = tuple(float(x) for x in args.band.split(","))
    slow_band = tuple(float(x) for x in args.slow_band.split(","))
    if args.quick:
        speeds, args.duration, args.settle, args.t_pulse = [20.0], 1.5, 1.0, 0.8
        args.no_impulse_measure = True

    from coaster_exudyn.app.inputs import load_train
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.ride_frame import linearize_in_ride_frame
    from coaster_exudyn.stability.circle import steady_state_linearization
    from coaster_exudyn.tracks.track import Track
    track, train = Track.circle(args.radius), load_train(args.train)
    opts = RealOptions(tangential=not args.no_creep)
    print(f"circle R = {args.radius:g} m (L = {track.length:.2f} m), train {args.train}, "
          f"creep {'on' if opts.tangential else 'off'}")
    report = {}
    for v in speeds:
        print(f"\nv = {v:g} m/s, lateral {v * v / args.radius / 9.81:.2f} g")
        lins = {"ride_frame": modes_summary(linearize_in_ride_frame(track, train, args.s_lin, v, options=opts),
                                            band, args.body),
                "ride_state": modes_summary(steady_state_linearization(track, train, v, settle_time=args.settle,
                                                                       options=opts), band, args.body)}
        for name, d in lins.items():
            s, f, shape = d["least"]
            print(f"  {name:10s} largest Re {d['max'].real:+.4f} 1/s (Im {d['max'].imag:+.3g}) {d['max_shape']}; "
                  f"least damped {band[0]:g}-{band[1]:g} Hz: {s:+.3f} 1/s {f:.3f} Hz ({shape}) [{d['wall_s']:.1f} s]")
            print(f"             {args.body} yaw in: " + "; ".join(
                f"{lam.real:+.3f}{lam.imag:+.2f}i 1/s ({abs(lam.imag) / 2 / math.pi:.2f} Hz, {sh:.0%})"
                for lam, sh in d["yaw"]))
        td = time_domain(track, train, v, args, opts, band, slow_band)
        print(f"  yaw pulse {args.torque:g} N m on {args.body} at {args.t_pulse:g} s, {args.duration:g} s rides: "
              f"unperturbed yaw rel. ideal {td['base_mean']:+.3e} rad (moves {td['base_ptp']:.1e}); "
              f"peak |dyaw| {td['peak']:.3e} rad, max from 3 s after the pulse {td['late_max']:.2e} rad")
        print("    t [s] dyaw [rad]: " + ", ".join(f"{a:.2f} {b:+.2e}" for a, b in td["samples"]))
        s, f, e = td["fast"]
        ns = {k: nearest(d["lam"], s, f) for k, d in lins.items()}
        print(f"    pencil {band[0]:g}-{band[1]:g} Hz: {s:+.3f} 1/s {f:.3f} Hz (energy {e:.2f}); nearest eigenvalue "
              + ", ".join(f"{k} {a:+.3f} 1/s {b:.3f} Hz" for k, (a, b) in ns.items()))
        if td["slow"] is not None and not np.isfinite(td["slow"][0]):
            print(f"    pencil {slow_band[0]:g}-{slow_band[1]:g} Hz: no mode (the signal is round-off there)")
        elif td["slow"] is not None:
            s, f, e = td["slow"]
            print(f"    pencil {slow_band[0]:g}-{slow_band[1]:g} Hz: {s:+.2e} 1/s {f:.4f} Hz (energy {e:.2f}); "
                  "nearest eigenvalue " + ", ".join(f"{k} {a:+.2e} 1/s {b:.4f} Hz" for k, (a, b) in
                                                    ((k, nearest(d["lam"], s, f)) for k, d in lins.items()
                                                     if np.isfinite(s))))
        entry = dict(linearizations={k: {kk: vv for kk, vv in d.items() if kk != "lam"} for k, d in lins.items()},
                     time_domain=td)
        if not args.no_impulse_measure:
            entry["impulse_measure"] = a_rel_pulses(track, train, v, args, opts, band, lins)
            entry["least_damped_pulse"] = least_damped_pulse(track, train, v, args, opts, band, lins)
        report[f"{v:g}"] = entry
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "circle_ride.json").write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Frozen-configuration stability map along the track (GitHub issue 6, part 5).

Usage: ``python scripts/stability_map.py --out out/stability [--n 12] [--quick]``.
The model is the train file's (its front-axle bogie mount unless
``--bogie-mount`` says otherwise).

The ideal ride of the train (one lap, as in ``scripts/scenarios/demo.toml``: drag and
drives, no rolling resistance) gives the speed and acceleration at each of
``--n`` stations between ``--s-from`` and ``--s-to``; there the real system
is linearized about the ideal state with the drive frozen
(:func:`coaster_exudyn.real.linearize.linearize_at`) and the least damping
ratio of its modes and that mode's damped frequency are plotted against s
(an indicator of self-excitation to set beside the regions of high PSD).

A least damping ratio of -1 at 0 Hz is a real positive eigenvalue: a slow
divergence of the frozen system. What those are is measured in
docs/stability.md ("The frozen map's positive real eigenvalues"): on steady
curves a missing centrifugal stiffness, which ``--ride-frame`` adds
(:func:`coaster_exudyn.real.ride_frame.linearize_in_ride_frame`: the ride
frame's centrifugal and Coriolis terms; exact on constant curvature and
bank only); in a curvature transition (the demo track's turnaround: a left
bogie's yaw at 206-212 m without creep, its roll at 302-308 m with creep) a
soft bogie rotation made divergent by the frozen state for the 0.06-0.1 s a
bogie stays there; the ride shows no lasting growth (``scripts/frozen_check.py``
rides into each zone with torque pulses and compares the rate with that stay).

Writes ``stability_map.png`` (via ``plot_stability_map``) and
``stability_map.csv`` (s, v, a, least zeta and its frequency, with and
without creep forces when ``--cases normal,tangential``).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _stationargs import station_parser  # noqa: E402


def main(argv=None) -> int:
    p = station_parser(__doc__.splitlines()[0], s_from=10.0, s_to=300.0, cases="tangential",
                       out="out/stability")
    p.add_argument("--n", type=int, default=12, help="number of stations")
    p.add_argument("--bogie-mount", choices=["pitch_joint", "rigid"], default=None,
                   help="the front axle's left bogie on a pitch joint, or both bogies rigid to "
                        "it (the paper's model); default: as the train file's "
                        "[front_axle] bogie_mount says (models/default.toml: pitch_joint)")
    p.add_argument("--ride-frame", action="store_true",
                   help="add the ride frame's centrifugal stiffness and Coriolis damping "
                        "(exact on steady curves only; module doc)")
    p.add_argument("--quick", action="store_true",
                   help="smoke test: 2 stations on the first drop (150, 160 m), normal contact")
    args = p.parse_args(argv)
    if args.quick:
        args.s_from, args.s_to, args.n, args.cases = 150.0, 160.0, 2, "normal"
    from coaster_exudyn.errors import CoasterError
    from coaster_exudyn.ideal.dynamics import simulate_ride
    from coaster_exudyn.plotting.vibration_plots import plot_stability_map
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.linearize import _ride_at, stability_along_track
    from coaster_exudyn.real.ride_frame import ride_frame_map
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train

    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in ("normal", "tangential")]
    if bad or not cases or args.n < 1 or args.s_to < args.s_from:
        print(f"stability_map: error: need --cases from normal,tangential (got {args.cases!r}), "
              f"--n >= 1 and --s-to >= --s-from", file=sys.stderr)
        return 2
    try:
        track = Track.from_file(args.track)
        train = Train.from_file(args.train)
        t0 = time.perf_counter()
        ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
        print(f"ideal ride: {time.perf_counter() - t0:.1f} s wall", flush=True)
        s = np.linspace(args.s_from, args.s_to, args.n)
        v, a = _ride_at(ride, s)
        args.out.mkdir(parents=True, exist_ok=True)
        columns = {"s_m": s, "v_m_s": v, "a_m_s2": a}
        for case in cases:
            t0 = time.perf_counter()
            along = ride_frame_map if args.ride_frame else stability_along_track
            s_, zeta, freq = along(
                track, train, ride, s, tangential=(case == "tangential"),
                options=RealOptions(front_axle_bogie_pitch=(
                    None if args.bogie_mount is None else args.bogie_mount == "pitch_joint")))
            wall = time.perf_counter() - t0
            columns[f"{case}_least_zeta"] = zeta
            columns[f"{case}_freq_hz"] = freq
            path = plot_stability_map(s_, zeta, freq, args.out / (
                "stability_map.png" if len(cases) == 1 else f"stability_map_{case}.png"))
            worst = int(np.nanargmin(zeta))
            print(f"{case}: {len(s)} stations in {wall:.1f} s; least zeta {zeta[worst]:.4f} "
                  f"at s = {s[worst]:.1f} m ({freq[worst]:.2f} Hz); wrote {path}", flush=True)
    except CoasterError as exc:
        print(f"stability_map: error: {exc}", file=sys.stderr)
        return 2
    csv = args.out / "stability_map.csv"
    names = list(columns)
    np.savetxt(csv, np.column_stack([columns[k] for k in names]), delimiter=",",
               header=",".join(names), comments="", fmt="%.9g")
    print(f"wrote {csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

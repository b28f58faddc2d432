"""Step-convergence study of the real system on the first drop of the demo track.

Runs ``simulate`` (creep and rolling resistance on) over a 1.5 s window of the
ideal ride starting where it reaches s_z = 150 m (on the first drop, into
its pull-out: the largest vertical load change of the demo track) with
steps 2e-3, 1e-3, 5e-4 and 2.5e-4 s and reports, per step, the largest
difference of the car g-loads (all cars, all axes, after the first 0.2 s) to
the finest step, and the same for the running-wheel normal forces.

Usage: ``python scripts/step_study.py [--out out/step_study] [--s-from 150]
[--duration 1.5] [--quick]``; writes ``step_study.csv`` and ``step_study.json`` there.
"""
from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np

from coaster_exudyn.contact import kernel as K
from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

ROOT = Path(__file__).resolve().parents[1]
STEPS = (2e-3, 1e-3, 5e-4, 2.5e-4)
T_SKIP = 0.2   # [s] start transient excluded from the comparison


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("out/step_study"))
    p.add_argument("--s-from", type=float, default=150.0, help="start station [m]")
    p.add_argument("--duration", type=float, default=1.5)
    p.add_argument("--normal-only", action="store_true", help="tangential contact off")
    p.add_argument("--quick", action="store_true",
                   help="smoke test: steps 2e-3 and 1e-3 over 0.25 s")
    args = p.parse_args(argv)
    global STEPS
    if args.quick:
        STEPS, args.duration = STEPS[:2], min(args.duration, T_SKIP + 0.05)
    args.out.mkdir(parents=True, exist_ok=True)
    train = Train.from_file(ROOT / "models" / "default.toml")
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
    args.t_start = float(np.interp(args.s_from, ride.s_z, ride.t))
    runs, walls = {}, {}
    for h in STEPS:
        t0 = time.perf_counter()
        runs[h] = simulate(track, train, ride=ride, t_start=args.t_start, duration=args.duration,
                           tangential=not args.normal_only, step=h, output_step=2e-3, progress=False)
        walls[h] = time.perf_counter() - t0
    ref = runs[STEPS[-1]]
    sel = ref.t >= T_SKIP
    run = train.wheel_table().type_code == 0
    rows = []
    for h in STEPS:
        r = runs[h]
        n = min(len(r.t), len(ref.t))
        s = sel[:n]
        dg = np.abs(r.car_acc[:n][s] - ref.car_acc[:n][s])
        dfn = np.abs(r.wheel_diag[:n][s][:, run, K.D_FN] - ref.wheel_diag[:n][s][:, run, K.D_FN])
        rows.append(dict(step=h, max_dg=float(dg.max()), max_dg_x=float(dg[..., 0].max()),
                         max_dg_y=float(dg[..., 1].max()), max_dg_z=float(dg[..., 2].max()),
                         max_dFN=float(dfn.max()), g_range=float(np.ptp(r.car_acc[:n][s][..., 2])),
                         wall_s=walls[h], real_time_factor=float(r.metadata["real_time_factor"])))
    with open(args.out / "step_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    result = dict(t_start=args.t_start, duration=args.duration, tangential=not args.normal_only,
                  reference_step=STEPS[-1], s_range=[float(ref.s_z[0]), float(ref.s_z[-1])],
                  v_range=[float(ref.v.min()), float(ref.v.max())], rows=rows)
    (args.out / "step_study.json").write_text(json.dumps(result, indent=2))
    print(f"window t = {args.t_start} + {args.duration} s, s_z {ref.s_z[0]:.1f}-{ref.s_z[-1]:.1f} m, "
          f"v {ref.v.min():.1f}-{ref.v.max():.1f} m/s; differences to step {STEPS[-1]:g} s after {T_SKIP} s")
    print(f"{'step [s]':>10} {'max dg [g]':>11} {'dg_x':>8} {'dg_y':>8} {'dg_z':>8} {'max dFN [N]':>12} "
          f"{'wall [s]':>9}")
    for r in rows:
        print(f"{r['step']:10.2e} {r['max_dg']:11.4f} {r['max_dg_x']:8.4f} {r['max_dg_y']:8.4f} "
              f"{r['max_dg_z']:8.4f} {r['max_dFN']:12.1f} {r['wall_s']:9.1f}")
    return result


if __name__ == "__main__":
    main()

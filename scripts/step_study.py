"""Step-convergence study of the real system on the first drop of the demo track.

Runs ``simulate`` (creep and rolling resistance on) over a window of the
ideal ride starting where it reaches s_z = 150 m (on the first drop, into
its pull-out: the largest vertical load change of the demo track) with
steps 2e-3, 1e-3, 5e-4 and the reference 2.5e-4 s, and reports per step the
largest difference of the car g-loads (all cars, all axes, after the first
0.2 s) and of the running-wheel normal forces to the reference.

Error floor: with the solver's default Newton tolerances
(``simulate.NEWTON_RELATIVE_TOLERANCE``/``ABSOLUTE``) the differences stay
at ~6e-4 g for every step (the Newton error, not the step's), so the study
runs every step with tolerances ``TIGHT`` times smaller: the differences
then fall with the step and show its order. The step error of step h is
estimated from the difference d(h) to the reference step h_r by Richardson
extrapolation for second order, e(h) = d(h) h^2 / (h^2 - h_r^2). Then the
default step and the candidate ``DEFAULT_TOLERANCE_STEPS`` run once more
with the default tolerances: their differences to the tight reference are
what a run's error is with those settings (step and Newton).
The wheel-force error is relative to the largest running-wheel normal force
of the reference window.

Usage: ``python scripts/step_study.py [--out out/step_study] [--s-from 150]
[--duration 1.0] [--quick]``; writes ``step_study.csv`` and ``step_study.json`` there.
``main(argv)`` returns the result dict (``scripts/bench_step.py`` uses it).
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from coaster_exudyn.contact import kernel as K
from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.real import simulate as sim
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

ROOT = Path(__file__).resolve().parents[1]
STEPS = (2e-3, 1e-3, 5e-4, 2.5e-4)
DEFAULT_TOLERANCE_STEPS = (2e-3, 1e-3)   # candidate steps, run with the default tolerances
T_SKIP = 0.2   # [s] start transient excluded from the comparison
TIGHT = 100.0  # factor by which the study tightens both Newton tolerances
GOAL_G = 0.002     # [g] max g-load error of the chosen step (issue 13)
GOAL_FN = 0.01     # [-] max wheel-force error relative to the largest wheel force


@contextlib.contextmanager
def newton_tolerances(factor):
    """Both Newton tolerances of ``simulate()`` divided by ``factor`` while active."""
    rel, ab = sim.NEWTON_RELATIVE_TOLERANCE, sim.NEWTON_ABSOLUTE_TOLERANCE
    sim.NEWTON_RELATIVE_TOLERANCE, sim.NEWTON_ABSOLUTE_TOLERANCE = rel / factor, ab / factor
    try:
        yield
    finally:
        sim.NEWTON_RELATIVE_TOLERANCE, sim.NEWTON_ABSOLUTE_TOLERANCE = rel, ab


def _differences(r, ref, sel, run):
    n = min(len(r.t), len(ref.t))
    s = sel[:n]
    dg = np.abs(r.car_acc[:n][s] - ref.car_acc[:n][s])
    fn_ref = ref.wheel_diag[:n][s][:, run, K.D_FN]
    dfn = np.abs(r.wheel_diag[:n][s][:, run, K.D_FN] - fn_ref)
    return dict(max_dg=float(dg.max()), max_dg_x=float(dg[..., 0].max()),
                max_dg_y=float(dg[..., 1].max()), max_dg_z=float(dg[..., 2].max()),
                max_dFN=float(dfn.max()), max_dFN_rel=float(dfn.max() / np.abs(fn_ref).max()))


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("out/step_study"))
    p.add_argument("--s-from", type=float, default=150.0, help="start station [m]")
    p.add_argument("--duration", type=float, default=1.0, help="window [s]")
    p.add_argument("--normal-only", action="store_true", help="tangential contact off")
    p.add_argument("--quiet", action="store_true", help="no table on stdout")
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
    t_start = float(np.interp(args.s_from, ride.s_z, ride.t))
    kw = dict(ride=ride, t_start=t_start, duration=args.duration,
              options=RealOptions(tangential=not args.normal_only),
              output_step=2e-3, progress=False)
    runs, walls = {}, {}
    with newton_tolerances(TIGHT):
        for h in STEPS:
            t0 = time.perf_counter()
            runs[h] = sim.simulate(track, train, step=h, **kw)
            walls[h] = time.perf_counter() - t0
    defaults, walls_default = {}, {}
    for h in sorted(set(DEFAULT_TOLERANCE_STEPS) | {sim.DEFAULT_STEP}, reverse=True):
        t0 = time.perf_counter()
        defaults[h] = sim.simulate(track, train, step=h, **kw)
        walls_default[h] = time.perf_counter() - t0
    ref = runs[STEPS[-1]]
    sel = ref.t >= T_SKIP
    run = train.wheel_table().type_code == 0
    hr = STEPS[-1]
    rows = []
    for h in STEPS[:-1]:
        d = _differences(runs[h], ref, sel, run)
        rich = h * h / (h * h - hr * hr)
        d.update(step=h, tolerance="tight", est_error_g=d["max_dg"] * rich,
                 est_error_FN_rel=d["max_dFN_rel"] * rich, wall_s=walls[h],
                 real_time_factor=float(runs[h].metadata["real_time_factor"]))
        rows.append(d)
    for a, b in zip(rows[:-1], rows[1:]):   # observed order from successive differences
        b["order_g"] = math.log((a["max_dg"] - 0.0) / max(b["max_dg"], 1e-300)) / math.log(2.0)
    for h, r in defaults.items():
        d = _differences(r, ref, sel, run)
        d.update(step=h, tolerance="default", est_error_g=d["max_dg"],
                 est_error_FN_rel=d["max_dFN_rel"], wall_s=walls_default[h],
                 real_time_factor=float(r.metadata["real_time_factor"]))
        rows.append(d)
    fields = ["step", "tolerance", "max_dg", "max_dg_x", "max_dg_y", "max_dg_z", "max_dFN",
              "max_dFN_rel", "est_error_g", "est_error_FN_rel", "order_g", "wall_s", "real_time_factor"]
    with open(args.out / "step_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    chosen = next(r for r in rows if r["tolerance"] == "default" and r["step"] == sim.DEFAULT_STEP)
    meets = [r["step"] for r in rows if r["tolerance"] == "default"
             and r["max_dg"] <= GOAL_G and r["max_dFN_rel"] <= GOAL_FN]
    result = dict(t_start=t_start, duration=args.duration, tangential=not args.normal_only,
                  reference_step=hr, tight_factor=TIGHT, t_skip=T_SKIP,
                  s_range=[float(ref.s_z[0]), float(ref.s_z[-1])],
                  v_range=[float(ref.v.min()), float(ref.v.max())], rows=rows,
                  chosen_step=sim.DEFAULT_STEP,
                  chosen_meets_goals=bool(chosen["max_dg"] <= GOAL_G and chosen["max_dFN_rel"] <= GOAL_FN),
                  largest_step_meeting_goals=max(meets) if meets else None)
    (args.out / "step_study.json").write_text(json.dumps(result, indent=2))
    if not args.quiet:
        print(f"window t = {t_start:.3f} + {args.duration} s, s_z {ref.s_z[0]:.1f}-{ref.s_z[-1]:.1f} m, "
              f"v {ref.v.min():.1f}-{ref.v.max():.1f} m/s; differences to step {hr:g} s (Newton "
              f"tolerances / {TIGHT:g}) after {T_SKIP} s")
        print(f"{'step [s]':>10} {'Newton':>8} {'max dg [g]':>11} {'est. err [g]':>12} {'order':>6} "
              f"{'max dFN [N]':>12} {'dFN rel':>8} {'wall [s]':>9}")
        for r in rows:
            order = f"{r['order_g']:6.2f}" if "order_g" in r else f"{'':6s}"
            print(f"{r['step']:10.2e} {r['tolerance']:>8} {r['max_dg']:11.5f} {r['est_error_g']:12.5f} "
                  f"{order} {r['max_dFN']:12.1f} {r['max_dFN_rel']:8.4f} {r['wall_s']:9.1f}")
    return result


if __name__ == "__main__":
    main()

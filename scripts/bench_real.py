"""Real-time factor of the real system, and its cost against built-in springs.

``main(out_dir) -> dict``. The default train on a 2 s section of the demo
track from s_z = 150 m on the first drop (the start time is read off the
ideal ride with full losses; speed ~17 -> 24 m/s):

- ``rtf_normal``, ``rtf_tangential``: real-time factor (simulated s per wall
  s) of the solver run alone (``mbs.SolveDynamic``, default step 1e-3,
  settled start, no recorder) with normal contact only and with creep and
  rolling resistance; ``tangential_cost_ratio`` = rtf_normal / rtf_tangential.
- ``rtf_springs``: the same topology (the same rigid bodies, spherical and
  kingpin joints, wheel rolling coordinates and drive constraint, same solver
  settings) with our contact object's user functions removed and, instead,
  one Exudyn ``ObjectConnectorCartesianSpringDamper`` per bogie (8) from the
  bogie origin to a ground marker at its start position (k = 4e6 N/m, about
  two running wheels' tangent stiffness, c = 2e4 N s/m). The springs cannot
  follow a moving train, so that run holds the drive at its start position
  and starts at rest: it measures the cost of the multibody core with
  built-in C++ forces, not a ride. ``contact_cost_ratio`` = rtf_springs /
  rtf_normal says how much our all-wheel contact (one numba call per RHS
  plus Python user-function overhead and its dense Jacobian) costs on top.
- ``rtf_simulate_*``: end-to-end real-time factor of ``simulate()`` (ideal
  start, settling, recording at 500 Hz) for the two contact cases.
- ``contact_calls_per_step``, ``contact_us_per_call``,
  ``contact_share_of_solver_wall``: how often the solver calls the contact
  forces (all wheels, one call), what a call costs from Python, and their
  share of the solver's wall time (tangential case, separate run).

Only ratios within one run mean much on a shared machine.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.ideal.kinematics import solve_kinematics
from coaster_exudyn.real.builder import RealOptions, build_real_system
from coaster_exudyn.real.simulate import (DEFAULT_STEP, _RideSpline, _solver_settings, initial_state,
                                          settle_static, simulate)
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

ROOT = Path(__file__).resolve().parents[1]
S_START = 150.0   # [m] on the first drop (the start time is read off the ideal ride)
T_START = 0.0     # [s] set by main() from S_START
DURATION = 2.0    # [s]
K_SPRING = 4.0e6  # [N/m]
C_SPRING = 2.0e4  # [N s/m]


class _Constant:
    """s_z(t) = s0 as a piecewise cubic, so the frozen drive takes the same
    compiled path as the moving one (a fair comparison)."""

    def __init__(self, s0):
        self.breaks = np.array([0.0, 1e9])
        self.coefs = np.array([[0.0], [0.0], [0.0], [s0]])

    def __call__(self, t):
        return float(self.coefs[3, 0])


def _build(track, train, ride, tangential, springs=False):
    spline = _RideSpline(np.asarray(ride.t, float), np.asarray(ride.s_z, float))
    s0 = float(spline(T_START))
    v0 = 0.0 if springs else float(spline(T_START, 1))
    kin = solve_kinematics(track, train, np.array([s0]))
    init = initial_state(track, train, kin, 0, v0, 0.0 if springs else float(spline(T_START, 2)))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    drive = _Constant(s0) if springs else spline.shifted(T_START)
    h = build_real_system(mbs, track, train, init, drive_s=drive, options=RealOptions(tangential=tangential))
    if springs:
        mbs.SetObjectParameter(h.contact_object, "forceUserFunction", 0)
        mbs.SetObjectParameter(h.contact_object, "jacobianUserFunction", 0)
        hosts = [(h.front_axle_body, init.front_axle, np.asarray(kp, float)) for kp in train.front_axle.kingpins]
        hosts += [(h.bogie_bodies[2 * i + si], init.bogies[i][si], np.zeros(3))
                  for i in range(train.n_cars) for si in range(2)]
        for body, state, local in hosts:
            world = state.position + state.rotation @ local
            mb = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body, localPosition=list(map(float, local))))
            mg = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=h.ground, localPosition=list(map(float, world))))
            mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[mg, mb], stiffness=[K_SPRING] * 3, damping=[C_SPRING] * 3))
    mbs.Assemble()
    if not springs:
        settle_static(mbs, h, s0)
    return SC, mbs


def _rtf(mbs):
    ss = _solver_settings(DEFAULT_STEP, DURATION, 2e-3, None)
    t0 = time.perf_counter()
    mbs.SolveDynamic(ss, showHints=False)
    return DURATION / (time.perf_counter() - t0)


def _contact_share(track, train, ride):
    """Contact force calls per solver step and their share of the solver's wall
    time (tangential case), in a separate run so the timers do not touch the
    real-time factors above."""
    from coaster_exudyn.real.contact_model import ContactArrays

    forces = ContactArrays.forces
    tally = {"calls": 0, "time": 0.0}

    def timed(self, q, qt):
        t0 = time.perf_counter()
        f = forces(self, q, qt)
        tally["time"] += time.perf_counter() - t0
        tally["calls"] += 1
        return f

    SC, mbs = _build(track, train, ride, True)
    ContactArrays.forces = timed
    try:
        t0 = time.perf_counter()
        _rtf(mbs)
        wall = time.perf_counter() - t0
    finally:
        ContactArrays.forces = forces
    steps = DURATION / DEFAULT_STEP
    return {"contact_calls_per_step": tally["calls"] / steps,
            "contact_us_per_call": 1e6 * tally["time"] / max(tally["calls"], 1),
            "contact_share_of_solver_wall": tally["time"] / wall}


def main(out_dir="out/bench", quick=False) -> dict:
    global DURATION
    if quick:   # 50 ms runs
        DURATION = 0.05
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    train = Train.from_file(ROOT / "models" / "default.toml")
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
    global T_START
    T_START = float(np.interp(S_START, ride.s_z, ride.t))   # module state, read by _build
    res = {}
    for name, tangential, springs in (("normal", False, False), ("tangential", True, False),
                                      ("springs", False, True)):
        SC, mbs = _build(track, train, ride, tangential, springs)
        res[f"rtf_{name}"] = _rtf(mbs)
    res.update(_contact_share(track, train, ride))
    res["tangential_cost_ratio"] = res["rtf_normal"] / res["rtf_tangential"]
    res["contact_cost_ratio"] = res["rtf_springs"] / res["rtf_normal"]
    for name, tangential in (("normal", False), ("tangential", True)):
        r = simulate(track, train, ride=ride, t_start=T_START, duration=DURATION, tangential=tangential,
                     progress=False)
        res[f"rtf_simulate_{name}"] = float(r.metadata["real_time_factor"])
        res[f"speed_range_{name}"] = [float(r.v.min()), float(r.v.max())]
    res.update(s_start=S_START, t_start=T_START, duration=DURATION, step=DEFAULT_STEP,
               n_wheels=len(train.wheel_table()))
    (out / "bench_real.json").write_text(json.dumps(res, indent=2))
    return res


def _parse_args(argv=None):
    """``[out_dir] [--quick]``: --quick selects the smallest sizes (a smoke
    test of the script, not a measurement)."""
    import argparse
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="out/bench", help="output directory")
    p.add_argument("--quick", action="store_true", help="smallest sizes (smoke test)")
    return p.parse_args(argv)


if __name__ == "__main__":
    a = _parse_args()
    for k, v in main(a.out, quick=a.quick).items():
        print(f"{k:24s} {v}")

"""Real-time factor of the real system, and its cost against built-in springs.

``main(out_dir) -> dict``. The default (3 cars) and the long (6 cars) train
on a 2 s window of the demo lap from s_z = 150 m on the first drop (the
start time is read off the ideal ride with full losses; speed ~17 -> 27
m/s). Per train (``_3`` / ``_6`` suffix):

- ``rtf_solver_normal``, ``rtf_solver_creep``: real-time factor (simulated
  s per wall s) of the solver run alone (``mbs.SolveDynamic``, default step,
  settled start, no recorder; the ride's extrapolated Newton start,
  ``SolverOptions.extrapolated_newton_start``, for these and the floor alike)
  with normal contact only and with creep and
  rolling resistance, best of ``REPEAT`` runs interleaved with the floor's.
- ``rtf_floor``: the same topology (the same rigid bodies, spherical and
  kingpin joints, wheel rolling coordinates and drive constraint, same solver
  settings) with our contact object's user functions removed and, instead,
  one Exudyn ``ObjectConnectorCartesianSpringDamper`` per bogie from the
  bogie origin to a ground marker at its start position (k = 4e6 N/m, about
  two running wheels' tangent stiffness, c = 2e4 N s/m). The springs cannot
  follow a moving train, so that run holds the drive at its start position
  and starts at rest: it measures the multibody core with built-in C++
  forces, not a ride. Both runs carry the contact object's mass matrix
  (the wheels' spin inertias, sparse): while it was dense it cost the floor
  as much as ours (its removal halved the floor's CPU time too), so
  ratios measured before that change are not comparable with later ones.
  ``ratio_ours_over_floor`` = rtf_floor / rtf_solver_creep
  (the goal of issue 13 is <= 1.2), also in CPU time (``*_cpu``), which the
  other jobs of a shared machine move less.
- ``newton_per_step_*``, ``jacobians_*``: Exudyn's Newton iterations per step
  and Jacobian evaluations of those runs.
- ``contact_calls_per_step``, ``contact_us_per_call``,
  ``contact_share_of_solver_wall``: how often the solver calls the contact
  forces (all wheels, one call), what a call costs from Python, and their
  share of the solver's wall time (creep runs).
- ``contact_jacobian_ms``: wall time of one contact Jacobian call;
  ``newton_iteration_us``: solver wall time per Newton iteration;
  ``solver_timers_creep``: Exudyn's solver timers (share of its measured
  time: ODE2RHS holds the contact force calls, totalJacobian the contact
  Jacobian calls, factorization the sparse LU, reactionForces and AERHS
  the joints and the drive); ``rtf_solver_without_contact``: the creep
  run's real-time factor with the contact calls' time taken out, the same
  Newton iterations: the bound of any speed-up of the contact alone.
- ``rtf_simulate_normal``, ``rtf_simulate_creep``: end-to-end real-time
  factor of ``simulate()`` (ideal start, settling, recording at 500 Hz;
  the creep run best of ``REPEAT``, one a round beside the solver-only runs);
  ``simulate_timings_creep``: its phases (``metadata["timings"]``, wall and
  CPU); ``ratio_simulate_over_solver_cpu``: the CPU real-time factor of all
  its phases over the solver-only creep run's (one run against the best of
  ``REPEAT``);
  ``cost_6_over_3`` = rtf_simulate_creep_3 / rtf_simulate_creep_6.

Only ratios within one run mean much on a shared machine.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import exudyn.itemInterface as eii
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib  # noqa: E402

from coaster_exudyn.ideal.kinematics import solve_kinematics  # noqa: E402
from coaster_exudyn.real.builder import RealOptions  # noqa: E402
from coaster_exudyn.real.ride import RideSpline, initial_state  # noqa: E402
from coaster_exudyn.real.run import RealRun  # noqa: E402
from coaster_exudyn.real.solver import DEFAULT_STEP, NewtonStart, SolverOptions, ride_settings  # noqa: E402

S_START = 150.0   # [m] on the first drop (the start time is read off the ideal ride)
DURATION = 2.0    # [s]
REPEAT = 2        # solver-only runs per case, interleaved; the best counts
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


def _build(track, train, ride, t_start, tangential, springs=False):
    """The run's build and settle phases (RealRun), as simulate() does them;
    the springs variant built at rest with the drive held at its start."""
    opts = RealOptions(tangential=tangential)
    if springs:
        spline = RideSpline(np.asarray(ride.t, float), np.asarray(ride.s_z, float))
        s0 = float(spline(t_start))
        kin = solve_kinematics(track, train, np.array([s0]))
        init = initial_state(track, train, kin, 0, 0.0, 0.0)
        run = RealRun(track, train, init, _Constant(s0), s0, opts)
    else:
        run = RealRun.along_ride(track, train, ride, t_start, opts)

    def add_springs(run):
        h, mbs = run.handles, run.mbs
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

    run.build(before_assemble=add_springs if springs else None)
    if not springs:
        run.settle()
    return run.SC, run.mbs


def _solver_only(track, train, ride, t_start, case):
    """One solver-only run: dict of wall/CPU time, Newton statistics and contact calls."""
    SC, mbs = _build(track, train, ride, t_start, tangential=(case == "creep"), springs=(case == "floor"))
    solver = SolverOptions()
    ss = ride_settings(solver, DURATION)
    if solver.extrapolated_newton_start:    # the ride's Newton start, for ours and the floor alike
        NewtonStart(mbs, solver.spectral_radius).install(mbs, ss, train, solver)
    with _benchlib.ContactCounter() as cc:
        res = _benchlib.solve_timed(mbs, ss)
    res.update(calls=cc.forces, call_s=cc.seconds, jac_calls=cc.jacobians, jac_s=cc.jacobian_seconds)
    return res


def main(out_dir="out/bench", quick=False) -> dict:
    global DURATION
    if quick:   # 50 ms runs
        DURATION = 0.05
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    track = _benchlib.track()
    res = {"s_start": S_START, "duration": DURATION, "step": DEFAULT_STEP}
    for model in (("default",) if quick else ("default", "long")):   # quick: 3 cars only
        train, ride = _benchlib.train(model), _benchlib.ride(model)
        t_start = _benchlib.time_at(S_START, model)
        n = train.n_cars
        best = {}
        e2e = None                     # the best end-to-end creep run: (wall RTF, result, marks)
        for _ in range(REPEAT):        # interleaved: each case sees the same load
            for case in ("normal", "creep", "floor"):
                r = _solver_only(track, train, ride, t_start, case)
                if case not in best or r["wall_s"] < best[case]["wall_s"]:
                    best[case] = r
                best[case]["cpu_best_s"] = min(best[case].get("cpu_best_s", np.inf), r["cpu_s"])
            rr, m = _benchlib.run_window(t_start, DURATION, model=model, tangential=True)
            if e2e is None or m["rtf_end_to_end"] > e2e[0]:
                e2e = (m["rtf_end_to_end"], rr, m)
        for case in ("normal", "creep", "floor"):
            key = "floor" if case == "floor" else f"solver_{case}"
            res[f"rtf_{key}_{n}"] = DURATION / best[case]["wall_s"]
            res[f"rtf_{key}_cpu_{n}"] = DURATION / best[case]["cpu_best_s"]
            res[f"newton_per_step_{case}_{n}"] = best[case]["newton_per_step"]
            res[f"jacobians_{case}_{n}"] = best[case]["jacobians"]
        res[f"ratio_ours_over_floor_{n}"] = res[f"rtf_floor_{n}"] / res[f"rtf_solver_creep_{n}"]
        res[f"ratio_ours_over_floor_cpu_{n}"] = res[f"rtf_floor_cpu_{n}"] / res[f"rtf_solver_creep_cpu_{n}"]
        cr = best["creep"]
        res[f"contact_calls_per_step_{n}"] = cr["calls"] / cr["steps"]
        res[f"contact_us_per_call_{n}"] = 1e6 * cr["call_s"] / max(cr["calls"], 1)
        res[f"contact_share_of_solver_wall_{n}"] = cr["call_s"] / cr["wall_s"]
        res[f"contact_jacobian_ms_{n}"] = 1e3 * cr["jac_s"] / max(cr["jac_calls"], 1)
        res[f"newton_iteration_us_{n}"] = 1e6 * cr["wall_s"] / (cr["steps"] * cr["newton_per_step"])
        res[f"solver_timers_creep_{n}"] = cr["timers"]
        # the same run with contact forces and Jacobians free (same Newton
        # iterations): the most any speed-up of the contact itself can give
        res[f"rtf_solver_without_contact_{n}"] = DURATION / max(cr["wall_s"] - cr["call_s"] - cr["jac_s"], 1e-9)
        r, m = _benchlib.run_window(t_start, DURATION, model=model, tangential=False)
        res[f"rtf_simulate_normal_{n}"] = m["rtf_end_to_end"]
        res[f"rtf_stepping_normal_{n}"] = m["rtf_stepping"]
        _, r, m = e2e                  # the creep run: best of the interleaved rounds
        res[f"rtf_simulate_creep_{n}"] = m["rtf_end_to_end"]
        res[f"rtf_stepping_creep_{n}"] = m["rtf_stepping"]
        res[f"speed_range_{n}"] = m["speed_range"]
        # simulate()'s phases of the creep run (metadata["timings"]) and its
        # whole cost against the solver alone: issue 26's goal is >= 0.85
        timings = r.metadata["timings"]
        res[f"simulate_timings_creep_{n}"] = timings
        res[f"ratio_simulate_over_solver_cpu_{n}"] = (
            DURATION / sum(t["cpu_s"] for t in timings.values())) / res[f"rtf_solver_creep_cpu_{n}"]
    if not quick:
        res["cost_6_over_3"] = res["rtf_simulate_creep_3"] / res["rtf_simulate_creep_6"]
    (out / "bench_real.json").write_text(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    a = _benchlib.parse_bench_args(__doc__)
    for k, v in main(a.out, quick=a.quick).items():
        print(f"{k:36s} {v}")

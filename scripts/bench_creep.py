"""Cost of Polach's creep law against the normal-force law, compiled.

``main(out_dir) -> dict``: evaluations per second of
:func:`coaster_exudyn.contact.polach.polach_force` in a numba loop over
1e6 random wheel states, of the running-wheel normal law F = k delta^n
(written inline here), and of the whole tangential chain per wheel (Hertz
ellipse + Kalker coefficients + Polach); reported as cost ratios to the
normal law. Only the ratios within one run mean much on a shared machine.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from numba import njit

from coaster_exudyn.contact.hertz import hertz_semi_axes
from coaster_exudyn.contact.kalker import kalker_coefficients
from coaster_exudyn.contact.polach import POLACH_STEEL_DRY, polach_force


@njit  # no disk cache: loaded by file path, numba cannot find "<dynamic>" on reload
def _loop_normal(delta, k, n):
    acc = 0.0
    for i in range(delta.shape[0]):
        d = delta[i]
        if d > 0.0:
            acc += k * d ** n
    return acc


@njit  # no disk cache: loaded by file path, numba cannot find "<dynamic>" on reload
def _loop_polach(Q, sx, sy, psi, V, a, b, G, c11, c22, c23, mu0, A, B, kA, kS):
    acc = 0.0
    for i in range(Q.shape[0]):
        fx, fy = polach_force(Q[i], sx[i], sy[i], psi[i], V[i], a, b, G, c11, c22, c23,
                              mu0, A, B, kA, kS)
        acc += fx + fy
    return acc


@njit  # no disk cache: loaded by file path, numba cannot find "<dynamic>" on reload
def _loop_chain(Q, sx, sy, psi, V, R_w, R_R, E_star, G, nu, mu0, A, B, kA, kS):
    acc = 0.0
    for i in range(Q.shape[0]):
        a, b = hertz_semi_axes(Q[i], R_w, R_R, E_star)
        c11, c22, c23 = kalker_coefficients(a / b, nu)
        fx, fy = polach_force(Q[i], sx[i], sy[i], psi[i], V[i], a, b, G, c11, c22, c23,
                              mu0, A, B, kA, kS)
        acc += fx + fy
    return acc


def _best_time(fn, args, repeat=3):
    fn(*args)  # compile or load from cache outside the timing
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def main(out_dir, n_states: int = 1_000_000, quick: bool = False) -> dict:
    if quick:
        n_states = min(n_states, 1000)
    rng = np.random.default_rng(5)
    Q = rng.uniform(500.0, 8000.0, n_states)
    sx = rng.normal(0.0, 0.01, n_states)
    sy = rng.normal(0.0, 0.01, n_states)
    psi = rng.normal(0.0, 0.5, n_states)
    V = rng.uniform(1.0, 40.0, n_states)
    delta = rng.uniform(-1e-3, 5e-3, n_states)
    params = POLACH_STEEL_DRY.kernel_args()  # falling friction: exp() is evaluated

    t_normal = _best_time(_loop_normal, (delta, 2.0e7, 1.5))
    t_polach = _best_time(_loop_polach, (Q, sx, sy, psi, V, 0.017, 0.013, 2.7e7,
                                         5.4, 4.5, 2.0) + params)
    t_chain = _best_time(_loop_chain, (Q, sx, sy, psi, V, 0.1, 0.0635, 5.2e7, 2.7e7, 0.48)
                         + params)
    result = {
        "n_states": n_states,
        "normal_evals_per_s": n_states / t_normal,
        "polach_evals_per_s": n_states / t_polach,
        "chain_evals_per_s": n_states / t_chain,
        "polach_over_normal_cost": t_polach / t_normal,
        "chain_over_normal_cost": t_chain / t_normal,
    }
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_creep.json").write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _benchlib
    a = _benchlib.parse_bench_args(__doc__)
    print(main(a.out, quick=a.quick))

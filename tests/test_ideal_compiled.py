"""The compiled ideal ride (ideal/_ride_kernel.py) against scipy's solve_ivp
(DOP853, rtol 1e-11) on the same right-hand side: scipy stays only here, as
the reference (issue 26)."""
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from coaster_exudyn.ideal import _ride_kernel as K
from coaster_exudyn.ideal import ride_laws as laws
from coaster_exudyn.ideal import simulate_ride
from coaster_exudyn.ideal.dynamics import ride_model, tabulate
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

from conftest import ROOT, track_from_file
from test_ideal_stalls import HILL


def reference_ride(track, train, tab, s_start, v_start, s_end):
    """solve_ivp DOP853 at rtol 1e-11, atol 1e-10 (the tolerances of the
    former implementation) on the compiled right-hand side, with the same
    stop and end events: (solution, event kind or None)."""
    model = ride_model(tab, train, track.drives)

    def rhs(t, y):
        a, q_drive, q_diss = K.ride_rhs(y[0], y[1], model)
        return [y[1], a, q_diss * y[1], q_drive * y[1]]

    def stop(t, y):
        return y[1] - laws.STALL_SPEED
    stop.terminal, stop.direction = True, -1

    def end(t, y):
        return y[0] - s_end
    end.terminal, end.direction = True, 1
    events = [stop, end]
    if not track.closed:
        def bounds(t, y):
            return min(y[0] - tab.s_min, tab.s_max - y[0])
        bounds.terminal, bounds.direction = True, -1
        events.append(bounds)
    sol = solve_ivp(rhs, (0.0, 1e5), [s_start, v_start, 0.0, 0.0], method="DOP853",
                    rtol=1e-11, atol=1e-10, max_step=0.1, dense_output=True, events=events)
    assert sol.status == 1
    hit = [k for k, te in zip(("stop", "end", "bounds"), sol.t_events) if len(te)]
    return sol, hit[0]


def test_dormand_prince_coefficients_satisfy_the_order_conditions():
    """All 17 conditions of order 5 for the solution weights and the 8 of
    order 4 for the embedded weights (Hairer, Norsett, Wanner, Table II.2.2),
    in exact rationals of the floats: a mistyped coefficient fails."""
    tab = K.TABLEAU
    c = [Fraction(x).limit_denominator(10 ** 7) for x in tab[:6, 0]]
    A = [[Fraction(x).limit_denominator(10 ** 7) for x in tab[i, 1:7]] + [Fraction(0)]
         for i in range(6)]
    b5 = [Fraction(x).limit_denominator(10 ** 7) for x in tab[6, 1:7]]
    e = [Fraction(x).limit_denominator(10 ** 7) for x in K.ERROR_WEIGHTS]
    # the 4th order weights act on the 7 stages, the 7th being the 5th order solution
    b4 = [bi - ei for bi, ei in zip(b5 + [Fraction(0)], e)]
    A7 = A + [b5 + [Fraction(0)]]
    c7 = c + [Fraction(1)]
    for i in range(6):
        assert sum(A[i]) == c[i]
    assert sum(A7[6]) == 1

    def conditions(b, A, c, order):
        n = len(b)
        Ac = [sum(A[i][j] * c[j] for j in range(n)) for i in range(n)]
        Ac2 = [sum(A[i][j] * c[j] ** 2 for j in range(n)) for i in range(n)]
        Ac3 = [sum(A[i][j] * c[j] ** 3 for j in range(n)) for i in range(n)]
        AAc = [sum(A[i][j] * Ac[j] for j in range(n)) for i in range(n)]
        AAc2 = [sum(A[i][j] * Ac2[j] for j in range(n)) for i in range(n)]
        AcAc = [sum(A[i][j] * c[j] * Ac[j] for j in range(n)) for i in range(n)]
        AAAc = [sum(A[i][j] * AAc[j] for j in range(n)) for i in range(n)]
        S = lambda f: sum(b[i] * f(i) for i in range(n))  # noqa: E731
        out = [(S(lambda i: 1), 1), (S(lambda i: c[i]), Fraction(1, 2)),
               (S(lambda i: c[i] ** 2), Fraction(1, 3)), (S(lambda i: Ac[i]), Fraction(1, 6)),
               (S(lambda i: c[i] ** 3), Fraction(1, 4)), (S(lambda i: c[i] * Ac[i]), Fraction(1, 8)),
               (S(lambda i: Ac2[i]), Fraction(1, 12)), (S(lambda i: AAc[i]), Fraction(1, 24))]
        if order == 5:
            out += [(S(lambda i: c[i] ** 4), Fraction(1, 5)),
                    (S(lambda i: c[i] ** 2 * Ac[i]), Fraction(1, 10)),
                    (S(lambda i: c[i] * Ac2[i]), Fraction(1, 15)),
                    (S(lambda i: c[i] * AAc[i]), Fraction(1, 30)),
                    (S(lambda i: Ac[i] ** 2), Fraction(1, 20)),
                    (S(lambda i: Ac3[i]), Fraction(1, 20)),
                    (S(lambda i: AcAc[i]), Fraction(1, 40)),
                    (S(lambda i: AAc2[i]), Fraction(1, 60)),
                    (S(lambda i: AAAc[i]), Fraction(1, 120))]
        return out

    for got, want in conditions(b5, A, c, 5):
        assert got == want
    for got, want in conditions(b4, A7, c7, 4):
        assert got == want
    # the embedded pair differs (else there is no error estimate)
    assert any(ei != 0 for ei in e)


@pytest.fixture(scope="module")
def default_train():
    return Train.from_file(ROOT / "models" / "default.toml")


@pytest.mark.parametrize("model_file", ["default.toml", "long.toml"])
def test_compiled_lap_matches_solve_ivp(model_file):
    track = track_from_file(ROOT / "tracks" / "demo.toml")
    train = Train.from_file(ROOT / "models" / model_file)
    tab = tabulate(track, train)
    s0 = 21.0
    ride = simulate_ride(track, train, s_start=s0, v_start=0.0, laps=1, tables=tab)
    sol, hit = reference_ride(track, train, tab, s0, 0.0, s0 + track.length)
    assert hit == "end" and not ride.stalled
    # issue 26's bounds for the compiled ride (measured on the default train:
    # 8e-10 relative and 0.07 mm at the default rtol 1e-10)
    assert abs(ride.t[-1] - sol.t[-1]) <= 1e-6 * sol.t[-1]
    inner = ride.t < min(ride.t[-1], sol.t[-1])
    assert np.abs(sol.sol(ride.t[inner])[0] - ride.s_z[inner]).max() <= 1e-3


def test_compiled_stall_station_matches_solve_ivp(tmp_path, default_train):
    path = tmp_path / "hill.toml"
    path.write_text(HILL)
    track = Track.from_file(path)
    tab = tabulate(track, default_train)
    ride = simulate_ride(track, default_train, s_start=15.0, v_start=0.0, s_end=track.length,
                         tables=tab, on_stall="flag")
    sol, hit = reference_ride(track, default_train, tab, 15.0, 0.0, track.length)
    assert hit == "stop" and ride.stalled
    # issue 26's bound for the stall station
    assert ride.stall_s == pytest.approx(sol.y[0, -1], abs=0.01)
    assert ride.stall_t == pytest.approx(sol.t[-1], abs=1e-3)

"""Polach's creep force law: limits of the published equations.

The expected values come from the limits that hold by construction
(Polach, Wear 258 (2005) 992-1000; Polach, Vehicle System Dynamics 33
suppl. (1999) 728-739) and from an independent, literal numpy transcription
of the published equations in this file, not from any code port.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from coaster_exudyn.contact.kalker import kalker_coefficients
from coaster_exudyn.contact.polach import (POLACH_PU_ON_STEEL, POLACH_STEEL_DRY,
                                           POLACH_STEEL_WET, PolachParameters,
                                           friction_coefficient, polach_force,
                                           polach_forces)
from coaster_exudyn.errors import InputError

# A running-wheel contact of the default size (a, b from Hertz at 3 kN).
Q = 3000.0
A_SEMI, B_SEMI = 0.0173, 0.0130
G = 2.7e7
C11, C22, C23 = kalker_coefficients(A_SEMI / B_SEMI, 0.48)
V = 10.0
GEOM = (A_SEMI, B_SEMI, G, C11, C22, C23)
BASIC = (0.4, 1.0, 0.0, 1.0, 1.0)   # mu0, A, B, kA = kS = 1: Kalker-consistent


def force(sx, sy, psi, params=BASIC, q=Q, v=V, geom=GEOM):
    return polach_force(q, sx, sy, psi, v, *geom, *params)


def creepage_for_eps(eps, c=C11, mu=0.4):
    """Creepage giving the gradient eps (Polach 2005 eq. 7) in the basic case."""
    return eps * Q * mu / (0.25 * G * math.pi * A_SEMI * B_SEMI * c)


def published_polach(q, sx, sy, psi, v, a, b, g, c11, c22, c23, mu0, A, B, kA, kS):
    """Literal transcription of Polach 1999/2005 (force along the creepage)."""
    syc = sy + psi * a if abs(sy + psi * a) > abs(sy) else sy
    sc = math.hypot(sx, syc)
    mu = mu0 * ((1 - A) * math.exp(-B * sc * abs(v)) + A)
    cjj = math.sqrt((c11 * sx / sc) ** 2 + (c22 * syc / sc) ** 2)
    eps = 0.25 * g * math.pi * a * b * cjj * sc / (q * mu)
    F = 2 * q * mu / math.pi * (kA * eps / (1 + (kA * eps) ** 2) + math.atan(kS * eps))
    ks = 1 + 6.3 * (1 - math.exp(-a / b))
    eps_m = 8 / 3 * g * b * math.sqrt(a * b) * c23 * abs(syc) / (q * mu * ks)
    delta = (eps_m ** 2 - 1) / (eps_m ** 2 + 1)
    km = abs(eps_m) * (delta ** 3 / 3 - delta ** 2 / 2 + 1 / 6) - math.sqrt((1 - delta ** 2) ** 3) / 3
    fys = -9 / 16 * a * q * mu * km * ks * psi / sc
    return F * sx / sc, F * sy / sc + fys


@pytest.mark.parametrize("direction", ["x", "y"])
def test_small_creepage_tends_to_kalker_linear(direction):
    # eps = 1e-3: the series of Polach's bracket is 2 eps - (4/3) eps^3, so
    # the relative deviation from the linear law is (2/3) eps^2 ~ 7e-7;
    # 1e-5 leaves room for rounding and fails for any wrong factor.
    if direction == "x":
        s = creepage_for_eps(1e-3, C11)
        fx, fy = force(s, 0.0, 0.0)
        assert fx == pytest.approx(-G * A_SEMI * B_SEMI * C11 * s, rel=1e-5)
        assert fy == 0.0
    else:
        s = creepage_for_eps(1e-3, C22)
        fx, fy = force(0.0, s, 0.0)
        assert fy == pytest.approx(-G * A_SEMI * B_SEMI * C22 * s, rel=1e-5)
        assert fx == 0.0


def test_kalker_linear_combined_creep_and_spin():
    # Kalker's linear law F_y = G c^2 (c22 sy + c c23 psi) for small sy and
    # psi of the same sign (Polach's s_yC branch). Second-order terms of
    # size eps ~ 1e-3 relative remain; tolerance 1e-4.
    sy = creepage_for_eps(1e-3, C22)
    psi = 0.5 * sy / A_SEMI
    c = math.sqrt(A_SEMI * B_SEMI)
    _, fy = force(0.0, sy, psi)
    assert fy == pytest.approx(-G * c * c * (C22 * sy + c * C23 * psi), rel=1e-4)


def test_pure_spin_small_tends_to_kalker_linear():
    # eps_M ~ 1e-4: F_yS = G c^3 c23 psi / (1 + eps_M^2)^2, deviation 2e-8.
    psi = 1e-3
    _, fy = force(0.0, 0.0, psi)
    c = math.sqrt(A_SEMI * B_SEMI)
    assert fy == pytest.approx(-G * c ** 3 * C23 * psi, rel=1e-6)


@pytest.mark.parametrize("kA,kS", [(1.0, 0.4), (0.3, 0.1), (0.8, 0.8)])
def test_initial_slope_scaled_by_mean_of_kA_kS(kA, kS):
    # Same series argument as above: (kA^3 + kS^3/3) eps^2 relative < 1e-6.
    s = creepage_for_eps(1e-3, C11)
    fx, _ = force(s, 0.0, 0.0, params=(0.4, 1.0, 0.0, kA, kS))
    assert fx == pytest.approx(-(kA + kS) / 2 * G * A_SEMI * B_SEMI * C11 * s, rel=1e-5)


@pytest.mark.parametrize("params", [BASIC, POLACH_STEEL_DRY.kernel_args(),
                                    POLACH_STEEL_WET.kernel_args()])
def test_large_creepage_tends_to_coulomb_with_falling_friction(params):
    # At eps ~ 1e6 the bracket is pi/2 - (1/kS - 1/kA)/eps: relative gap
    # below 1e-5 for kS >= 0.1. mu is evaluated at w = s V as published.
    s = 0.8
    fx, fy = force(s, 0.6 * s, 0.0, params=params, q=1.0)  # Q = 1 N: eps huge
    mu = friction_coefficient(math.hypot(s, 0.6 * s) * V, *params[:3])
    assert math.hypot(fx, fy) == pytest.approx(1.0 * mu, rel=1e-4)
    assert fy / fx == pytest.approx(0.6, rel=1e-12)   # force along the creepage


def test_friction_falls_to_A_mu0():
    mu0, A, B = POLACH_STEEL_DRY.kernel_args()[:3]
    assert friction_coefficient(0.0, mu0, A, B) == mu0
    assert friction_coefficient(1e3, mu0, A, B) == pytest.approx(A * mu0, rel=1e-12)


def test_matches_literal_published_equations():
    # The kernel evaluates K_M by an algebraically identical closed form;
    # both agree to rounding (1e-9 relative, the published form loses a few
    # digits to cancellation at small and large eps_M) wherever the
    # published force dissipates. Where it would feed the slip (sy and psi
    # of opposite signs, px sx + py sy < 0), the kernel bounds the spin
    # force so that the power is zero and Fx is unchanged (module docstring).
    rng = np.random.default_rng(11)
    n_bounded = 0
    for _ in range(300):
        sx, sy = rng.normal(0, 0.02, 2)
        psi = rng.normal(0, 1.0)
        params = POLACH_STEEL_DRY.kernel_args()
        fx, fy = force(sx, sy, psi, params=params)
        px, py = published_polach(Q, sx, sy, psi, V, *GEOM, *params)
        assert fx == pytest.approx(-px, rel=1e-9, abs=1e-9)
        if px * sx + py * sy >= 0.0:
            assert fy == pytest.approx(-py, rel=1e-9, abs=1e-9)
        else:
            n_bounded += 1
            # zero power to rounding of the two products (1e-9 of each)
            assert abs(fx * sx + fy * sy) <= 1e-9 * (abs(fx * sx) + abs(fy * sy)) + 1e-15
    assert 0 < n_bounded < 150     # both branches are exercised


def test_creep_power_never_positive_over_random_states():
    # Issue 10: with Polach's spin force and no spin moment the power
    # F . v_slip could be positive (+1.4 W measured at sy = 1e-3,
    # psi = -0.5 1/m). After the dissipation bound Fx sx + Fy sy <= 0 for
    # every state: the force on the wheel never feeds the slip. Bound:
    # 1e-12 of |F| |s| for rounding.
    rng = np.random.default_rng(2026)
    for params in (POLACH_STEEL_DRY.kernel_args(), POLACH_STEEL_WET.kernel_args(), BASIC):
        for _ in range(3000):
            sx, sy = rng.normal(0, 10.0 ** rng.uniform(-4, -0.5), 2)
            psi = rng.normal(0, 10.0 ** rng.uniform(-2, 1.5))
            fx, fy = force(sx, sy, psi, params=params)
            scale = math.hypot(fx, fy) * math.hypot(sx, sy)
            assert fx * sx + fy * sy <= 1e-12 * scale + 1e-300, (sx, sy, psi, fx, fy)
    # the reported case itself: sy = 1e-3 and psi = -0.5 1/m
    fx, fy = force(0.0, 1e-3, -0.5)
    assert fy * 1e-3 <= 0.0


def test_force_opposes_slip_and_is_odd():
    rng = np.random.default_rng(3)
    for _ in range(500):
        sx, sy = rng.normal(0, 0.05, 2)
        psi = rng.normal(0, 2.0)
        fx, fy = force(sx, sy, psi)
        mx, my = force(-sx, -sy, -psi)
        assert (mx, my) == pytest.approx((-fx, -fy), rel=1e-12, abs=1e-12)
        f0x, f0y = force(sx, sy, 0.0)
        assert f0x * sx + f0y * sy < 0.0   # dissipative without spin
        # Without spin, odd in each creepage separately.
        assert force(-sx, sy, 0.0)[0] == pytest.approx(-f0x, rel=1e-12)
        assert force(sx, -sy, 0.0)[1] == pytest.approx(-f0y, rel=1e-12)


def test_spin_force_zero_at_zero_spin_and_odd_in_spin():
    rng = np.random.default_rng(4)
    for sx in (0.0, 0.003, -0.02):
        assert force(sx, 0.0, 0.0)[1] == 0.0
        for psi in rng.uniform(-5, 5, 20):
            fy_p = force(sx, 0.0, psi)[1]
            fy_m = force(sx, 0.0, -psi)[1]
            assert fy_p == pytest.approx(-fy_m, rel=1e-12)
            assert fy_p * psi < 0.0   # opposes the spin's leading-edge slip


def test_rolling_backwards_mirrors_spin():
    # Mirroring the contact (h -> -h, l -> -l) equals reversing the spin.
    for sx, sy, psi in [(0.01, 0.004, 1.5), (-0.002, 0.01, -0.7)]:
        assert force(sx, sy, psi, v=-V) == pytest.approx(force(sx, sy, -psi, v=V), rel=1e-12)


def test_magnitude_never_exceeds_q_mu0():
    # Random states over a wide range of ellipses, creepages and spins;
    # the bound is strict for Polach's creep part by construction and holds
    # for the spin part over a/b in [0.2, 5] (checked here, not assumed).
    rng = np.random.default_rng(2026)
    n = 20000
    ab = np.exp(rng.uniform(np.log(0.2), np.log(5.0), n))
    a = 0.015 * np.sqrt(ab)
    b = 0.015 / np.sqrt(ab)
    c = np.array([kalker_coefficients(r, 0.48) for r in ab])
    sets = np.array([p.kernel_args() for p in (POLACH_PU_ON_STEEL, POLACH_STEEL_DRY,
                                               POLACH_STEEL_WET)])
    p = sets[rng.integers(0, 3, n)]
    q = rng.uniform(10.0, 3e4, n)
    sx = rng.normal(0, 1, n) * 10.0 ** rng.uniform(-5, 0, n)
    sy = rng.normal(0, 1, n) * 10.0 ** rng.uniform(-5, 0, n)
    psi = rng.normal(0, 1, n) * 10.0 ** rng.uniform(-3, 2, n)
    v = rng.uniform(-40, 40, n)
    fx, fy = polach_forces(q, sx, sy, psi, v, a, b, G, c[:, 0], c[:, 1], c[:, 2],
                           p[:, 0], p[:, 1], p[:, 2], p[:, 3], p[:, 4])
    assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))
    assert np.all(np.hypot(fx, fy) <= q * p[:, 0] * (1 + 1e-12))


def test_zero_creepage_and_no_contact_give_zero_without_nan():
    assert force(0.0, 0.0, 0.0) == (0.0, 0.0)
    assert polach_force(0.0, 0.01, 0.01, 1.0, V, *GEOM, *BASIC) == (0.0, 0.0)
    assert polach_force(Q, 0.01, 0.01, 1.0, V, 0.0, 0.0, G, C11, C22, C23, *BASIC) == (0.0, 0.0)
    # Approaching zero continuously: tiny creepages give tiny forces.
    fx, fy = force(1e-300, -1e-300, 1e-298)
    assert math.isfinite(fx) and math.isfinite(fy) and abs(fx) + abs(fy) < 1e-280


def test_vectorized_equals_scalar_kernel():
    rng = np.random.default_rng(9)
    sx, sy = rng.normal(0, 0.02, (2, 50))
    psi = rng.normal(0, 1, 50)
    fx, fy = polach_forces(Q, sx, sy, psi, V, *GEOM, *POLACH_STEEL_DRY.kernel_args())
    for i in range(50):
        assert (fx[i], fy[i]) == force(sx[i], sy[i], psi[i], params=POLACH_STEEL_DRY.kernel_args())


def test_parameters_validated_with_key_named():
    with pytest.raises(InputError, match="kS"):
        PolachParameters(mu0=0.4, A=0.5, B=0.1, kA=0.5, kS=0.6)
    with pytest.raises(InputError, match="polach.A"):
        PolachParameters(mu0=0.4, A=0.0, B=0.1, kA=1.0, kS=0.4)
    with pytest.raises(InputError, match="mu0"):
        PolachParameters(mu0=-0.1, A=0.5, B=0.1, kA=1.0, kS=0.4)
    with pytest.raises(InputError, match="B"):
        PolachParameters(mu0=0.4, A=0.5, B=-1.0, kA=1.0, kS=0.4)
    with pytest.raises(InputError) as err:
        PolachParameters.from_mapping({"mu0": 0.5, "kb": 1.0}, source="models/x.toml",
                                      where="running_wheel.polach")
    assert err.value.source == "models/x.toml"
    assert err.value.where == "running_wheel.polach.kb"
    with pytest.raises(InputError, match="kA"):
        PolachParameters.from_mapping({"kA": 1.5}, source="models/x.toml")
    p = PolachParameters.from_mapping({"mu0": 0.5}, base="pu_on_steel_basic")
    assert p.kernel_args() == (0.5,) + POLACH_PU_ON_STEEL.kernel_args()[1:]


def test_no_silent_default_set():
    """Issue 11: a missing key is an error naming it and its range unless the
    caller names a base set on purpose (the old reader filled it silently
    from the PU set, mu0 = 0.4, A = 1)."""
    with pytest.raises(InputError) as err:
        PolachParameters.from_mapping({"mu0": 0.5, "A": 0.4, "B": 0.6, "kA": 1.0},
                                      source="models/x.toml", where="wheel_types.side.polach")
    assert err.value.where == "wheel_types.side.polach.kS"
    assert "(0, 1] [-]" in str(err.value)
    with pytest.raises(InputError, match="steel_dry"):
        PolachParameters.from_mapping({}, base="steel_dri")


def test_replace_validates():
    """dataclasses.replace goes through validation (kS <= kA)."""
    import dataclasses
    with pytest.raises(InputError, match="kS <= kA"):
        dataclasses.replace(POLACH_STEEL_DRY, kA=0.3)


def test_range_message_names_bounds_and_unit():
    with pytest.raises(InputError) as err:
        PolachParameters(mu0=0.4, A=0.0, B=0.1, kA=1.0, kS=0.4)
    assert err.value.where == "polach.A"
    assert "out of range (0, 1] [-]" in str(err.value)

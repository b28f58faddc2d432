"""Kalker coefficients, Hertz ellipse, creepages, rolling resistance, scripts."""
from __future__ import annotations

import math

import numpy as np
import pytest

from coaster_exudyn.contact import creepage, hertz, kalker, polach, rolling_resistance
from coaster_exudyn.contact.creepage import (DEFAULT_V_EPS, creepages, creepages_array,
                                             regularized_speed, standstill_damping,
                                             tangential_speed)
from coaster_exudyn.contact.hertz import (POLYURETHANE_TREAD, STEEL, ElasticMaterial,
                                          combined_elastic_constants, hertz_semi_axes,
                                          hertz_semi_axes_array, hertz_semi_axes_exact)
from coaster_exudyn.contact.kalker import (KALKER_C11, KALKER_C22, KALKER_C23, KALKER_NU,
                                           KALKER_U, kalker_coefficients,
                                           kalker_coefficients_array)
from coaster_exudyn.contact.rolling_resistance import (
    C_RR_COASTER101_MID, offset_from_coefficient,
    rolling_resistance_torque, rolling_resistance_torques)
from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.errors import InputError

# ---------------------------------------------------------------- Kalker


def _ratio_of_row(u):
    return u if u <= 1.0 else 1.0 / (2.0 - u)


def test_kalker_table_reproduced_at_tabulated_points():
    # The abscissa 2 - b/a is recomputed from a/b = 1/g in floating point:
    # 1e-12 relative covers that round trip and nothing else.
    for i, u in enumerate(KALKER_U):
        for j, nu in enumerate(KALKER_NU):
            got = kalker_coefficients(_ratio_of_row(u), nu)
            want = (KALKER_C11[i, j], KALKER_C22[i, j], KALKER_C23[i, j])
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_kalker_known_values_circle_and_limit():
    # Circle, nu = 0.25 (Kalker's table, as reproduced in Johnson 1985 sect. 8.2).
    assert kalker_coefficients(1.0, 0.25) == pytest.approx((4.12, 3.67, 1.47), abs=1e-12)
    # Circle, nu = 0: c11 = c22 (no Poisson coupling), Kalker 3.40.
    c11, c22, _ = kalker_coefficients(1.0, 0.0)
    assert c11 == c22 == pytest.approx(3.40)
    # a/b -> 0: Kalker's closed form pi^2 / (4 (1 - nu)), pi^2 / 4; the
    # tabulated g = 0.1 row lies within 3 % of it (c22 at nu = 0.5 is 2.5 %
    # above: the approach to the limit is slow).
    for nu in (0.0, 0.25, 0.5):
        c11, c22, c23 = kalker_coefficients(0.0, nu)
        assert c11 == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=1e-12)
        assert c22 == pytest.approx(math.pi ** 2 / 4, rel=1e-12)
        assert c23 == 0.0
        c11_01, c22_01, _ = kalker_coefficients(0.1, nu)
        assert c11_01 == pytest.approx(c11, rel=0.03)
        assert c22_01 == pytest.approx(c22, rel=0.03)


def test_kalker_table_rows_monotone():
    # The coefficients grow with a/b and with nu in Kalker's table; a
    # mistyped entry typically breaks this. One published exception: c11 at
    # nu = 0.5 dips from 4.93 (a/b -> 0) to 4.80 at a/b = 0.3 before rising.
    for tab in (KALKER_C22, KALKER_C23):
        assert np.all(np.diff(tab, axis=0) > 0.0)
    assert np.all(np.diff(KALKER_C11[:, :2], axis=0) > 0.0)
    assert np.all(np.diff(KALKER_C11[3:, 2]) > 0.0)
    assert np.all(np.diff(KALKER_C11[:4, 2]) < 0.0)
    for tab in (KALKER_C11[1:], KALKER_C22[1:], KALKER_C23[1:]):
        assert np.all(np.diff(tab, axis=1) >= 0.0)


def test_kalker_interpolation_monotone_and_continuous():
    ab = np.concatenate([np.linspace(0.0, 1.0, 2001), 1.0 / np.linspace(1.0, 0.1, 2001)[1:]])
    for nu in (0.0, 0.1, 0.25, 0.3, 0.48, 0.5):
        c11, c22, c23 = kalker_coefficients_array(ab, nu)
        for c in (c11, c22, c23):
            steps = np.diff(c)
            # monotone up to rounding (c11: beyond the nu = 0.5 dip, a/b >= 0.3)
            mono = steps if c is not c11 else steps[ab[:-1] >= 0.3]
            assert np.all(mono >= -1e-12)
            # continuity: no step larger than the steepest table segment
            # (12.2 - 5.72 = 6.48 per row) times the abscissa step (<= 9e-4)
            assert np.max(steps) < 6.5 * 9e-4 / 0.1 * 1.01
    # Continuity across nu at a non-tabulated ratio.
    nus = np.linspace(0.0, 0.5, 501)
    c11, _, _ = kalker_coefficients_array(1.7, nus)
    assert np.all(np.diff(c11) > 0) and np.max(np.abs(np.diff(c11))) < 0.01


def test_kalker_clamped_outside_table():
    assert kalker_coefficients(50.0, 0.25) == kalker_coefficients(10.0, 0.25)
    assert kalker_coefficients(1.3, 0.7) == kalker_coefficients(1.3, 0.5)


def test_kalker_vectorized_equals_scalar():
    ab = np.array([0.05, 0.5, 1.0, 1.33, 7.0])
    c = kalker_coefficients_array(ab, 0.48)
    for i, r in enumerate(ab):
        assert tuple(x[i] for x in c) == kalker_coefficients(r, 0.48)

# ---------------------------------------------------------------- Hertz


E_STAR, G_COMB, NU_COMB = combined_elastic_constants(POLYURETHANE_TREAD.E, POLYURETHANE_TREAD.nu,
                                                     STEEL.E, STEEL.nu)


def test_hertz_circle_closed_form():
    # Equal radii: gap r^2 / (2 R_w), a circle of radius (3 Q R_w / (4 E*))^(1/3)
    # (Johnson 1985 sect. 4.2); Hamrock-Brewe is exact there.
    Q, R = 3000.0, 0.1
    radius = (3 * Q * R / (4 * E_STAR)) ** (1 / 3)
    for a, b in (hertz_semi_axes(Q, R, R, E_STAR), hertz_semi_axes_exact(Q, R, R, E_STAR)):
        assert a == pytest.approx(radius, rel=1e-12)
        assert b == pytest.approx(radius, rel=1e-12)


def test_hertz_exact_satisfies_hertz_ellipticity_relation():
    # The ellipticity equation (Johnson 1985 sect. 4.2), solved to 1e-14: residual check.
    from scipy.special import ellipe, ellipk
    for alpha in (1.2, 3.0, 30.0):
        k = hertz.hertz_ellipticity_exact(alpha)
        m = 1 - 1 / k ** 2
        ratio = (k * k * ellipe(m) - ellipk(m)) / (ellipk(m) - ellipe(m))
        assert ratio == pytest.approx(alpha, rel=1e-9)


@pytest.mark.parametrize("alpha", [1.0, 1.2, 1.575, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0])
@pytest.mark.parametrize("wheel_bigger", [True, False])
def test_hertz_approximation_against_exact(alpha, wheel_bigger):
    # Hamrock & Brewe 1983 quote a few per cent; measured here: semi-axes
    # within 2.7 % and a b within 1.6 % over 1..100. Tolerances 3 % / 2 %.
    Q = 3000.0
    R_w, R_R = (0.1 * alpha, 0.1) if wheel_bigger else (0.1, 0.1 * alpha)
    a, b = hertz_semi_axes(Q, R_w, R_R, E_STAR)
    ae, be = hertz_semi_axes_exact(Q, R_w, R_R, E_STAR)
    assert a == pytest.approx(ae, rel=0.03)
    assert b == pytest.approx(be, rel=0.03)
    assert a * b == pytest.approx(ae * be, rel=0.02)
    # The longer axis lies along the larger radius.
    assert (a >= b) == (R_w >= R_R)


def test_hertz_load_scaling_and_no_contact():
    a1, b1 = hertz_semi_axes(1000.0, 0.1, 0.0635, E_STAR)
    a8, b8 = hertz_semi_axes(8000.0, 0.1, 0.0635, E_STAR)
    assert a8 / a1 == pytest.approx(2.0, rel=1e-12)   # a ~ Q^(1/3)
    assert b8 / b1 == pytest.approx(2.0, rel=1e-12)
    assert hertz_semi_axes(0.0, 0.1, 0.0635, E_STAR) == (0.0, 0.0)
    assert hertz_semi_axes(-5.0, 0.1, 0.0635, E_STAR) == (0.0, 0.0)


def test_hertz_vectorized_equals_scalar():
    Q = np.array([100.0, 3000.0, 2e4])
    a, b = hertz_semi_axes_array(Q, 0.1, 0.0635, E_STAR)
    for i in range(3):
        assert (a[i], b[i]) == hertz_semi_axes(Q[i], 0.1, 0.0635, E_STAR)


def test_combined_elastic_constants():
    # Same material: E* = E / (2 (1 - nu^2)), G = G1, nu = nu1 (Kalker 1990).
    E_star, G, nu = combined_elastic_constants(STEEL.E, STEEL.nu, STEEL.E, STEEL.nu)
    assert E_star == pytest.approx(STEEL.E / (2 * (1 - STEEL.nu ** 2)), rel=1e-14)
    assert G == pytest.approx(STEEL.G, rel=1e-14)
    assert nu == pytest.approx(STEEL.nu, rel=1e-14)
    # PU on steel: the rail is rigid by comparison (G2/G1 ~ 6000), so
    # G -> 2 G_PU and nu -> nu_PU to within the modulus ratio (3e-4).
    assert G_COMB == pytest.approx(2 * POLYURETHANE_TREAD.G, rel=1e-3)
    assert NU_COMB == pytest.approx(POLYURETHANE_TREAD.nu, rel=1e-3)
    assert E_STAR == pytest.approx(POLYURETHANE_TREAD.E / (1 - POLYURETHANE_TREAD.nu ** 2), rel=1e-3)


def test_material_validation_names_key():
    with pytest.raises(InputError, match="tread.nu"):
        ElasticMaterial(E=4e7, nu=0.5, name="tread")
    with pytest.raises(InputError, match="E"):
        ElasticMaterial(E=-1.0, nu=0.3)

# ---------------------------------------------------------------- creepages


def _frame(t_R, y_w):
    n = np.cross(t_R, y_w)
    n /= np.linalg.norm(n)
    return n, np.cross(y_w, n)


def test_creepages_definitions_and_frame():
    t_R = np.array([1.0, 0.0, 0.0])
    y_w = np.array([0.0, 1.0, 0.0])
    n, h = _frame(t_R, y_w)
    assert np.allclose(n, [0, 0, 1]) and np.allclose(h, [1, 0, 0])
    v_k = np.array([0.02, -0.01, 0.0])
    omega = np.array([0.0, 100.0, 0.3])   # rolling about y_w gives no spin
    V = 10.0
    sx, sy, psi = creepages(v_k, omega, n, h, V, DEFAULT_V_EPS)
    Vr = math.sqrt(V ** 2 + DEFAULT_V_EPS ** 2)
    # l = n x h equals y_w: sy is the slip along the wheel axis.
    assert (sx, sy, psi) == pytest.approx((0.02 / Vr, -0.01 / Vr, 0.3 / Vr), rel=1e-14)
    # Regularization error at ride speed: v_eps^2 / (2 V^2) = 5e-5.
    assert sx == pytest.approx(0.02 / V, rel=6e-5)


def test_creepages_rotated_frame():
    rng = np.random.default_rng(1)
    for _ in range(20):
        t_R = rng.normal(size=3)
        t_R /= np.linalg.norm(t_R)
        y_w = rng.normal(size=3)
        y_w -= y_w.dot(t_R) * t_R      # wheel axis perpendicular to the rail
        y_w /= np.linalg.norm(y_w)
        n, h = _frame(t_R, y_w)
        v_k, omega = rng.normal(size=(2, 3))
        sx, sy, psi = creepages(v_k, omega, n, h, 5.0, 0.1)
        Vr = math.hypot(5.0, 0.1)
        assert sy == pytest.approx(v_k.dot(y_w) / Vr, rel=1e-10, abs=1e-14)
        assert sx == pytest.approx(v_k.dot(h) / Vr, rel=1e-10, abs=1e-14)
        assert psi == pytest.approx(omega.dot(n) / Vr, rel=1e-10, abs=1e-14)


def test_creepages_finite_at_standstill():
    n, h = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
    sx, sy, psi = creepages(np.array([1e-3, 0, 0]), np.array([0, 0, 0.01]), n, h, 0.0, 0.1)
    assert (sx, sy, psi) == pytest.approx((1e-2, 0.0, 0.1), rel=1e-14)
    assert regularized_speed(0.0, 0.1) == 0.1


def test_tangential_speed_removes_normal_component():
    n = np.array([0.0, 0.6, 0.8])
    assert tangential_speed(np.array([3.0, 0.0, 0.0]) + 7.0 * n, n) == pytest.approx(3.0, rel=1e-14)


def test_creepages_vectorized_equals_scalar():
    rng = np.random.default_rng(5)
    v, w = rng.normal(size=(2, 4, 3))
    n = np.tile([0.0, 0, 1], (4, 1))
    h = np.tile([1.0, 0, 0], (4, 1))
    V = np.array([0.0, 1.0, 5.0, 30.0])
    out = creepages_array(v, w, n, h, V)
    for i in range(4):
        assert tuple(o[i] for o in out) == creepages(v[i], w[i], n[i], h[i], V[i], DEFAULT_V_EPS)


def test_standstill_creep_force_is_bounded_damper():
    # At V = 0 a slip velocity of 0.1 mm/s is in the linear range (saturation
    # near 4 mm/s for the default wheel), so F = -d v_slip to the series error
    # (2/3) eps^2 < 1e-3; at 1 m/s slip the force is bounded by Q mu0.
    Q, a, b = 3000.0, 0.0173, 0.0130
    c11, c22, c23 = kalker_coefficients(a / b, NU_COMB)
    d = standstill_damping(G_COMB, a, b, c11)
    args = polach.POLACH_PU_ON_STEEL.kernel_args()
    n, h = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
    for v_slip in (1e-4, 1.0):
        sx, sy, psi = creepages(np.array([v_slip, 0, 0]), np.zeros(3), n, h, 0.0, DEFAULT_V_EPS)
        fx, fy = polach.polach_force(Q, sx, sy, psi, 0.0, a, b, G_COMB, c11, c22, c23, *args)
        if v_slip < 1e-3:
            assert fx == pytest.approx(-d * v_slip, rel=1e-3)
        assert abs(fx) <= Q * args[0]

# ---------------------------------------------------------------- rolling resistance


def test_rolling_resistance_torque():
    e = offset_from_coefficient(C_RR_COASTER101_MID, 0.1)
    assert e == pytest.approx(1.35e-3)
    F_N = 3000.0
    # Full value above 0.3 m/s: tanh(100) = 1 to rounding.
    M = rolling_resistance_torque(F_N, e, 10.0, 0.1)
    assert M == pytest.approx(-C_RR_COASTER101_MID * 0.1 * F_N, rel=1e-12)
    assert M / 0.1 / F_N == pytest.approx(-0.0135)   # force ratio e / R_w within 0.009..0.018
    assert rolling_resistance_torque(F_N, e, 0.0, 0.1) == 0.0
    assert rolling_resistance_torque(F_N, e, -10.0, 0.1) == -M
    assert rolling_resistance_torque(-1.0, e, 10.0, 0.1) == 0.0
    V = np.linspace(-2, 2, 41)
    Ms = rolling_resistance_torques(F_N, e, V)
    assert np.all(Ms * V <= 0.0)        # dissipative (omega has the sign of V)
    assert np.all(np.abs(np.diff(Ms)) < e * F_N * 0.1 / 0.1 * 1.01)   # Lipschitz e F_N / v_eps
    for i in range(V.size):
        assert Ms[i] == pytest.approx(rolling_resistance_torque(F_N, e, V[i], 0.1), rel=1e-14)


def test_offset_torque_is_about_minus_wheel_axis():
    # (e h) x (F_N n) = -e F_N y_w when h = y_w x n.
    y_w = np.array([0.0, 1.0, 0.0])
    n = np.array([0.0, 0.0, 1.0])
    h = np.cross(y_w, n)
    e, F_N = 1.35e-3, 3000.0
    M_vec = np.cross(e * h, F_N * n)
    assert M_vec.dot(y_w) == pytest.approx(rolling_resistance_torque(F_N, e, 50.0, 0.1), rel=1e-12)

# ---------------------------------------------------------------- scripts


# (the scripts' plain short runs: tests/test_scripts.py)


def test_creep_curves_reads_the_train_file(tmp_path):
    """Issue 11: the script draws the train file's wheel (its tread constants,
    rail radius and Polach set), not module constants; --train selects the file."""
    import importlib.util
    from pathlib import Path
    from coaster_exudyn.train import Train
    from conftest import ROOT as root
    spec = importlib.util.spec_from_file_location("creep_curves", root / "scripts" / "creep_curves.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = (root / "models" / "default.toml").read_text()
    variant = tmp_path / "stiff.toml"
    variant.write_text(text.replace("tread_youngs_modulus = 45.0e6", "tread_youngs_modulus = 90.0e6"))
    train = Train.from_file(variant)
    Q = 2500.0
    a, b, G, *_ = mod.wheel_contact(train, Q)
    E_star, G_ref, _ = combined_elastic_constants(90.0e6, 0.45, 210.0e9, 0.30)
    # the same compiled function on the file's numbers: identical floats
    assert (a, b) == hertz_semi_axes(Q, 0.105, 0.0254, E_star) and G == G_ref
    # two running wheels per bogie share the weight; only rounding differs
    assert mod.mean_static_load(train) == pytest.approx(
        train.total_mass * 9.80665 / (2 * train.n_bogies), rel=1e-12)
    assert mod.main(["--out", str(tmp_path), "--train", str(variant)]) == 0
    assert (tmp_path / "creep_curves.png").exists()


def test_diagnostics_names_are_the_kernel_columns():
    """Issue 11: the result's column names come from the kernel's D_* columns,
    one name per column, none left out and none twice."""
    from coaster_exudyn.real.results import DIAG_NAMES
    cols = {v for k, v in vars(contact_kernel).items() if k.startswith("D_") and k != "D_NCOLS"}
    assert cols == set(range(contact_kernel.D_NCOLS))
    assert len(DIAG_NAMES) == contact_kernel.D_NCOLS == len(set(DIAG_NAMES))
    assert DIAG_NAMES[contact_kernel.D_FN] == "normal_force" and DIAG_NAMES[contact_kernel.D_DELTA_DOT] == "delta_dot"


def test_wheel_series_fields_are_the_diagnostics_names():
    """Named wheel access covers every diagnostics column, by name."""
    import dataclasses
    from coaster_exudyn.real.results import DIAG_NAMES, WheelSeries
    fields = [f.name for f in dataclasses.fields(WheelSeries)]
    assert fields[2:] == list(DIAG_NAMES)

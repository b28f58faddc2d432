"""Hertz contact ellipse of a running wheel on the rail tube.

Geometry (the paper's cylinder-cylinder contact, section 2.2): the running
wheel tread is a cylinder of radius ``R_w`` about the wheel axis y_w, flat
across its width; the rail is a tube of radius ``R_R`` about the rail
tangent t_R, perpendicular to y_w. These are crossed cylinders: the gap
between the undeformed surfaces near the contact point is

    h(x, y) = x^2 / (2 R_w) + y^2 / (2 R_R),

with x along the heading h and y lateral (along y_w). Hertz theory (Johnson
1985, section 4.2) gives an ellipse with semi-axes ``a`` (heading) and ``b``
(lateral); the longer axis lies along the direction of the larger radius.

Exact solution (Johnson 1985, section 4.2, with the major semi-axis
``a_M`` along the larger radius ``R_big``, minor ``b_m``, k = a_M / b_m >= 1,
m = e^2 = 1 - 1/k^2, complete elliptic integrals K(m), E(m)):

    R_big / R_small = (k^2 E(m) - K(m)) / (K(m) - E(m)),
    b_m^3 = 3 E(m) Q R / (pi k E*),   a_M = k b_m,   1/R = 1/R_w + 1/R_R.

Inside compiled code the approximation of Hamrock & Brewe (1983) is used:

    k = (R_big / R_small)^(2/pi),   E(m) ~ 1 + (pi/2 - 1) R_small / R_big,

which is exact for the circle (R_w = R_R). Measured against the exact
solution here (tests/test_creep_kernels.py): each semi-axis within 3 %
and the product a b (which sets the creep stiffness) within 2 % for
1 <= R_big/R_small <= 100; at the running wheel of models/default.toml
(R_w = 0.105 m on R_R = 0.0254 m, ratio 4.13) the major axis is 2.5 % short,
the minor one 0.9 % long and a b 1.6 % small (hertz_semi_axes against
hertz_semi_axes_exact at Q = 2.7 kN with the file's tread constants).

Elastic constants: E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (Johnson 1985,
section 4.2); Kalker's combined shear modulus
and Poisson's ratio (Kalker 1990, section 1.4):

    2/G = 1/G1 + 1/G2,     nu/G = (nu1/G1 + nu2/G2) / 2,

so that with a rigid rail (steel, G2 >> G1) G = 2 G1 and nu = nu1.

Limits. Hertz assumes two elastic half-spaces, small strains and
frictionless, elastic (not viscoelastic) contact. A coaster running wheel is
a polyurethane tyre about 10 to 20 mm thick bonded on an aluminium hub; at
its static load the Hertz semi-axes are 10 to 20 mm, i.e. comparable to the
layer thickness, and the approach is a few per cent of R_w. The real contact
is then smaller and stiffer than Hertz predicts (a bonded, nearly
incompressible layer on a rigid hub), and the material is viscoelastic. The
ellipse enters the creep law only through the creep stiffness G a b c_jj
(and a/b through Kalker's coefficients); the saturated force Q mu does not
depend on it. Treat the ellipse as an estimate of the creep stiffness to
within a factor of order 2, not as a measured value.

References
----------
Johnson, K. L. (1985). Contact mechanics. Cambridge University Press,
sections 3.5 and 4.2.
Hamrock, B. J., Brewe, D. E. (1983). Simplified solution for stresses and
deformations. Journal of Lubrication Technology 105(2), 171-177.
Kalker, J. J. (1990). Three-dimensional elastic bodies in rolling contact.
Kluwer, Dordrecht.
Gent, A. N. (1958). On the relation between indentation hardness and
Young's modulus. Transactions of the Institution of the Rubber Industry
34, 46-57.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError
from ..schema import Range, check_number

_Q_HB = math.pi / 2.0 - 1.0


#: Allowed Young's modulus [Pa] of a contact body (soft elastomer to steel).
YOUNGS_MODULUS_RANGE = Range(1e5, 1e12, unit="[Pa]")
#: Allowed Poisson's ratio [-] (0.5 excluded to keep the material compressible).
POISSON_RATIO_RANGE = Range(0.0, 0.5, hi_open=True, unit="[-]")


@dataclass(frozen=True)
class ElasticMaterial:
    """Isotropic linear-elastic material of one contact body.

    Attributes
    ----------
    E : float
        Young's modulus [Pa], in :data:`YOUNGS_MODULUS_RANGE`.
    nu : float
        Poisson's ratio [-], 0 <= nu < 0.5 (:data:`POISSON_RATIO_RANGE`).
    name : str
        Label for reports.
    """

    E: float
    nu: float
    name: str = ""

    def __post_init__(self):
        where = self.name or "material"
        check_number(self.E, YOUNGS_MODULUS_RANGE, where=f"{where}.E")
        check_number(self.nu, POISSON_RATIO_RANGE, where=f"{where}.nu")

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)) [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))


#: A reference polyurethane tread of 95 Shore A (not what a model uses: the
#: train file gives its own tread constants). Gent, A. N. (1958), "On the
#: relation between indentation hardness and Young's modulus", Trans.
#: Institution of the Rubber Industry 34, 46-57:
#: E = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S)) MPa gives
#: E = 21 MPa at 90 A and 44 MPa at 95 A; 40 MPa is taken for the hard
#: treads used on coaster running wheels. Elastomers are nearly
#: incompressible: nu = 0.48.
POLYURETHANE_TREAD = ElasticMaterial(E=40.0e6, nu=0.48, name="polyurethane_tread")

#: Structural steel (rail tube): E = 210 GPa, nu = 0.30, the usual handbook
#: values (e.g. Johnson 1985, "Contact mechanics").
STEEL = ElasticMaterial(E=210.0e9, nu=0.30, name="steel")


@njit(cache=True, error_model="numpy")
def combined_elastic_constants(E1, nu1, E2, nu2):
    """Contact modulus and Kalker's combined shear modulus and Poisson ratio.

    Parameters
    ----------
    E1, nu1 : float
        Young's modulus [Pa] and Poisson's ratio [-] of body 1 (tread).
    E2, nu2 : float
        The same for body 2 (rail).

    Returns
    -------
    E_star : float
        1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) [Pa] (Johnson 1985).
    G : float
        Combined shear modulus, 2/G = 1/G1 + 1/G2 [Pa] (Kalker 1990).
    nu : float
        Combined Poisson's ratio, nu = G (nu1/G1 + nu2/G2)/2 [-] (Kalker 1990).
    """
    E_star = 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2)
    G1 = E1 / (2.0 * (1.0 + nu1))
    G2 = E2 / (2.0 * (1.0 + nu2))
    G = 2.0 / (1.0 / G1 + 1.0 / G2)
    nu = 0.5 * G * (nu1 / G1 + nu2 / G2)
    return E_star, G, nu


@njit(cache=True, error_model="numpy")
def hertz_axis_factors(R_w, R_R, E_star):
    """Hertz semi-axes per cube root of the normal force: a = f_a Q^(1/3).

    The ellipse's shape (a/b) depends on the radii only and its size grows
    as Q^(1/3), so the contact kernel computes these two factors once per
    wheel and one cube root per evaluation (Hamrock & Brewe 1983, see the
    module docstring; :func:`hertz_semi_axes` is the same formula).

    Parameters
    ----------
    R_w, R_R, E_star : float
        As :func:`hertz_semi_axes` ([m], [m], [Pa]).

    Returns
    -------
    f_a, f_b : float
        Heading and lateral semi-axis factors [m N^(-1/3)].
    """
    R = 1.0 / (1.0 / R_w + 1.0 / R_R)
    if R_w >= R_R:
        alpha = R_w / R_R
    else:
        alpha = R_R / R_w
    k = alpha ** (2.0 / math.pi)
    ell = 1.0 + _Q_HB / alpha
    base = 3.0 * ell * R / (math.pi * E_star)
    major = (base * k * k) ** (1.0 / 3.0)
    minor = (base / k) ** (1.0 / 3.0)
    if R_w >= R_R:
        return major, minor
    return minor, major


@njit(cache=True, error_model="numpy")
def hertz_semi_axes(Q, R_w, R_R, E_star):
    """Hertz semi-axes of the crossed-cylinder running-wheel contact.

    Hamrock & Brewe (1983) approximation (see the module docstring for its
    accuracy).

    Parameters
    ----------
    Q : float
        Normal force [N]; Q <= 0 gives a = b = 0.
    R_w : float
        Wheel tread radius [m]: the curvature 1/R_w acts in the heading
        direction.
    R_R : float
        Rail tube radius [m]: the curvature 1/R_R acts laterally.
    E_star : float
        Contact modulus [Pa].

    Returns
    -------
    a, b : float
        Semi-axis along the heading and lateral semi-axis [m].
    """
    if Q <= 0.0:
        return 0.0, 0.0
    f_a, f_b = hertz_axis_factors(R_w, R_R, E_star)
    q3 = Q ** (1.0 / 3.0)
    return f_a * q3, f_b * q3


def hertz_semi_axes_array(Q, R_w, R_R, E_star):
    """Vectorized :func:`hertz_semi_axes`; returns arrays a, b [m]."""
    arrs = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (Q, R_w, R_R, E_star)))
    a = np.empty(arrs[0].shape)
    b = np.empty(arrs[0].shape)
    flat = [v.ravel() for v in arrs]
    a_flat, b_flat = a.reshape(-1), b.reshape(-1)
    for i in range(a_flat.size):
        a_flat[i], b_flat[i] = hertz_semi_axes(flat[0][i], flat[1][i], flat[2][i], flat[3][i])
    return a, b


def hertz_ellipticity_exact(radius_ratio: float) -> float:
    """Exact Hertz ratio k = major/minor semi-axis for R_big/R_small [-].

    Solves (k^2 E(m) - K(m)) / (K(m) - E(m)) = R_big/R_small, m = 1 - 1/k^2
    (Johnson 1985, section 4.2) with scipy's complete elliptic integrals.
    """
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    alpha = float(radius_ratio)
    if alpha < 1.0:
        raise InputError(f"radius ratio must be >= 1, got {alpha}", where="radius_ratio")
    if alpha - 1.0 < 1e-12:
        return 1.0

    def residual(k):
        m = 1.0 - 1.0 / k ** 2
        K, E = ellipk(m), ellipe(m)
        return (k * k * E - K) / (K - E) - alpha

    return brentq(residual, 1.0 + 1e-6, 1e3, xtol=1e-14, rtol=1e-14)


def hertz_semi_axes_exact(Q: float, R_w: float, R_R: float, E_star: float):
    """Exact Hertz semi-axes (a heading, b lateral) [m], elliptic integrals.

    Same arguments as :func:`hertz_semi_axes`; the reference solution
    against which the compiled approximation is tested.
    """
    from scipy.special import ellipe

    if Q <= 0.0:
        return 0.0, 0.0
    R = 1.0 / (1.0 / R_w + 1.0 / R_R)
    alpha = max(R_w, R_R) / min(R_w, R_R)
    k = hertz_ellipticity_exact(alpha)
    E = ellipe(1.0 - 1.0 / k ** 2)
    minor = (3.0 * E * Q * R / (math.pi * k * E_star)) ** (1.0 / 3.0)
    major = k * minor
    return (major, minor) if R_w >= R_R else (minor, major)

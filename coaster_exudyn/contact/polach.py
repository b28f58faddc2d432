"""Polach's creep force method with spin and falling friction.

The tangential force of a wheel-rail contact from the creepages (sx, sy),
the spin psi and the normal force Q, after Polach (1999) for the spin and
Polach (2005) for the extended version with friction falling with slip
velocity and reduced initial creep stiffness. It is the tangential law of
the paper (section 2.2, ref. [10]).

Equations (symbols as in Polach 2005)
-------------------------------------
Friction falling with the slip velocity w [m/s] (Polach 2005, eq. 8):

    mu = mu0 [(1 - A) exp(-B w) + A],   A = mu_inf / mu0.

Spin-corrected lateral creepage and total creepage (Polach 1999):

    s_yC = sy + psi a   if |sy + psi a| > |sy|,   else s_yC = sy,
    s_C  = sqrt(sx^2 + s_yC^2).

The force from longitudinal and lateral creep (Polach 2005, eqs. 6, 7, 9):

    F   = (2 Q mu / pi) [kA eps / (1 + (kA eps)^2) + arctan(kS eps)],
    eps = (1/4) G pi a b c_jj s_C / (Q mu),
    c_jj = sqrt((c11 sx / s_C)^2 + (c22 s_yC / s_C)^2).

Reconciling the two forms of eps: the basic version (Polach 1999) writes
eps = (2/3) C pi a^2 b s / (Q mu) with the contact-elasticity coefficient
C [N/m^3]; Polach (2005) derives C from Kalker's linear theory as
C = (3/8) (G / a) c_jj, which turns the basic form into the one above. For
small eps, F -> (kA + kS)/2 * G a b c_jj s_C, i.e. Kalker's linear force
G a b c11 sx (c22 sy) when kA = kS = 1.

Lateral force from spin (Polach 1999, eqs. 12-16):

    K_S   = 1 + 6.3 (1 - exp(-a/b)),
    eps_M = (8/3) G b sqrt(a b) c23 |s_yC| / (Q mu K_S),
    delta = (eps_M^2 - 1) / (eps_M^2 + 1),
    K_M   = |eps_M| (delta^3/3 - delta^2/2 + 1/6) - (1/3) sqrt((1 - delta^2)^3),
    F_yS  = -(9/16) a Q mu K_M K_S psi / s_C,

    F_x = F sx / s_C,    F_y = F sy / s_C + F_yS.

K_M is evaluated through the algebraically identical closed form
K_M = -(2/3) |eps_M| / (1 + eps_M^2)^2 (insert 1 - delta^2 =
4 eps_M^2 / (1 + eps_M^2)^2 and delta^3/3 - delta^2/2 + 1/6 =
(delta - 1)^2 (2 delta + 1) / 6), which avoids the cancellation of the
published form at small and large eps_M. Then

    F_yS = G (a b)^(3/2) c23 psi (|s_yC| / s_C) / (1 + eps_M^2)^2,

which shows the two limits: Kalker's linear spin force G c^3 c23 psi for
small creepage (pure lateral creep and spin), and zero at full sliding.

Which s_yC and s_C (the interpretation used here, and why)
----------------------------------------------------------
Public ports differ in where s and s_C are used. Here s_C replaces s
everywhere in F (in eps, in c_jj and in the direction cosines), and the
slip velocity for mu is w = s_C |V|. Reasons: (1) with psi = 0 all of it
reduces exactly to the extended Polach 2005 law with s; (2) for pure spin
(sx = sy = 0) the creep part F sy / s_C vanishes and F_y = F_yS with no
0/0; (3) in the linear limit F sy / s_C -> G a b c22 sy and
F_yS -> G c^3 c23 psi (sx = 0), i.e. Kalker's linear law
G c^2 (c22 sy + c c23 psi) is reproduced, while the saturation of F is
reached at the total creepage s_C that includes the spin slip at the
leading edge, which is the purpose of Polach's s_C. The switch makes
|s_yC| >= |sy| and keeps |psi| / s_C <= 2 / a, so the spin term stays
bounded and tends to zero with the creepages.

Coulomb bound (a deviation from the published law)
---------------------------------------------------
Coulomb's law bounds every traction by mu p, hence the resultant by Q mu.
The creep part F alone satisfies F < Q mu for kS <= kA <= 1 (its bracket is
increasing to pi/2 for kA = kS and smaller otherwise), but Polach's additive
spin term F_yS is not reduced by kA, kS and can push the resultant above
it when kA, kS are small. Measured over 2e6 random states (a/b 0.2 to 5,
creepages 1e-4 to 1, psi 0.01 to 100 1/m): never with kA, kS near 1 or
with the dry-steel ratio kS/kA = 0.4 (largest 0.9988 Q mu), but up to
1.27 Q mu for kA = kS < 1 and 1.56 Q mu for kA = 0.05, kS = 0.01 (0.02 %
of the states). The kernel scales (Fx, Fy) back to |F| = Q mu in such
states; elsewhere it is the published law unchanged.

Dissipation bound on the spin force (a deviation from the published law)
--------------------------------------------------------------------------
The creep part (F sx / s_C, F sy / s_C) is parallel to the creepage
(sx, sy) and opposes the slip, so its power on the slip velocity
V_reg (sx, sy) is -V_reg F (sx^2 + sy^2) / s_C <= 0. Polach's spin force
F_yS follows psi, not sy: when sy and psi have opposite signs (a wheel
skidding sideways while it spins the other way) F_yS sy < 0 and the
resultant can do positive work on the slip (measured +1.4 W at
sy = 1e-3, psi = -0.5 1/m for a running wheel with mu0 = 0.4, A = 1). Kalker's full
theory pairs the spin force with a spin moment M_z whose power
-M_z omega_n restores the balance; the paper, like this package, applies
no spin moment. So that the creep power of every wheel is <= 0 (the
model's dissipation never decreases), F_yS is bounded to

    F_yS sy >= -F (sx^2 + sy^2) / s_C,

which makes the power exactly zero at the bound and leaves the published
law unchanged wherever its power is already <= 0 (every state with
sy psi >= 0, all pure-spin states, and small psi against sy). The bound
is continuous in the creepages. Checked over random states in
tests/test_polach.py.

Sign convention
---------------
Creepages are slip velocities of the wheel relative to the rail at the
contact point divided by the rolling speed, resolved in the contact frame
(h heading, l = n_k x h lateral, n_k normal; see
:mod:`coaster_exudyn.contact.creepage`); the spin is the relative angular
velocity about n_k divided by the rolling speed [1/m]. The returned forces
act ON THE WHEEL along h and l and oppose the slip: (Fx, Fy) = -(F_x, F_y)
of the equations above, which are written along the creepage. The leading
edge of the contact, where the spin slip is psi a, is at +a along h when
the wheel rolls forwards (V > 0); rolling backwards (V < 0) mirrors the
contact, which is the same as reversing psi: the kernel uses psi sign(V).

References
----------
Polach, O. (1999). A fast wheel-rail forces calculation computer code.
Vehicle System Dynamics 33 (suppl.), 728-739.
Polach, O. (2005). Creep forces in simulations of traction vehicles running
on adhesion limit. Wear 258, 992-1000.
Kalker, J. J. (1990). Three-dimensional elastic bodies in rolling contact.
Kluwer, Dordrecht.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Mapping

import numpy as np
from numba import njit

from ..errors import InputError
from ..schema import Range, Reader, check_number


#: Allowed values of each parameter (the one statement of them: the train
#: file reader and :class:`PolachParameters` both use it). kS <= kA in addition.
RANGES = {
    "mu0": Range(0.0, 2.0, lo_open=True, unit="[-]"),
    "A": Range(0.0, 1.0, lo_open=True, unit="[-]"),
    "B": Range(0.0, 100.0, unit="[s/m]"),
    "kA": Range(0.0, 1.0, lo_open=True, unit="[-]"),
    "kS": Range(0.0, 1.0, lo_open=True, unit="[-] and kS <= kA"),
}


@dataclass(frozen=True)
class PolachParameters:
    """Friction and creep-stiffness parameters of Polach's extended method.

    Construction validates every value against :data:`RANGES` (also through
    ``dataclasses.replace``).

    Attributes
    ----------
    mu0 : float
        Maximum (static) friction coefficient [-], 0 < mu0 <= 2.
    A : float
        Ratio mu_inf / mu0 of the friction at infinite slip velocity to mu0
        [-], 0 < A <= 1 (A = 1: constant friction).
    B : float
        Exponential decrease rate of friction with slip velocity [s/m],
        0 <= B <= 100.
    kA : float
        Reduction factor of the initial creep stiffness in the area of
        adhesion [-], kS <= kA <= 1.
    kS : float
        Reduction factor in the area of slip [-], 0 < kS <= kA.
    """

    mu0: float
    A: float
    B: float
    kA: float
    kS: float

    def __post_init__(self):
        self._check(None, "polach")

    def _check(self, source, where):
        for f in fields(self):
            object.__setattr__(self, f.name, check_number(getattr(self, f.name), RANGES[f.name],
                                                          source, f"{where}.{f.name}"))
        if self.kS > self.kA:
            raise InputError(f"value {self.kS!r} out of range (0, kA = {self.kA:g}] [-]: "
                             "Polach requires kS <= kA", source, f"{where}.kS")

    @classmethod
    def from_mapping(cls, data: Mapping, source=None, where: str = "polach",
                     base: "PolachParameters | str | None" = None) -> "PolachParameters":
        """Build from a mapping (a TOML table), naming file and key on error.

        Parameters
        ----------
        data : mapping
            Keys mu0, A, B, kA, kS; unknown keys are an error.
        source, where : for messages (file and dotted key of the table).
        base : PolachParameters or str, optional
            A set (or the name of one in :data:`REFERENCE_SETS`) whose values
            fill the keys ``data`` leaves out. Without it every key is required:
            there is no silent default.
        """
        if isinstance(base, str):
            base = reference_set(base, source, where)
        names = [f.name for f in fields(cls)]
        r = Reader(dict(data) if isinstance(data, Mapping) else data, where, source, keys=names)
        kwargs = {n: r.number(n, RANGES[n]) for n in names if r.has(n)}
        for n in names:
            if n in kwargs:
                continue
            if base is not None:
                kwargs[n] = getattr(base, n)
            else:
                raise r.error(f"missing key (a number in {RANGES[n]}, or name a reference "
                              f"set: one of {sorted(REFERENCE_SETS)})", n)
        r.done()
        obj = cls.__new__(cls)
        for n in names:
            object.__setattr__(obj, n, kwargs[n])
        obj._check(source, where)
        return obj

    def kernel_args(self):
        """(mu0, A, B, kA, kS) as plain floats, in :func:`polach_force` order."""
        return (float(self.mu0), float(self.A), float(self.B), float(self.kA), float(self.kS))


#: Dry steel wheel on steel rail: Polach, O. (2005), "Creep forces in
#: simulations of traction vehicles running on adhesion limit", Wear 258,
#: 992-1000, Table 1 (measured locomotive creep curves): A, B, kA, kS as
#: reported there; mu0 = 0.55.
POLACH_STEEL_DRY = PolachParameters(mu0=0.55, A=0.40, B=0.60, kA=1.00, kS=0.40)

#: Wet steel on steel, Polach (2005), "Creep forces in simulations of
#: traction vehicles running on adhesion limit", Table 1; mu0 = 0.30.
POLACH_STEEL_WET = PolachParameters(mu0=0.30, A=0.40, B=0.20, kA=0.30, kS=0.10)

#: Polach's basic law for a polyurethane tread on a dry steel tube, a set a
#: model file may select (``polach = "pu_on_steel_basic"``); the shipped
#: models do not (they give their own values). mu0 = 0.4: handbook sliding
#: friction of hard polyurethane on dry steel is 0.3 to 0.5; no measured
#: value for coaster tyres is published. No creep curve of PU on steel is
#: published either, so neither falling friction (A = 1, B = 0) nor a reduced
#: initial slope (kA = kS = 1) is assumed: Polach, O. (1999), "A fast
#: wheel-rail forces calculation computer code", Vehicle System Dynamics 33
#: (suppl.), 728-739, i.e. Kalker's linear theory saturating at Q mu0.
POLACH_PU_ON_STEEL = PolachParameters(mu0=0.40, A=1.0, B=0.0, kA=1.0, kS=1.0)

#: Named parameter sets a model file may select by name (``polach = "steel_dry"``).
REFERENCE_SETS = {
    "steel_dry": POLACH_STEEL_DRY,
    "steel_wet": POLACH_STEEL_WET,
    "pu_on_steel_basic": POLACH_PU_ON_STEEL,
}


def reference_set(name: str, source=None, where: str = "polach") -> PolachParameters:
    """The named set of :data:`REFERENCE_SETS`; an unknown name is an InputError."""
    if name not in REFERENCE_SETS:
        raise InputError(f"{name!r} is not a Polach reference set; one of "
                         f"{sorted(REFERENCE_SETS)}", source, where)
    return REFERENCE_SETS[name]


@njit(cache=True, error_model="numpy")
def friction_coefficient(w, mu0, A, B):
    """Friction coefficient mu(w) = mu0 [(1 - A) exp(-B w) + A] [-].

    ``w`` is the slip velocity magnitude [m/s] (Polach 2005, eq. 8).
    """
    return mu0 * ((1.0 - A) * math.exp(-B * abs(w)) + A)


@njit(cache=True, error_model="numpy")
def polach_force(Q, sx, sy, psi, V, a, b, G, c11, c22, c23, mu0, A, B, kA, kS):
    """Tangential contact force on the wheel by Polach's method.

    Parameters
    ----------
    Q : float
        Normal force [N]; Q <= 0 (no contact) gives zero force.
    sx, sy : float
        Longitudinal (along h) and lateral (along l) creepage [-].
    psi : float
        Spin creepage about n_k [1/m].
    V : float
        Signed rolling speed along h [m/s]: |V| times the creepage is the
        slip velocity in mu(w); V < 0 (rolling backwards) reverses the
        leading edge, i.e. the sign of the spin effect.
    a, b : float
        Contact semi-axes along h and l [m]; a <= 0 or b <= 0 gives zero.
    G : float
        Combined shear modulus [Pa].
    c11, c22, c23 : float
        Kalker's coefficients at a/b [-].
    mu0, A, B, kA, kS : float
        See :class:`PolachParameters` ([-], [-], [s/m], [-], [-]).

    Returns
    -------
    Fx, Fy : float
        Force on the wheel along h and along l [N]; opposes the slip.
    """
    if Q <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0
    if V < 0.0:
        psi = -psi
    syc = sy + psi * a
    if abs(syc) <= abs(sy):
        syc = sy
    # sqrt of the sum of squares rather than math.hypot (4x its cost):
    # creepages and forces are far from over- and underflow
    sc = math.sqrt(sx * sx + syc * syc)
    if sc == 0.0:
        return 0.0, 0.0
    mu = friction_coefficient(sc * V, mu0, A, B)
    qmu = Q * mu
    cx = c11 * (sx / sc)
    cy = c22 * (syc / sc)
    cjj = math.sqrt(cx * cx + cy * cy)
    eps = 0.25 * G * math.pi * a * b * cjj * sc / qmu
    kae = kA * eps
    F = (2.0 * qmu / math.pi) * (kae / (1.0 + kae * kae) + math.atan(kS * eps))
    fx = F * (sx / sc)
    fy = F * (sy / sc)
    if psi != 0.0:
        ks = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        eps_m = (8.0 / 3.0) * G * b * math.sqrt(a * b) * c23 * abs(syc) / (qmu * ks)
        one_e2 = 1.0 + eps_m * eps_m
        k_m = -(2.0 / 3.0) * eps_m / (one_e2 * one_e2)
        fys = -(9.0 / 16.0) * a * qmu * k_m * ks * (psi / sc)
        # dissipation bound (module docstring): F_yS sy >= -F (sx^2 + sy^2)/s_C
        floor = -F * (sx * sx + sy * sy) / sc
        if fys * sy < floor:
            fys = floor / sy
        fy += fys
        # Coulomb bound on the resultant (see module docstring).
        f = math.sqrt(fx * fx + fy * fy)
        if f > qmu:
            fx *= qmu / f
            fy *= qmu / f
    return -fx, -fy


@njit(cache=True, error_model="numpy")
def polach_forces_kernel(Q, sx, sy, psi, V, a, b, G, c11, c22, c23,
                         mu0, A, B, kA, kS, Fx, Fy):
    """Loop :func:`polach_force` over 1-D arrays of equal length into Fx, Fy."""
    for i in range(Q.shape[0]):
        Fx[i], Fy[i] = polach_force(Q[i], sx[i], sy[i], psi[i], V[i], a[i], b[i], G[i],
                                    c11[i], c22[i], c23[i], mu0[i], A[i], B[i],
                                    kA[i], kS[i])


def polach_forces(Q, sx, sy, psi, V, a, b, G, c11, c22, c23, mu0, A, B, kA, kS):
    """Vectorized :func:`polach_force` on broadcastable arrays.

    Same arguments and units; returns arrays (Fx, Fy) [N] of the broadcast
    shape.
    """
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                 (Q, sx, sy, psi, V, a, b, G, c11, c22, c23,
                                  mu0, A, B, kA, kS)))
    shape = args[0].shape
    flat = [np.ascontiguousarray(v).ravel() for v in args]
    Fx = np.empty(flat[0].size)
    Fy = np.empty(flat[0].size)
    polach_forces_kernel(*flat, Fx, Fy)
    return Fx.reshape(shape), Fy.reshape(shape)

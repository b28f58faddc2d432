"""Ride dynamics of the ideal (one-DOF) train: s_z(t).

Lagrange's equation for the single coordinate s_z of the ideal system
(Zamora Agusti and Kecskemethy, sec. 2.1: "the dynamics of the ideal system
... can be solved fast and will determine a reference centerline trajectory
s_z(t)"):

    M(s) s'' + 1/2 M'(s) s'^2 + V'(s) = Q_nc(s, s')

with the generalized mass, from every body k (front axle, cars, bogies with
their wheels; CM velocity dC_k/ds_z, angular velocity omega_k per unit s_z)
and the wheel spin (wheel centre speed ~ its kingpin speed, spin = speed/R_w),

    M(s) = sum_k m_k |dC_k|^2 + (R_k^T omega_k)^T J_k (R_k^T omega_k)
           + sum_wheels J_polar / R_w^2 |dP_bogie|^2,

V(s) = g0 sum_k m_k z_k. M and V are tabulated from the kinematics on a
fine s_z grid once and interpolated by cubic Hermite splines using their
exact s-derivatives (M' and V' from the kinematics): the ODE uses the
derivative of the same spline, so T + V is conserved to the ODE tolerance
when Q_nc = 0. Closed tracks are periodic.

Non-conservative generalized forces Q_nc (the laws, one per function with
their constants, are in :mod:`coaster_exudyn.ideal.ride_laws`):

- aerodynamic drag, per car -1/2 rho (c_d A) |v_c| v_c, v_c = |dC_c| v;
- rolling resistance (documented simplification of per-wheel loads): each
  car with its two bogies (and the front axle with its bogies) is one group;
  the wheels must supply F = m_g (a_g + g0 e_z) (a_g = ddC_g v^2, the
  tangential part left out), resolved in the car axes: the z part loads the
  running wheels (> 0) or the upstops (< 0), the y part the side wheels;
  the preloads k delta_0 of the upstop and side wheels add to the loads,
  and so does the guide wheels' squeeze of each car's rigid axle in curves
  (:mod:`coaster_exudyn.ideal.guidance`: 4 k max(delta_0 + delta_sq/2, 0)
  per car; 2.8 mm of squeeze, ~14 kN of guide-wheel load on R 15 m).
  Force = sum over types of (coefficient of that wheel type) * load,
  opposing the motion (|x| and sign(v) smoothed over ``ride_laws.LOAD_EPS``
  = 1 N and ``ride_laws.SPEED_EPS`` = 0.01 m/s);
- drive sections of the track (lift, launch, brake, station), regularized
  over a speed band dv (default 0.2 m/s) with the C1 ramp
  r(x) = 3x^2 - 2x^3 on [0, 1] (0 below, 1 above):
    lift, launch: F = F_max r((v_d - v)/dv)   (pushes only when slower)
    brake:        F = -F_max r((v - v_d)/dv)  (only when faster)
    station:      F = F_max sign(x) r(|x|), x = (v_d - v)/dv (both ways);
  a drive acts with the share of the train inside its section (front axle
  and cars count equally, each in by a C1 ramp over ``ride_laws.SECTION_RAMP``
  = 0.5 m at the section ends), so the full force needs the whole train in the section.

The equation is integrated in compiled code (:mod:`coaster_exudyn.ideal._ride_kernel`:
Dormand-Prince 5(4) in t with a quintic Hermite dense output and events),
on the tables as one piecewise polynomial of plain arrays.

Stalls end the ride wherever they happen (``IdealRide.stalled``, ``stall_s``,
``message`` with where and why):

- a stop: the speed falls through ``ride_laws.STALL_SPEED`` = 0.01 m/s
  (where the smoothed rolling resistance stops being the full value, so
  the model no longer tells creeping from standing), in the middle of the
  track as well as at its end, in a drive section as well as outside one (a
  lift too weak for its slope); a train that later drives would push on is
  still a stalled train. The only stop that is not a stall is a train held by
  a speed-0 drive section at the end of an open track (a terminus);
- a roll-back: the speed falls through 0 (a train that never got going);
- a start at rest where nothing moves the train (see :func:`simulate_ride`).
A start below the stall speed that picks up speed is not a stop.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline, PPoly

from .. import G0
from ..errors import InputError, SimulationError
from . import _ride_kernel as kernel
from . import ride_laws as laws
from ._ride_kernel import GROUP_COLUMNS  # noqa: F401
from ._ride_kernel import generalized_forces as _generalized_forces  # noqa: F401
from .guidance import side_wheel_squeeze, squeeze_side_load
from .kinematics import body_mass_properties, solve_kinematics
from .ride_laws import AIR_DENSITY, DRIVE_SPEED_BAND, drive_force  # noqa: F401

_KIND_CODES = laws.DRIVE_KIND_CODES


# ---------------------------------------------------------------- tables
def stack_piecewise(polys):
    """Several scipy PPoly on the same uniform breaks as one piecewise
    polynomial of plain arrays: (breaks (n + 1,), coefficients (n, order,
    ncol)), highest power first in x - breaks[i] (lower orders padded with
    zeros), for :func:`coaster_exudyn.ideal._ride_kernel.table_row`."""
    order = max(p.c.shape[0] for p in polys)
    blocks = []
    for p in polys:
        c = p.c.reshape(p.c.shape[0], p.c.shape[1], -1)
        pad = np.zeros((order - c.shape[0],) + c.shape[1:])
        blocks.append(np.concatenate([pad, c], axis=0))
    coefficients = np.ascontiguousarray(np.concatenate(blocks, axis=2).transpose(1, 0, 2))
    return np.ascontiguousarray(polys[0].x, dtype=float), coefficients


@dataclass(frozen=True, eq=False)
class RideTables:
    """Tabulated ideal-system quantities on an s_z grid and their splines.

    ``energy`` interpolates (M [kg], V [J]) with exact derivatives (Hermite);
    ``breaks`` and ``coefficients`` are the same splines stacked as one
    piecewise polynomial of plain arrays, columns [M, V, M', V', loads...],
    that the compiled ride kernel evaluates (:func:`stack_piecewise`).
    ``loads`` interpolates per group (front axle, cars) the columns
    f_n, g_n, f_b, g_b [N per (m/s)^2 and N] of the wheel loads
    load_z = f_n v^2 + g_n, load_y = f_b v^2 + g_b, the group speed ratio
    |dC_g| [-] and the guide-wheel squeeze load [N] (:mod:`.guidance`), then
    the car station offsets s_c - s_z [m].
    """
    s: np.ndarray
    M: np.ndarray
    dM: np.ndarray
    V: np.ndarray
    dV: np.ndarray
    energy: object
    energy_derivative: object
    loads: object
    breaks: np.ndarray
    coefficients: np.ndarray
    n_groups: int
    length: float
    closed: bool
    s_min: float
    s_max: float


def tabulate(track, train, step=0.25, kinematics=None) -> RideTables:
    """Tabulate M, V, their derivatives and the load tables on a grid of ``step`` [m]."""
    L = track.length
    if track.closed:
        n = max(8, int(np.ceil(L / step)))
        s = np.linspace(0.0, L, n + 1)
        s_min, s_max = -np.inf, np.inf
    else:
        train_length = (np.linalg.norm(train.front_axle.rear_hitch)
                        + train.n_cars * np.linalg.norm(train.car.front_hitch)
                        + (train.n_cars - 1) * np.linalg.norm(train.car.rear_hitch)) + 1.0
        s_min = train_length
        n = max(8, int(np.ceil((L - s_min) / step)))
        s = np.linspace(s_min, L, n + 1)
        s_max = L
    kin = kinematics if kinematics is not None else solve_kinematics(track, train, s)
    m, _, J = body_mass_properties(train)
    dC, ddC = kin.d_body_com, kin.dd_body_com
    R = kin.body_rotation
    wb = np.einsum("nkji,nkj->nki", R, kin.body_omega)      # body-axes omega
    ab = np.einsum("nkji,nkj->nki", R, kin.d_body_omega)
    M = np.einsum("k,nki,nki->n", m, dC, dC) + np.einsum("nki,kij,nkj->n", wb, J, wb)
    dM = 2.0 * (np.einsum("k,nki,nki->n", m, dC, ddC) + np.einsum("nki,kij,nkj->n", wb, J, ab))
    # wheel spin: J_polar / R_w^2 per wheel at its bogie's speed
    spin = sum(train.wheel_types[w.type].polar_inertia / train.wheel_types[w.type].radius ** 2
               for w in train.bogie_types["left"].wheels)
    spin_r = sum(train.wheel_types[w.type].polar_inertia / train.wheel_types[w.type].radius ** 2
                 for w in train.bogie_types["right"].wheels)
    dP, ddP = kin.d_body_position, kin.dd_body_position
    for c in range(train.n_cars + 1):
        for si, sp in ((1, spin), (2, spin_r)):
            k = 3 * c + si
            M = M + sp * np.einsum("ni,ni->n", dP[:, k], dP[:, k])
            dM = dM + 2.0 * sp * np.einsum("ni,ni->n", dP[:, k], ddP[:, k])
    V = G0 * np.einsum("k,nk->n", m, kin.body_com[:, :, 2])
    dV = G0 * np.einsum("k,nk->n", m, dC[:, :, 2])
    if track.closed:   # exact periodicity (the seam station is the same station)
        M[-1], dM[-1], V[-1], dV[-1] = M[0], dM[0], V[0], dV[0]
    energy = CubicHermiteSpline(s, np.stack([M, V], 1), np.stack([dM, dV], 1))
    cols = []
    n_groups = train.n_cars + 1
    side = train.wheel_types["side"]
    squeeze = squeeze_side_load(side_wheel_squeeze(track, train, kin), side.k, side.delta_0)
    for c in range(n_groups):
        ks = [3 * c, 3 * c + 1, 3 * c + 2]
        mg = m[ks].sum()
        acc = np.einsum("k,nki->ni", m[ks], ddC[:, ks]) / mg
        speed = np.einsum("k,nk->n", m[ks], np.linalg.norm(dC[:, ks], axis=2)) / mg
        y_c, z_c = R[:, 3 * c, :, 1], R[:, 3 * c, :, 2]
        cols += [mg * np.einsum("ni,ni->n", acc, z_c), mg * G0 * z_c[:, 2],
                 mg * np.einsum("ni,ni->n", acc, y_c), mg * G0 * y_c[:, 2], speed,
                 squeeze[:, c - 1] if c > 0 else np.zeros(len(s))]
    offsets = kin.s_c - kin.s_z[:, None]
    table = np.column_stack(cols + [offsets[:, i] for i in range(train.n_cars)])
    if track.closed:
        table[-1] = table[0]
        loads = CubicSpline(s, table, bc_type="periodic")
    else:
        loads = CubicSpline(s, table)
    energy_derivative = energy.derivative()
    breaks, coefficients = stack_piecewise([energy, energy_derivative, loads])
    return RideTables(s=s, M=M, dM=dM, V=V, dV=dV, energy=energy,
                      energy_derivative=energy_derivative, loads=loads,
                      breaks=breaks, coefficients=coefficients,
                      n_groups=n_groups, length=L, closed=track.closed,
                      s_min=s_min, s_max=s_max)


# ---------------------------------------------------------------- result
@dataclass(frozen=True, eq=False)
class IdealRide:
    """Result of :func:`simulate_ride`.

    Attributes
    ----------
    t : ndarray (nt,)
        Output times [s] (uniform, ``dt_out``).
    s_z : ndarray (nt,)
        Front-axle station [m], unwrapped (grows past the track length over
        laps of a closed track); ``s_z_wrapped`` is in [0, length).
    v, a : ndarray (nt,)
        ds_z/dt [m/s] and d2s_z/dt2 [m/s^2].
    kinetic, potential : ndarray (nt,)
        T = 1/2 M v^2 and V [J] (V relative to z = 0).
    dissipated : ndarray (nt,)
        Work done against rolling resistance and drag [J] (>= 0).
    drive_work : ndarray (nt,)
        Work done by the drive sections [J] (brakes negative).
    stalled : bool
        The train stalled: its speed fell below ``ride_laws.STALL_SPEED``
        (0.01 m/s) anywhere on the track, or it rolled back, or it started at
        rest where nothing moves it (see the module docstring).
    stall_s, stall_t : float or None
        Where [m] and when [s] (unwrapped s_z) of the stall.
    message : str
        What ended the ride; for a stall where (time, station) and why
        (the element and drive section, :func:`~coaster_exudyn.tracks.pointmass.stall_reason`).
    stall_reason : str
        For a stall, that sentence of why (the element, the drive section or
        its absence, the slope; computed once, here), "" otherwise. A stop
        or roll-back ends ``message`` with it; a start at rest that never
        breaks away has a message of its own and this sentence beside it.
    options : dict
        The parameters of the run.
    """
    t: np.ndarray
    s_z: np.ndarray
    v: np.ndarray
    a: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    dissipated: np.ndarray
    drive_work: np.ndarray
    stalled: bool
    stall_s: float | None
    stall_t: float | None
    message: str
    length: float
    closed: bool
    stall_reason: str = ""
    options: dict = field(default_factory=dict)
    _poly: object = field(default=None, repr=False)

    @property
    def s_z_wrapped(self) -> np.ndarray:
        return np.mod(self.s_z, self.length) if self.closed else self.s_z

    @property
    def energy_balance(self) -> np.ndarray:
        """T + V + dissipated - drive_work [J]: constant for an exact solution."""
        return self.kinetic + self.potential + self.dissipated - self.drive_work

    def at(self, t):
        """s_z(t) [m], v(t) [m/s], a(t) [m/s^2] from a quintic Hermite interpolant
        through (s, v, a) at the output times: C2 in t, with v = ds/dt and
        a = dv/dt exactly. ``t`` is clipped to [t[0], t[-1]]."""
        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return self._poly(tt), self._poly(tt, 1), self._poly(tt, 2)


# ---------------------------------------------------------------- simulation
RTOL = 1e-10
"""Default relative tolerance of the compiled ride integration [-]. Against
scipy's DOP853 at rtol 1e-11 on the demo lap: lap time within 8e-10
(default train) and 1.3e-8 (long train) relative, s_z(t) within 0.07 mm
(tests/test_ideal_compiled.py); 44 000 right-hand side evaluations (64 000
at 1e-11)."""

ATOL = 1e-9
"""Default absolute tolerance of the compiled ride integration [SI units of
each state: m, m/s, J, J]."""


def ride_model(tab, train, drives, *, drag=True, rolling_resistance=True,
               air_density=AIR_DENSITY, drive_speed_band=DRIVE_SPEED_BAND):
    """The ride's laws and tables as the tuple of plain arrays the compiled
    kernel takes (:func:`coaster_exudyn.ideal._ride_kernel.ride_rhs`,
    ``integrate_ride``): (breaks, coefficients, par, ipar, drag areas, drive
    starts, ends, speeds, forces, kind codes)."""
    wheel = train.wheel_types
    c_run, c_side, c_up = (wheel[k].rolling_resistance for k in ("running", "side", "upstop"))
    per_bogie = {k: sum(wheel[w.type].k * max(wheel[w.type].delta_0, 0.0)
                        for w in train.bogie_types["left"].wheels if w.type == k)
                 for k in ("side", "upstop")}
    # preloads of a group (2 bogies): upstops pull down and the running wheels
    # carry the same extra load; side wheels press on both sides of the rails
    preload = (2 * per_bogie["upstop"] * (c_run + c_up) + 2 * per_bogie["side"] * c_side)
    cd_areas = np.array([0.0] + [train.car.drag_area] * train.n_cars)
    sections = list(drives)
    unknown = [d.kind for d in sections if d.kind not in _KIND_CODES]
    if unknown:
        raise InputError(f"unknown drive kind {unknown[0]!r}", where="track.drives")
    par = np.array([tab.length, c_run, c_side, c_up, preload, 0.5 * air_density,
                    float(drive_speed_band), laws.SECTION_RAMP, laws.SPEED_EPS,
                    laws.LOAD_EPS], dtype=float)
    ipar = np.array([tab.n_groups, int(bool(tab.closed)), int(bool(rolling_resistance)),
                     int(bool(drag))], dtype=np.int64)
    return (tab.breaks, tab.coefficients, par, ipar, cd_areas,
            np.array([d.s_start for d in sections], dtype=float),
            np.array([d.s_end for d in sections], dtype=float),
            np.array([d.speed for d in sections], dtype=float),
            np.array([d.force for d in sections], dtype=float),
            np.array([_KIND_CODES[d.kind] for d in sections], dtype=np.int64))


def quintic_hermite(t, s, v, a):
    """PPoly s(t) through (s, v, a) at the times t: the quintic Hermite
    interpolant (C2, v = ds/dt and a = dv/dt at every sample), built in
    closed form on all intervals at once."""
    h = np.diff(t)
    s0, v0, a0 = s[:-1], v[:-1], a[:-1]
    d = s[1:] - s0 - v0 * h - 0.5 * a0 * h * h
    dv = v[1:] - v0 - a0 * h
    da = a[1:] - a0
    c3 = (10.0 * d - 4.0 * dv * h + 0.5 * da * h * h) / h ** 3
    c4 = (-15.0 * d + 7.0 * dv * h - da * h * h) / h ** 4
    c5 = (6.0 * d - 3.0 * dv * h + 0.5 * da * h * h) / h ** 5
    return PPoly(np.stack([c5, c4, c3, 0.5 * a0, v0, s0]), t)


def _stop_verdict(track, t_stop, s_stop, s_track, rolled_back):
    """(stalled, message, reason) for a ride that ended at a stop event at
    time ``t_stop`` [s], unwrapped station ``s_stop`` and track station
    ``s_track`` [m]: a stall, unless the train is held at a terminus
    (:func:`~coaster_exudyn.tracks.pointmass.terminus_section`); ``reason``
    the stall's :func:`~coaster_exudyn.tracks.pointmass.stall_reason`, which
    ends the message ("" for a terminus)."""
    from ..tracks.pointmass import stall_reason, terminus_section

    d = None if rolled_back else terminus_section(track, s_track)
    if d is not None:
        return False, (f"stopped by the {d.kind} section {d.name!r} at the end of the track at "
                       f"t = {t_stop:.3f} s, s_z = {s_stop:.3f} m"), ""
    how = ("rolled back (speed below 0)" if rolled_back else
           f"stopped (speed below {laws.STALL_SPEED:g} m/s; it would roll back or stand)")
    reason = stall_reason(track, s_track)
    return True, (f"train stalled at t = {t_stop:.3f} s, s_z = {s_stop:.3f} m (track station "
                  f"{s_track:.3f} m): {how}; {reason}"), reason


def simulate_ride(track, train, *, s_start=0.0, v_start=0.0, t_end=None, s_end=None,
                  laps=None, drives=True, drag=True, rolling_resistance=True,
                  air_density=AIR_DENSITY, drive_speed_band=DRIVE_SPEED_BAND, grid_step=0.25,
                  dt_out=0.01, rtol=None, atol=None, max_step=0.1, on_stall="raise",
                  tables=None) -> IdealRide:
    """Integrate the one-DOF ride of the ideal train.

    Parameters
    ----------
    track, train : Track, Train
    s_start : float
        Initial front-axle station [m].
    v_start : float
        Initial speed ds_z/dt [m/s] (>= 0).
    t_end : float, optional
        Stop time [s].
    s_end : float, optional
        Stop when s_z reaches it [m] (unwrapped).
    laps : float, optional
        Closed tracks: s_end = s_start + laps * length.
    drives, drag, rolling_resistance : bool
        Switch the non-conservative forces (all off: T + V is conserved).
    air_density : float
        [kg/m^3].
    drive_speed_band : float
        Regularization dv of the drive laws [m/s].
    grid_step : float
        Kinematics tabulation step [m].
    dt_out : float
        Output sampling [s].
    rtol, atol : float
        Tolerances of the compiled Dormand-Prince 5(4) integration
        (:mod:`coaster_exudyn.ideal._ride_kernel`), per component of
        (s, v, W_diss, W_drive) in SI units; default :data:`RTOL`, :data:`ATOL`.
    max_step : float
        Largest solver step [s] (resolves the drive ramps).
    on_stall : {"raise", "flag"}
        A stall (a stop or roll-back anywhere, see the module docstring)
        raises SimulationError (with ``partial_result``) or only sets
        ``stalled``, ``stall_s`` and ``message``.
    tables : RideTables, optional
        Reuse a tabulation (same track and train).

    Returns
    -------
    IdealRide
    """
    s_end = _checked_ride_end(track, s_start, v_start, t_end, s_end, laps, on_stall)
    rtol = RTOL if rtol is None else rtol
    atol = ATOL if atol is None else atol
    tab = tables if tables is not None else tabulate(track, train, grid_step)
    if not track.closed and not tab.s_min <= s_start <= tab.s_max:
        raise InputError(f"s_start = {s_start} m; the whole train must be on the open "
                         f"track: [{tab.s_min:.4g}, {tab.s_max:.4g}] m", where="s_start")
    model = ride_model(tab, train, track.drives if drives else (), drag=drag,
                       rolling_resistance=rolling_resistance, air_density=air_density,
                       drive_speed_band=drive_speed_band)
    a_start = _breakaway_acceleration(model, s_start, v_start)
    t, y, a, MV, status = _integrate(track, tab, model, s_start, v_start, t_end, s_end,
                                     a_start, rtol, atol, max_step, dt_out)
    s, v = y[:, 0], y[:, 1]
    stalled, stall_t, stall_s, message, reason = _how_it_ended(
        track, tab, status, a_start, s_start, t[-1], s[-1], s_end)
    poly = quintic_hermite(t, s, v, a) if len(t) > 1 else None
    ride = IdealRide(t=t, s_z=s, v=v, a=a, kinetic=0.5 * MV[:, 0] * v * v, potential=MV[:, 1],
                     dissipated=y[:, 2], drive_work=y[:, 3], stalled=stalled, stall_s=stall_s,
                     stall_t=stall_t, message=message, length=tab.length, closed=track.closed,
                     stall_reason=reason,
                     options=dict(s_start=s_start, v_start=v_start, t_end=t_end, s_end=s_end,
                                  drives=drives, drag=drag, rolling_resistance=rolling_resistance,
                                  air_density=air_density, drive_speed_band=drive_speed_band,
                                  grid_step=grid_step, rtol=rtol, atol=atol,
                                  train=train.name, track=track.name),
                     _poly=poly)
    if stalled and on_stall == "raise":
        raise SimulationError(f"ideal ride: {message}", partial_result=ride)
    return ride


def _checked_ride_end(track, s_start, v_start, t_end, s_end, laps, on_stall):
    """Check :func:`simulate_ride`'s start and end arguments; returns s_end
    [m] (unwrapped; ``laps`` turned into it on a closed track, or None)."""
    if on_stall not in ("raise", "flag"):
        raise InputError(f"on_stall = {on_stall!r}; expected 'raise' or 'flag'", where="on_stall")
    if not v_start >= 0.0:
        raise InputError(f"v_start = {v_start!r}; expected >= 0 [m/s]", where="v_start")
    if laps is not None:
        if not track.closed:
            raise InputError("laps needs a closed track", where="laps")
        if not laps > 0.0:
            raise InputError(f"laps = {laps!r}; expected > 0", where="laps")
        s_end = s_start + laps * track.length
    if t_end is None and s_end is None:
        raise InputError("give t_end, s_end or laps", where="simulate_ride")
    if s_end is not None and not s_end > s_start:
        raise InputError(f"s_end = {s_end!r} m; expected > s_start = {s_start!r} m (the ride "
                         f"runs forward)", where="s_end")
    if t_end is not None and not t_end > 0.0:
        raise InputError(f"t_end = {t_end!r} s; expected > 0", where="t_end")
    return s_end


def _breakaway_acceleration(model, s_start, v_start):
    """The start's acceleration [m/s^2] as the stall test sees it (1.0 for a
    moving start).

    A train at rest that nothing moves (no drive, no slope that beats its
    rolling resistance) would never reach a stop event, or creep for the
    whole horizon where the smoothed resistance vanishes at v = 0: it has
    stalled at its start. Judged where the resistance is fully developed
    (3 SPEED_EPS: within 0.5 %), the breakaway a standing train needs.
    """
    if v_start != 0.0:
        return 1.0
    return kernel.ride_rhs(float(s_start), 3.0 * laws.SPEED_EPS, model)[0]


def _integrate(track, tab, model, s_start, v_start, t_end, s_end, a_start, rtol, atol,
               max_step, dt_out):
    """The compiled Dormand-Prince integration of the ride
    (:func:`coaster_exudyn.ideal._ride_kernel.integrate_ride`): samples t [s],
    states y (s, v, W_diss, W_drive), accelerations a, generalized mass and
    potential MV, and the end status; a start that does not break away
    integrates one output step. Raises SimulationError if the step size
    collapsed."""
    horizon = t_end if t_end is not None else 1e5
    if a_start <= 0.0:
        horizon = dt_out
    closed = bool(track.closed)
    t, y, a, MV, status, *_ = kernel.integrate_ride(
        np.array([float(s_start), float(v_start), 0.0, 0.0]), model, float(horizon),
        float(s_end) if s_end is not None else 0.0, s_end is not None,
        float(tab.s_min) if not closed else 0.0, float(tab.s_max) if not closed else 0.0,
        not closed, laws.STALL_SPEED, float(rtol), float(atol), float(max_step), float(dt_out))
    if status == kernel.FAILED:
        raise SimulationError(f"ideal ride: integration failed at t = {t[-1]:.4g} s, "
                              f"s_z = {y[-1, 0]:.6g} m: step size too small")
    return t, y, a, MV, status


def _how_it_ended(track, tab, status, a_start, s_start, t_final, s_final, s_end):
    """(stalled, stall_t [s], stall_s [m], message, reason) of a ride whose
    integration ended with ``status`` at time ``t_final`` and station
    ``s_final`` (unwrapped): a start that never broke away, a stop or
    roll-back (:func:`_stop_verdict`), or a regular end; ``reason`` is the
    stall's :func:`~coaster_exudyn.tracks.pointmass.stall_reason` ("" when
    it did not stall)."""
    from ..tracks.pointmass import stall_reason
    L = tab.length
    wrap = (lambda s: s % L) if track.closed else (lambda s: s)
    stalled = False
    stall_s = stall_t = None
    reason = ""
    if a_start <= 0.0:
        stalled, stall_t, stall_s = True, 0.0, float(s_start)
        message = (f"train at rest at s_z = {s_start:.3f} m (track station {wrap(s_start):.3f} m) "
                   f"and nothing moves it: acceleration {a_start:.3g} m/s^2 at "
                   f"{3.0 * laws.SPEED_EPS:g} m/s (no drive there, no slope down that beats "
                   f"the rolling resistance)")
        reason = stall_reason(track, wrap(stall_s))
    elif status in (kernel.STOP, kernel.ROLLBACK):
        stall_t = float(t_final)
        stall_s = float(s_final)
        stalled, message, reason = _stop_verdict(track, stall_t, stall_s, wrap(stall_s),
                                                 status == kernel.ROLLBACK)
        if not stalled:
            stall_s = stall_t = None
    elif status == kernel.S_END:
        message = f"reached s_end = {s_end:.3f} m at t = {t_final:.3f} s"
    elif status == kernel.LEFT_TRACK:
        message = f"left the open track at t = {t_final:.3f} s, s_z = {s_final:.3f} m"
    else:
        message = f"reached t_end = {t_final:.3f} s at s_z = {s_final:.3f} m"
    return stalled, stall_t, stall_s, message, reason

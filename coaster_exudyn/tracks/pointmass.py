"""Point-mass ride along a track: speed and g-loads in track axes.

A frictionless point mass on the centerline. Between drive sections its
kinetic energy per mass e = v^2/2 follows energy conservation,
de/ds = -g0 dz/ds. Drive sections act as speed rules (no train mass needed):

- ``lift``: v = max(v_energy, chain speed) (the chain catches a slower
  train, a faster one runs free);
- ``launch``: v^2 raised linearly in s from its entry value to the target
  speed^2 at the section end (never reduced);
- ``brake``: v^2 lowered linearly in s from its entry value to the target
  speed^2 at the section end (never increased);
- ``station``: a tyre drive holding its speed: brake rule when faster, lift
  rule when slower; speed 0 stops the point mass there.

The felt specific force is f = a - g with a = v^2 t' + (de/ds) t and
g = (0, 0, -g0) (DEVELOPERS.md), expressed in the track frame and divided by
g0: ``g_normal`` = f.n/g0 (1 at rest on level track), ``g_lateral`` =
f.b/g0 (positive to the left rail), ``g_tangential`` = f.t/g0 (0 in free
rolling). Where the speed falls below the ride's stall speed (0.01 m/s)
the mass stops for good (a real train would roll back): :func:`ride_stall`
reports the first such station, wherever it is. This is the classic energy method of coaster design, e.g.
Pendrill, "Rollercoaster loop shapes", Physics Education 40 (2005) 517.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import G0
from ..errors import InputError

STALL_SPEED = 0.01
"""Speed below which a moving train has stopped [m/s] (the stall criterion
of the ideal ride and the point mass): at the scale of :data:`coaster_exudyn.ideal.ride_laws.SPEED_EPS` (0.01 m/s, the smoothing of sign(v) in the rolling resistance),
where the smoothed rolling resistance no longer holds its full value, so the
model cannot tell creeping from standing. A train whose speed falls below it
has stalled, wherever that happens, unless it is inside a drive section whose
own speed is below it at the end of an open track (a terminus that is meant
to stop it); a roll-back (speed < 0) is always a stall. Stopping takes
v^2 / (2 a) beyond the crossing, well under 1 mm at the deceleration of a
slope or a brake."""


class PointMassRide(NamedTuple):
    """Arrays along the stations s [m]: speed [m/s] and g-loads [g]."""

    s: np.ndarray
    v: np.ndarray
    g_normal: np.ndarray
    g_lateral: np.ndarray
    g_tangential: np.ndarray


def _energy_profile(s, z, drives, v0, g0):
    e = np.empty_like(s)
    e[0] = 0.5 * v0 * v0
    entry = {}
    for i in range(len(s)):
        if i:
            e[i] = max(e[i - 1] - g0 * (z[i] - z[i - 1]), 0.0)
            if e[i - 1] == 0.0 and not any(d.contains(s[i]) for d in drives):
                e[i] = 0.0        # stalled: stays stopped unless a drive acts
        for d in drives:
            if not d.contains(s[i]):
                continue
            target = 0.5 * d.speed ** 2
            e_in = entry.setdefault(d.name + repr(d.s_start), e[i])
            frac = (s[i] - d.s_start) / (d.s_end - d.s_start)
            ramp = e_in + (target - e_in) * frac
            if d.kind == "lift":
                e[i] = max(e[i], target)
            elif d.kind == "launch":
                e[i] = max(e[i], ramp) if e_in < target else e[i]
            elif d.kind == "brake":
                e[i] = min(e[i], ramp) if e_in > target else e[i]
            else:  # station
                e[i] = min(e[i], ramp) if e_in > target else max(e[i], target)
    return e


def point_mass_ride(track, v0=1.0, *, step=0.25, use_drives=True, g0=G0, heartline=0.0):
    """Ride a frictionless point mass once along ``track`` from s = 0.

    Parameters
    ----------
    track : Track
    v0 : float
        Speed at s = 0 [m/s], > 0.
    step : float
        Station spacing [m].
    use_drives : bool
        Apply the track's drive sections (see module docstring); without them
        pure energy conservation from s = 0.
    g0 : float
        Gravity [m/s^2].
    heartline : float
        Height of the point above the centerline along n [m] (the rider's
        heartline; 0 is the centerline). The point H(s) = r(s) + h n(s) moves
        with the track frame: its speed is |dH/dt| = v_s |H'(s)| with
        H' = t + h n', and its energy 1/2 |dH/dt|^2 + g0 z_H is conserved
        between drives (the drive rules act on that speed); the felt force is
        a - g with a = v_s^2 H'' + d(v_s^2/2)/ds H'.

    Returns
    -------
    PointMassRide
        ``s`` [m], ``v`` [m/s], ``g_normal``, ``g_lateral``,
        ``g_tangential`` [g] in the track frame at s. ``v`` is the point's
        own speed (at the heartline when ``heartline > 0``). Where the mass
        has stopped v = 0.
    """
    if not (np.isfinite(v0) and v0 >= 0):
        raise InputError(f"v0 = {v0!r}; expected a finite speed >= 0 [m/s]", where="v0")
    if not 0 < step <= 10:
        raise InputError(f"step = {step!r}; expected 0 < step <= 10 m", where="step")
    if not (np.isfinite(heartline) and 0.0 <= heartline <= 5.0):
        raise InputError(f"heartline = {heartline!r}; expected 0 <= heartline <= 5 m",
                         where="heartline")
    n = max(3, int(np.ceil(track.length / step)) + 1)
    s = np.linspace(0.0, track.length, n)
    r, R = track.position_and_frame(s)
    kappa_vec = track.position(s, der=2)
    drives = sorted(track.drives, key=lambda d: d.s_start) if use_drives else []
    d1, d2 = R[:, :, 0], kappa_vec
    if heartline:
        # H' = t + h n', H'' = t' + h n''; n' = R (w_b, -w_t, 0) and
        # n'' = R (w x (w_b, -w_t, 0) + (w_b', -w_t', 0)) in track axes
        w, w1 = track.angular_rate(s), track.angular_rate(s, der=1)
        m = np.stack([w[:, 1], -w[:, 0], 0 * w[:, 0]], 1)
        m1 = np.cross(w, m) + np.stack([w1[:, 1], -w1[:, 0], 0 * w[:, 0]], 1)
        d1 = d1 + heartline * np.einsum("nij,nj->ni", R, m)
        d2 = d2 + heartline * np.einsum("nij,nj->ni", R, m1)
        r = r + heartline * R[:, :, 2]
    e = _energy_profile(s, r[:, 2], drives, float(v0), g0)
    v = np.sqrt(2.0 * e)
    es = e / np.sum(d1 * d1, axis=1)       # v_s^2 / 2 with v_s = ds/dt
    dedx = np.gradient(es, s)
    a = 2.0 * es[:, None] * d2 + dedx[:, None] * d1
    f = a + np.array([0.0, 0.0, g0])
    fl = np.einsum("nji,nj->ni", R, f) / g0
    return PointMassRide(s, v, fl[:, 2], fl[:, 1], fl[:, 0])


def ride_peaks(ride):
    """Extreme g-loads and speed with their stations: dict name -> (value, s)."""
    out = {}
    for key, arr, fn in (("max g_normal", ride.g_normal, np.argmax),
                         ("min g_normal", ride.g_normal, np.argmin),
                         ("max |g_lateral|", np.abs(ride.g_lateral), np.argmax),
                         ("max v", ride.v, np.argmax)):
        i = int(fn(arr))
        out[key] = (float(arr[i]), float(ride.s[i]))
    return out


def terminus_section(track, s_stop):
    """The drive section that holds a train stopped at station ``s_stop``
    [m] on purpose, or None: one whose speed is below :data:`STALL_SPEED`
    and that reaches the end of an open track (a terminus brake or
    station). Everywhere else a stop is a stall (nothing in the model
    dispatches a stopped train)."""
    if track.closed:
        return None
    return next((d for d in track.drives if d.speed < STALL_SPEED and d.contains(float(s_stop))
                 and d.s_end >= track.length - 1e-6), None)


def is_terminus_stop(track, s_stop) -> bool:
    """True if a stop at ``s_stop`` [m] is meant (:func:`terminus_section`)."""
    return terminus_section(track, s_stop) is not None


def ride_stall(ride, track):
    """Where a point-mass ride stalls, or None if it gets round.

    A stall is the first station where the speed is below
    :data:`STALL_SPEED` (0.01 m/s), wherever
    on the track it is: the energy method keeps v = 0 beyond it (it cannot
    roll back), but a real train would stop there and roll back, even if a
    drive further on sets it moving again. Not a stall: a start below that
    speed that picks up speed (the mass is setting off), and a stop inside a
    speed-0 drive section at the end of an open track (:func:`is_terminus_stop`).

    Returns
    -------
    float or None
        The station [m] of the stall.
    """

    v = np.asarray(ride.v)
    slow = v < STALL_SPEED
    if len(v) > 1 and slow[0] and v[1] > v[0]:
        slow[0] = False
    if not slow.any():
        return None
    s = float(ride.s[int(np.argmax(slow))])
    return None if is_terminus_stop(track, s) else s


def stall_reason(track, s_stop, look_ahead=20.0):
    """Why a ride stops at ``s_stop`` [m]: a sentence for warnings.

    Names the element and the drive section the train stops in, or says
    there is no drive and whether the track rises there (the height gained over the next
    ``look_ahead`` metres).
    """
    s_stop = float(s_stop)
    element = track.element_at(s_stop)                  # wrapped on a closed track
    where = f"s = {s_stop:.1f} m" + (f" (element {element!r})" if element else "")
    inside = [d for d in track.drives if d.contains(s_stop)]
    if inside:
        d = inside[0]
        return (f"the train stops at {where} inside the {d.kind} section "
                f"{d.name!r} [{d.s_start:.1f}, {d.s_end:.1f}] m (speed {d.speed:g} m/s, "
                f"force {d.force:g} N)")
    end = min(s_stop + look_ahead, track.length) if not track.closed else s_stop + look_ahead
    z0 = float(track.elevation(track.wrap(s_stop)))
    s_ahead = np.linspace(s_stop, end, 41)
    z = track.elevation(track.wrap(s_ahead))
    rise = float(z.max() - z0)
    slope = ("on a rising slope" if float(track.position(track.wrap(s_stop), der=1)[2]) > 1e-3
             else "short of a rise" if rise > 0.05 else "on level or falling track")
    what = ("no drive section" if not track.drives else
            "no drive section here (drives: " + ", ".join(
                f"{d.kind} {d.name!r} [{d.s_start:.0f}, {d.s_end:.0f}] m" for d in track.drives)
            + ")")
    return (f"{what}: the train stops at {where} {slope} (the track climbs "
            f"{rise:.2f} m over the next {end - s_stop:.0f} m, from z = {z0:.2f} m); "
            "add a lift or launch section, or start faster")

"""Figures of a real-system run (files only, never a window).

Every time axis is the ride time: the ideal ride's clock, on which the run's
window starts at ``metadata["t_start"]`` (the figures under ``figures/`` and
the ideal ride use the same clock). With a ``track`` the track elements the
run passes are shaded and named along the top (:mod:`.elements`).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..contact import kernel as contact_kernel
from .elements import RideClock
from .layout import fixed_layout, save_figure, top_margin

_AXES = ("x (forward)", "y (left)", "z (up)")
WHEEL_TYPES = ("running", "side", "upstop")
_SIDE_COLOR = {"left": "tab:blue", "right": "tab:red"}
_POSITION_STYLE = {"front": "-", "rear": "--"}


def _save(fig, path) -> Path:
    return save_figure(fig, path, dpi=120)


def ride_time(result) -> np.ndarray:
    """The result's sample times on the ideal ride's clock [s]."""
    return result.ride_time


def _elements(axes_column, result, track):
    """Name the elements on a column of panels; the spans named."""
    clock = RideClock.of_result(result, track)
    return clock.label(axes_column) if clock is not None else []


def _contact_name(result) -> str:
    tangential = result.metadata.get("options", {}).get("tangential")
    return "normal + tangential" if tangential else "normal only"


def plot_real_vs_ideal_gloads(result, path, track=None) -> Path:
    """Chassis CM g-loads per car and axis: real system against the rigid train."""
    n = result.n_cars
    t = ride_time(result)
    fig = Figure(figsize=(11, 2.6 * n + 1.2))
    axs = fig.subplots(n, 3, sharex=True, squeeze=False)
    for c in range(n):
        for k in range(3):
            ax = axs[c, k]
            ax.plot(t, result.car_acc[:, c, k], lw=0.7, label="real")
            ax.plot(t, result.car_acc_ideal[:, c, k], lw=1.2, ls="--", label="ideal (rigid)")
            ax.set_ylabel(f"car {c + 1} {_AXES[k]} [g]")
            ax.grid(alpha=0.3)
    named = []
    for k in range(3):
        axs[-1, k].set_xlabel("ride time t [s]")
        named = _elements(axs[:, k], result, track)
    axs[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle(f"Chassis CM g-loads, {_contact_name(result)} contact")
    fixed_layout(fig, top=top_margin(named), left=0.8, wspace=0.35)
    return _save(fig, path)


def wheel_groups(labels):
    """Columns of the wheel arrays grouped for a figure.

    Parameters
    ----------
    labels : list of (body, side, wheel type, front/rear)
        ``RideResult.wheel_labels`` (body 0 is the front axle, i the car i).

    Returns
    -------
    dict of (wheel type, body) -> list of (column, side, position)
        One group per wheel type and body (the front axle or a car's rear
        bogie), in label order.
    """
    groups = {}
    for i, (body, side, wtype, pos) in enumerate(labels):
        groups.setdefault((wtype, int(body)), []).append((i, side, pos))
    return groups


def _body_name(body: int) -> str:
    return "front axle" if body == 0 else f"car {body}"


def plot_wheel_forces(result, path, track=None) -> Path:
    """Wheel normal forces by wheel group: one row per wheel type (running,
    side, upstop), one column per body (front axle, car 1, ...), one line per
    wheel of the group (colour: left/right side, line style: front/rear
    wheel of the bogie), named in the legend."""
    labels = result.wheel_labels
    F = result.wheel_diag[:, :, contact_kernel.D_FN] / 1e3
    t = ride_time(result)
    groups = wheel_groups(labels)
    bodies = sorted({b for _, b in groups})
    types = [w for w in WHEEL_TYPES if any((w, b) in groups for b in bodies)]
    fig = Figure(figsize=(min(3.2 * len(bodies) + 1.0, 22), 2.4 * len(types) + 1.8))
    axs = fig.subplots(len(types), len(bodies), sharex=True, sharey="row", squeeze=False)
    handles = {}
    for r, wtype in enumerate(types):
        for c, body in enumerate(bodies):
            ax = axs[r, c]
            for i, side, pos in groups.get((wtype, body), []):
                line, = ax.plot(t, F[:, i], lw=0.8, color=_SIDE_COLOR.get(side, "k"),
                                ls=_POSITION_STYLE.get(pos, ":"))
                handles.setdefault(f"{side} {pos} wheel", line)
            ax.grid(alpha=0.3)
            if r == 0:
                ax.set_title(_body_name(body), fontsize="medium", y=1.0)
            if c == 0:
                ax.set_ylabel(f"{wtype} wheels F_N [kN]")
    named = []
    for c in range(len(bodies)):
        axs[-1, c].set_xlabel("ride time t [s]")
        named = _elements(axs[:, c], result, track)
    fig.legend(list(handles.values()), list(handles), loc="lower center",
               ncol=len(handles), fontsize="small")
    fig.suptitle(f"Wheel normal forces by wheel group ({len(labels)} wheels), "
                 f"{_contact_name(result)} contact")
    fixed_layout(fig, top=top_margin(named, titled=True), bottom=0.85, left=0.8,
                 wspace=0.12, hspace=0.2)
    return _save(fig, path)


def first_solved_sample(result) -> int:
    """The first sample whose drive force is a solved one: 1 when the record
    starts at t = 0 with the drive force 0 and then has one, else 0.

    The recorder's sample at t = 0 is the initial state before any step: the
    drive constraint's force (an algebraic coordinate) is not solved there and
    reads 0, so the trapezoidal drive work of the first step misses half a
    step of drive power, F v dt / 2 (8.2 J in the 0.3 s quick run from the drop:
    about 1.3 kN at 12.5 m/s and a 1 ms step). The
    balance is referred to the next sample, where every term is the solver's.
    """
    F = np.asarray(result.drive_force, float)
    if len(F) > 2 and float(result.t[0]) == 0.0 and F[0] == 0.0 and F[1] != 0.0:
        return 1
    return 0


def plot_energy_balance(result, path, track=None) -> Path:
    """Energies and the balance T + V + E_el + D - W_drive against a
    reference sample [J].

    The reference is the first sample with a solved drive force
    (:func:`first_solved_sample`); the step of the balance from t = 0 to it
    (the unsolved drive force at t = 0, not physics) is stated in the title.
    """
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    t = ride_time(result)
    k = first_solved_sample(result)
    for name, y in (("kinetic T", result.kinetic), ("potential V", result.potential),
                    ("elastic", result.elastic), ("dissipated", result.dissipated),
                    ("drive work", result.drive_work)):
        ax1.plot(t, (y - y[k]) / 1e3, label=f"{name} - its value at t_ref")
    ax1.set_ylabel("energy change [kJ]")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    E = result.total_energy()
    ax2.plot(t[k:], E[k:] - E[k])
    ax2.set_ylabel("balance error [J]")
    ax2.set_xlabel("ride time t [s]")
    ax2.grid(alpha=0.3)
    note = (f"; t_ref = {t[k]:.3f} s, the first sample with a solved drive force (from t = "
            f"{t[0]:.3f} s, where it reads 0 N, the balance steps by {E[k] - E[0]:.2f} J: half a "
            "step of drive work left out by the recorder, not physics)" if k else
            f"; t_ref = {t[0]:.3f} s (the first sample)")
    ax2.set_title("T + V + E_el + D - W_drive minus its value at t_ref" + note,
                  fontsize="small", wrap=True)
    _elements([ax1, ax2], result, track)
    fig.suptitle(f"Energy balance, {_contact_name(result)} contact")
    return _save(fig, path)

"""The recorder of a run: Exudyn's post-step function, and the run's messages.

:class:`Recorder` integrates the work of the contact forces and of the
drive every step and samples everything the
:class:`~coaster_exudyn.real.results.RideResult` holds at the output
times; it stops the run when a wheel leaves its rail (:data:`DERAIL_LIMIT`)
or runs off an open track, and on request. :func:`failure_diagnosis` and
:func:`element_phrase` word the messages of a failed run.
"""
from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from .. import G0
from ..contact import kernel as contact_kernel
from . import _state
from .results import RideResult, attach_seat_loads
from .ride import ideal_car_gloads


DERAIL_LIMIT = 0.02
"""A wheel whose gap to its rail exceeds 20 mm (delta < -20 mm) has left the
rail: the guide geometry no longer holds and the run stops."""


class Recorder:
    """Post-step recorder of everything the result needs, at output times."""

    def __init__(self, mbs, handles, train, ride, t_start, output_step, progress, t_end,
                 open_track_length, callback=None):
        self.mbs, self.h, self.train, self.ride = mbs, handles, train, ride
        self.t_start, self.dt_out, self.progress, self.t_end = t_start, output_step, progress, t_end
        self.next_out = 0.0
        self.rows = {k: [] for k in ("t", "car_acc", "diag", "kin", "pot", "el", "wc",
                                     "lam", "wd", "res")}
        self.t_prev = None
        self.p_prev = (0.0, 0.0)
        self.work_contact = 0.0
        self.work_drive = 0.0
        self.contact_calls = 0   # contact evaluations of its own (state not the solver's last)
        ltg = mbs.systemData.GetObjectLTGODE2(handles.contact_object)
        self.ltg = np.asarray(ltg, int)
        self.ae = int(mbs.systemData.GetObjectLTGAE(handles.drive_object)[0])
        sd = mbs.systemData
        # reference coordinates of the body nodes at their system indices
        # (GetODE2CoordinatesTotal() aborted the process here, Exudyn 1.13.6)
        self.body_off = np.array([mbs.GetNodeODE2Index(n) for n in handles.body_nodes], np.int64)
        self.qref_all = np.zeros(len(sd.GetODE2Coordinates()))
        for n, o in zip(handles.body_nodes, self.body_off):
            self.qref_all[o:o + 7] = np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
        self.body_mass = np.array([p[0] for p in handles.body_props], float)
        self.body_com = np.array([np.asarray(p[1], float) for p in handles.body_props])
        self.body_J = np.array([np.asarray(p[2], float).reshape(9) for p in handles.body_props])
        self.car_off = np.array([mbs.GetNodeODE2Index(n) for n in handles.car_nodes], np.int64)
        self.car_com = np.array([np.asarray(c, float) for c in handles.car_com_local])
        self.spin_J = train.wheel_table().polar_inertia
        self.wall0 = time.perf_counter()
        self.next_report = 0.0
        self.stop_message = ""
        self.open_length = open_track_length
        self.labels = train.wheel_labels
        self.track = None        # set by simulate(): names the element in messages
        self.callback = callback
        self.wall_s = 0.0     # wall time in the post-step calls [s]
        # the front axle's translation coordinates: its velocity and position
        # are read off the state vectors (what GetNodeOutput returns: the
        # coordinates' rates, reference + displacement), 4 us a call less
        self.fa_off = int(mbs.GetNodeODE2Index(handles.front_axle_node))
        self.fa_ref = np.asarray(mbs.GetNodeParameter(handles.front_axle_node, "referenceCoordinates"),
                                 float)[:3].copy()
        self.spin_idx = self.ltg[-len(self.spin_J):] if len(self.spin_J) else self.ltg[:0]

    def _energies(self, q_all, qt_all):
        T, V = _state.energies(q_all, qt_all, self.qref_all, self.body_off, self.body_mass,
                               self.body_com, self.body_J, G0)
        spin_rates = qt_all[self.spin_idx]
        return T + 0.5 * float(self.spin_J @ (spin_rates ** 2)), V

    def car_acc(self, q_all, qt_all):
        """Felt CM load of each car [g]; keeps its angular velocity and
        acceleration (car axes) in ``rows["car_omega"]``, ``rows["car_alpha"]``
        for the seat loads."""
        sd = self.mbs.systemData
        qtt_all = sd.GetODE2Coordinates_tt(copy=False)
        out = np.empty((self.train.n_cars, 3))
        omega, alpha = np.empty_like(out), np.empty_like(out)
        _state.car_motion(q_all, qt_all, qtt_all, self.qref_all, self.car_off,
                          self.car_com, G0, out, omega, alpha)
        self.rows.setdefault("car_omega", []).append(omega)
        self.rows.setdefault("car_alpha", []).append(alpha)
        return out

    def __call__(self, mbs, t):
        # wall time only: the process CPU clock is a system call (measured
        # 0.5 us to several ms on a loaded virtual machine), perf_counter is not
        w0 = time.perf_counter()
        try:
            return self._step(mbs, t)
        finally:
            self.wall_s += time.perf_counter() - w0

    def _step(self, mbs, t):
        # work of the contact forces and of the drive: integrated every step
        # (the drive force can alternate from step to step after the start;
        # sampling it at the output rate would alias it)
        # views of the current state (copy=False), read within this call only
        sd = mbs.systemData
        q_all = sd.GetODE2Coordinates(copy=False)
        qt_all = sd.GetODE2Coordinates_t(copy=False)
        c = self.h.contact
        q_c, qt_c = q_all[self.ltg], qt_all[self.ltg]
        # the solver's last contact evaluation is normally at the converged
        # state: its diagnostics are reused if the state is bit for bit the same
        if not c.evaluated_at(q_c, qt_c):
            c.forces(q_c, qt_c)
            self.contact_calls += 1
        p_contact = float(c.diag[:, contact_kernel.D_POWER].sum())
        lam = -float(sd.GetAECoordinates(copy=False)[self.ae])
        s, r_cl, tt = self.h.drive_point(t)
        o = self.fa_off
        # Python floats: the same double arithmetic as numpy scalars, without their overhead
        v_fa = qt_all[o:o + 3].tolist()
        p_drive = lam * float(tt[0] * v_fa[0] + tt[1] * v_fa[1] + tt[2] * v_fa[2])
        if self.t_prev is None:
            self.t_prev, self.p_prev = t, (p_contact, p_drive)
        dt = t - self.t_prev
        self.work_contact += 0.5 * dt * (p_contact + self.p_prev[0])
        self.work_drive += 0.5 * dt * (p_drive + self.p_prev[1])
        self.t_prev, self.p_prev = t, (p_contact, p_drive)
        if t + 1e-12 < self.next_out:
            return True
        self.next_out += self.dt_out
        diag = c.diag.copy()
        x_fa = (self.fa_ref + q_all[o:o + 3]).tolist()
        T, V = self._energies(q_all, qt_all)
        r = self.rows
        r["t"].append(t)
        r["car_acc"].append(self.car_acc(q_all, qt_all))
        r["diag"].append(diag)
        r["kin"].append(T)
        r["pot"].append(V)
        r["el"].append(diag[:, contact_kernel.D_EEL].sum())
        r["wc"].append(self.work_contact)
        # Exudyn's constraint force on the coordinates is -C_q^T lambda
        r["lam"].append(lam)
        r["wd"].append(self.work_drive)
        r["res"].append(float(tt[0] * (x_fa[0] - r_cl[0]) + tt[1] * (x_fa[1] - r_cl[1])
                              + tt[2] * (x_fa[2] - r_cl[2])))
        # derailment: a wheel far from its rail, or off an open track
        gap = -diag[:, contact_kernel.D_DELTA]
        if not np.isfinite(gap).all():          # a degenerate state: nan/inf forces
            bad = int(np.argmin(np.isfinite(gap)))
            self.stop_message = self._wheel_message(t, s, bad, "has a non-finite contact state")
            return False
        worst = int(np.argmax(gap))
        if gap[worst] > DERAIL_LIMIT:
            self.stop_message = self._wheel_message(t, s, worst, f"left its rail: gap {gap[worst] * 1e3:.1f} mm "
                                                                 f"> {DERAIL_LIMIT * 1e3:.0f} mm")
            return False
        if self.open_length is not None:
            sw = diag[:, contact_kernel.D_S]
            bad = np.nonzero((sw < 0.0) | (sw > self.open_length))[0] if (
                sw.min() < 0.0 or sw.max() > self.open_length) else ()
            if len(bad):
                self.stop_message = self._wheel_message(t, s, int(bad[0]), "ran off the end of the open track")
                return False
        if self.callback is not None and self.callback(t, self.t_end, s) is False:
            self.stop_message = f"t = {t:.4f} s, s_z = {s:.3f} m: stopped on request (interrupted)"
            return False
        if self.progress and t >= self.next_report:
            wall = time.perf_counter() - self.wall0
            print(f"  t = {t:7.3f} / {self.t_end:.3f} s   s_z = {s:8.2f} m   "
                  f"sim/wall = {t / wall if wall > 0 else 0.0:5.2f}", file=sys.stderr, flush=True)
            self.next_report += max(self.t_end / 20.0, 0.5)
        return True

    def _wheel_message(self, t, s, w, what):
        car, side, wtype, pos = self.labels[w]
        body = "front axle" if car == 0 else f"car {car}"
        where = element_phrase(self.track, s) if self.track is not None else ""
        return (f"t = {t:.4f} s, s_z = {s:.3f} m{where}: {body}, {side} bogie, {pos} {wtype} "
                f"wheel {what}")

    def result(self, ride_v, ride_a, t_start, track, train, metadata, partial, message,
               ideal_gloads=None):
        """The RideResult of the recorded rows. ``ideal_gloads`` replaces
        :func:`~coaster_exudyn.real.ride.ideal_car_gloads` (a test and
        diagnostic hook); if the comparison raises, ``car_acc_ideal`` is NaN,
        ``metadata["ideal_gloads_error"]`` names the error and a
        ``RuntimeWarning`` is issued."""
        ideal_gloads = ideal_gloads or ideal_car_gloads
        r = self.rows
        t = np.array(r["t"])
        n = len(t)
        s_z = np.asarray(self.ride(t_start + t), float) if n else np.zeros(0)
        v = ride_v(t_start + t) if n else np.zeros(0)
        a = ride_a(t_start + t) if n else np.zeros(0)
        el = np.array(r["el"])
        # dissipated = -(work of the contact forces) - change of elastic energy
        dissipated = (-(np.array(r["wc"]) - r["wc"][0]) - (el - el[0])) if n else np.zeros(0)
        drive_work = (np.array(r["wd"]) - r["wd"][0]) if n else np.zeros(0)
        try:
            ideal = ideal_gloads(track, train, s_z, v, a) if n else np.zeros((0, train.n_cars, 3))
        except Exception as exc:  # the ideal comparison must not lose the real results: flag it
            ideal = np.full((n, train.n_cars, 3), np.nan)
            metadata["ideal_gloads_error"] = f"{type(exc).__name__}: {exc}"
            warnings.warn(f"rigid-train g-loads (car_acc_ideal) not computed, NaN: {exc}",
                          RuntimeWarning, stacklevel=2)
        result = RideResult(
            t=t, s_z=s_z, v=np.asarray(v), car_acc=np.array(r["car_acc"]).reshape(n, train.n_cars, 3),
            car_acc_ideal=ideal, wheel_diag=np.array(r["diag"]).reshape(n, -1, contact_kernel.D_NCOLS),
            kinetic=np.array(r["kin"]), potential=np.array(r["pot"]), elastic=el,
            dissipated=dissipated, drive_work=drive_work, drive_force=np.array(r["lam"]),
            constraint_residual=np.array(r["res"]), wheel_labels=list(self.labels),
            metadata=metadata, partial=partial, message=message)
        shape = (n, train.n_cars, 3)
        return attach_seat_loads(result, track, train, ride_a(t_start + t) if n else np.zeros(0),
                                 np.array(r.get("car_omega", [])).reshape(shape),
                                 np.array(r.get("car_alpha", [])).reshape(shape))


def element_name(track, s):
    """Name of the track element at station s, or "" (no element names)."""
    extents = getattr(track, "element_extents", None) or {}
    if track.closed:
        s = float(track.wrap(s))
    for name, (a, b) in extents.items():
        if a <= s < b:
            return name
    return ""


def element_phrase(track, s):
    name = element_name(track, s)
    return f", element {name!r}" if name else ""


def failure_diagnosis(rec, diag_now):
    """What diverged: the wheel whose contact state moved most between the
    last accepted output and the solver's last contact evaluation (the
    failing Newton iterate), with its penetration and force in both."""
    if not rec.rows["diag"]:
        return "no step was accepted"
    last = rec.rows["diag"][-1]
    now = np.asarray(diag_now)
    jump = np.abs(now[:, contact_kernel.D_DELTA] - last[:, contact_kernel.D_DELTA])
    if not np.all(np.isfinite(jump)):
        w = int(np.argmin(np.isfinite(jump)))
        what = "a non-finite contact state"
    else:
        w = int(np.argmax(jump))
        what = f"its penetration jumped by {jump[w] * 1e3:.3f} mm"
    car, side, wtype, pos = rec.labels[w]
    body = "front axle" if car == 0 else f"car {car}"
    return (f"largest contact change: {body}, {side} bogie, {pos} {wtype} wheel: {what} "
            f"(delta {last[w, contact_kernel.D_DELTA] * 1e3:.3f} -> {now[w, contact_kernel.D_DELTA] * 1e3:.3f} mm, "
            f"F_N {last[w, contact_kernel.D_FN]:.0f} -> {now[w, contact_kernel.D_FN]:.0f} N)")

"""Step-convergence study of the real system on what the project reports.

Runs ``simulate`` (creep and rolling resistance on) over windows of the
ideal ride with steps 2e-3, 1.5e-3, 1e-3, 5e-4 and the reference 2.5e-4 s
and reports per step and window the errors against the reference of:

- the car g-loads: largest difference over all cars and axes (after the
  first ``T_SKIP`` s, the start transient);
- the running-wheel normal forces, relative to the largest of the
  reference window, and the creep forces |(F_x, F_y)| of all wheels
  relative to the largest creep force of the reference window;
- the vibration, as the project reports it: a_rel = car_acc -
  car_acc_ideal (:func:`coaster_exudyn.analysis.vibration.relative_acceleration`)
  after ``T_SKIP``; per band of :data:`BANDS`, car and axis the relative
  error of its band RMS (:func:`coaster_exudyn.app.metrics.band_rms`, the
  package's one band RMS: the record's content in the band, the number of
  ``summary.json``, ``band_rms.csv`` and the report), the frequency shift
  [Hz] and relative level error of the Welch PSD peak in the band
  (:func:`coaster_exudyn.analysis.vibration.relative_vibration`, 1 s Hann
  segments, 50 % overlap, the README's settings; 1 Hz bins, the peak
  Gaussian-interpolated between them and followed within
  ``PEAK_SEARCH_HZ`` of the reference's peak).
  A band enters only if the analysed record holds one period of its lower
  edge (T >= 1 / lo: 2 s for 0.5-5 Hz); the relative errors of a band count
  only the cars and axes whose reference band RMS is at least
  ``REL_FLOOR`` of the band's largest (a component 100 times below the
  band's level is not what the project reports; its absolute error is
  in the table all the same).

Error floor: with Newton tolerances 100x looser than today's defaults
(``SolverOptions.newton_relative_tolerance``/``absolute``, which this
study set) the differences were the Newton error, not the step's. The study can
run every step with tolerances ``TIGHT`` times smaller than the defaults
(1: the defaults themselves, see ``TIGHT``), so the differences fall with
the step and show its order. The step error of step h is estimated from the
difference d(h) to the reference step h_r by Richardson extrapolation for
second order, e(h) = d(h) h^2 / (h^2 - h_r^2) (``est_*``). Then the
candidate steps ``DEFAULT_TOLERANCE_STEPS`` and the default step run once
more with the default tolerances: their differences to the tight reference
are what a run's error is with those settings (step and Newton).

Sampling: every run is compared with the reference at the same times.
A run's output step is the smallest whole number of its steps reaching
``OUTPUT_STEP`` (2e-3 s; 3e-3 s for 1.5e-3 s: the recorder samples at the
first step at or after each output time, so 1.5e-3 s steps on a 2e-3 s
grid give a grid jittered by up to 1 ms); the reference records on the
every step and is read at each run's times, so both spectra come from the
same sample times (``t_mismatch``, the largest time difference, says so).
``irregular_samples`` counts a run's output intervals off its output step:
Exudyn's adaptive step (``simulate``'s solver settings) halved the step
after a Newton failure there; that run's grid is no longer uniform and the
spectra are taken after linear resampling (of run and reference alike).

Windows: ``--window SPEC`` (repeatable), SPEC = ``STATION[:DURATION]`` with
STATION a front-axle station [m] or an element name of the track file with
an optional offset (``turnaround+30``: 30 m after the element's start);
without ``--window`` one window at ``--s-from`` for ``--duration``.

Usage: ``python scripts/step_study.py [--out out/step_study] [--s-from 150]
[--duration 1.0] [--window drop+7.4:3.2 --window turnaround+30:3.2]
[--save-signals] [--quick]``; writes ``step_study.csv`` (one row per window, step and
tolerance), ``step_study_bands.csv`` (one row per window, step, tolerance,
band, car and axis) and ``step_study.json`` there.
``main(argv)`` returns the result dict of the first window, with all
windows under ``"windows"`` (``scripts/bench_step.py`` uses it).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from coaster_exudyn.analysis.signals import band_mask
from coaster_exudyn.analysis.vibration import (DEFAULT_BANDS, relative_acceleration,
                                               relative_vibration)
from coaster_exudyn.app.metrics import band_rms
from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.errors import InputError
from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.real import simulate as sim
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.solver import SolverOptions
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

ROOT = Path(__file__).resolve().parents[1]
STEPS = (2e-3, 1.5e-3, 1e-3, 5e-4, 2.5e-4)   # the last is the reference
QUICK_STEPS = (2e-3, 1e-3)
DEFAULT_TOLERANCE_STEPS = ()   # candidate steps run again with the default tolerances (none: TIGHT = 1)
QUICK_DEFAULT_TOLERANCE_STEPS = ()
T_SKIP = 0.2   # [s] start transient excluded from every comparison
TIGHT = 1.0    # factor by which the study tightens both Newton tolerances. The defaults
               # (1e-10 / 1e-8) are the old ones / 100, the tolerances this study first
               # ran with; 10x tighter still (make bench, this window) put Newton failures
               # and step reductions into the 5e-4 and 1.5e-3 s runs (0.007 / 0.009 g,
               # 39 % / 97 % in 20-80 Hz), so the study now runs at the defaults
GOAL_G = 0.002     # [g] max g-load error of the chosen step (issue 13)
GOAL_FN = 0.01     # [-] max wheel-force error relative to the largest wheel force
GOAL_BAND = 0.05   # [-] max relative band-RMS error of the vibration: below the smallest
# between-case effect the README reports as a finding (creep lowers the longitudinal 5-20 Hz
# band RMS by 6 %); the default step with the default Newton tolerances errs by 3.3 % in
# 20-80 Hz on the first drop (this study, drop+7.4:3.2), so 5 % is what is accepted today
REL_FLOOR = 0.1    # [-] band components below this share of the band's largest: abs error only
BANDS = tuple(DEFAULT_BANDS) + (("80-100 Hz", 80.0, 100.0),)
"""The project's bands (README, scenarios, studies) and the top of the
spectrum the ISO weightings reach (not a project band)."""
PROJECT_BANDS = tuple(b[0] for b in DEFAULT_BANDS)
"""The bands the band-RMS goal ``GOAL_BAND`` applies to."""
WELCH_WINDOW_S = 1.0   # [s] Welch segment of the README's vibration figures
OUTPUT_STEP = 2e-3     # [s] the solver's default output step (500 Hz)
PEAK_SEARCH_HZ = 3.0   # [Hz] a run's band peak is sought this close to the reference's


def tightened(factor, **fields):
    """The default :class:`SolverOptions` with both Newton tolerances divided
    by ``factor`` (and ``fields`` replaced)."""
    d = SolverOptions()
    return SolverOptions(newton_relative_tolerance=d.newton_relative_tolerance / factor,
                         newton_absolute_tolerance=d.newton_absolute_tolerance / factor, **fields)


def parse_window(spec: str, track, default_duration: float) -> tuple[str, float, float]:
    """``STATION[:DURATION]`` -> (label, s_from [m], duration [s]); STATION a
    number [m] or ``element[+offset]`` of ``track.element_extents``."""
    station, _, dur = spec.partition(":")
    duration = float(dur) if dur else default_duration
    try:
        return station, float(station), duration
    except ValueError:
        pass
    name, _, off = station.partition("+")
    extents = track.element_extents
    if name not in extents:
        raise InputError(f"--window {spec!r}: no element {name!r} in the track; allowed: "
                         f"a station [m] or one of {', '.join(extents)} (with +offset [m])",
                         where="window")
    return station, float(extents[name][0]) + (float(off) if off else 0.0), duration


def _usable_bands(t_len: float):
    """Bands whose lower edge has one period in the analysed record (T >= 1/lo)."""
    return tuple(b for b in BANDS if b[1] * t_len >= 1.0 - 1e-9)


def _peak_frequency(f, p, k):
    """Frequency of the PSD maximum at bin ``k`` refined by Gaussian
    interpolation (a parabola through the log PSD of bins k-1, k, k+1;
    Gasior and Gonzalez, "Improving FFT frequency measurement resolution by
    parabolic and Gaussian spectrum interpolation", AIP Conf. Proc. 732,
    2004) [Hz]; the bin's frequency at the ends of the grid."""
    if k <= 0 or k >= len(f) - 1 or min(p[k - 1], p[k], p[k + 1]) <= 0:
        return float(f[k])
    lm, l0, lp = np.log(p[k - 1]), np.log(p[k]), np.log(p[k + 1])
    den = lm - 2.0 * l0 + lp
    off = 0.5 * (lm - lp) / den if den < 0 else 0.0     # within half a bin of a maximum
    return float(f[k] + min(max(off, -0.5), 0.5) * (f[1] - f[0]))


def _vibration(r, sel, bands, near=None):
    """Band RMS and Welch PSD peaks of a_rel after T_SKIP.

    The peak of each band, car and axis is the Welch PSD maximum in the band;
    with ``near`` (the reference's result) the maximum within
    ``PEAK_SEARCH_HZ`` of the reference's peak, so that a peak that moves is
    followed and not exchanged for another of similar level elsewhere in
    the band.
    """
    t = r.t[sel]
    a = relative_acceleration(r)[sel]
    rms = band_rms(t, a, [(lo, hi) for _, lo, hi in bands])          # (nb, n_cars, 3)
    vib = relative_vibration(t, a, bands=bands, window_s=min(WELCH_WINDOW_S, t[-1] - t[0]))
    f, p = vib.welch_frequencies, vib.welch_psd                         # (n_cars, 3, nf)
    peak_f = np.empty_like(rms)
    peak_p = np.empty_like(rms)
    for b, (_, lo, hi) in enumerate(bands):
        in_band = band_mask(f, lo, hi)
        for c in range(rms.shape[1]):
            for j in range(3):
                m = in_band if near is None else in_band & (
                    np.abs(f - near["peak_f"][b, c, j]) <= max(PEAK_SEARCH_HZ, f[1] - f[0]))
                idx = np.flatnonzero(m if m.any() else in_band)
                k = int(idx[np.argmax(p[c, j, idx])])
                peak_f[b, c, j] = _peak_frequency(f, p[c, j], k)
                peak_p[b, c, j] = p[c, j, k]
    return dict(rms=rms, peak_f=peak_f, peak_p=peak_p)


def _rel(x, ref, floor):
    """max |x - ref| / ref over the components with ref >= floor * max(ref)."""
    keep = ref >= floor * ref.max()
    return float((np.abs(x - ref)[keep] / ref[keep]).max())


def _on_grid(ref, t):
    """The reference's samples at the times ``t`` (its output step divides theirs)."""
    dt = float(np.median(np.diff(ref.t)))
    idx = np.clip(np.searchsorted(ref.t, t - 0.5 * dt), 0, len(ref.t) - 1)
    return SimpleNamespace(t=ref.t[idx], car_acc=ref.car_acc[idx], car_acc_ideal=ref.car_acc_ideal[idx],
                           wheel_diag=ref.wheel_diag[idx]), float(np.abs(ref.t[idx] - t).max())


def _differences(r, ref, run, bands, vref):
    """Errors of run ``r`` against ``ref`` (the reference at r's times) after T_SKIP."""
    sel = r.t >= r.t[0] + T_SKIP
    dg = np.abs(r.car_acc[sel] - ref.car_acc[sel])
    fn_ref = ref.wheel_diag[sel][:, run, contact_kernel.D_FN]
    dfn = np.abs(r.wheel_diag[sel][:, run, contact_kernel.D_FN] - fn_ref)
    ft = r.wheel_diag[sel][..., [contact_kernel.D_FX, contact_kernel.D_FY]]
    ft_ref = ref.wheel_diag[sel][..., [contact_kernel.D_FX, contact_kernel.D_FY]]
    dft = np.linalg.norm(ft - ft_ref, axis=-1)
    ft_max = float(np.linalg.norm(ft_ref, axis=-1).max())
    d = dict(max_dg=float(dg.max()), max_dg_x=float(dg[..., 0].max()),
             max_dg_y=float(dg[..., 1].max()), max_dg_z=float(dg[..., 2].max()),
             max_dFN=float(dfn.max()), max_dFN_rel=float(dfn.max() / np.abs(fn_ref).max()),
             max_dFt=float(dft.max()), max_dFt_rel=float(dft.max() / ft_max) if ft_max > 0 else math.nan)
    v = _vibration(r, sel, bands, near=vref) if bands else None
    per = {}
    for b, (name, _, _) in enumerate(bands):
        ref_rms = vref["rms"][b]
        per[name] = dict(
            rms_rel=_rel(v["rms"][b], ref_rms, REL_FLOOR),
            rms_abs=float(np.abs(v["rms"][b] - ref_rms).max()),
            peak_df=float(np.abs(v["peak_f"][b] - vref["peak_f"][b]).max()),
            peak_p_rel=_rel(v["peak_p"][b], vref["peak_p"][b], REL_FLOOR),
            ref_rms_max=float(ref_rms.max()))
    d["bands"] = per
    d["max_band_rms_rel"] = max(x["rms_rel"] for x in per.values()) if per else math.nan
    return d, v


SHRINK = 1e-9   # [-] output steps of several steps are shortened by this fraction (see output_step)


def _multiple(h: float, at_least: float) -> float:
    """Output step m h, the smallest whole number m of steps h reaching
    ``at_least`` [s]; shortened by ``SHRINK`` when m > 1 (the recorder
    samples at the first step with t + 1e-12 >= the next output time; with
    the exact m h the summed output times can land a rounding error above
    a step's time and the sample slips one step later: a jittered grid)."""
    m = max(1, math.ceil(at_least / h - 1e-6))
    return h if m == 1 else m * h * (1.0 - SHRINK)


def output_step(h: float) -> float:
    """Output step of a run with step ``h`` [s]: the smallest whole number of
    steps reaching ``OUTPUT_STEP`` (2e-3 s; 3e-3 s for 1.5e-3 s steps, a
    333 Hz rate that still resolves the 100 Hz band)."""
    return _multiple(h, OUTPUT_STEP)


def reference_output_step(steps) -> float:
    """Output step of the reference whose grid holds every run's output
    times: the greatest common divisor of their output steps, a whole number
    of reference steps [s]."""
    us = [round(output_step(h) * 1e7) for h in steps[:-1]] or [round(OUTPUT_STEP * 1e7)]
    g = math.gcd(*us) / 1e7
    k = g / steps[-1]
    if g < steps[-1] * (1 - 1e-6) or abs(k - round(k)) > 1e-6:
        raise InputError(f"the reference step {steps[-1]:g} s does not divide the common output "
                         f"step {g:g} s of the steps {steps[:-1]}", where="steps")
    return _multiple(steps[-1], g)


def run_window(track, train, ride, label, s_from, duration, steps, default_steps, tangential,
               save=None):
    """All steps over one window: the rows and the per-component band table."""
    t_start = float(np.interp(s_from, ride.s_z, ride.t))
    # a whole number of every run's output steps: Exudyn takes round(duration / h)
    # steps of duration / that number, so 3.2 s at 1.5e-3 s would run 1.50023e-3 s
    # steps whose times drift 0.5 ms off the reference's over the window
    whole = round(1e7 * OUTPUT_STEP)
    for h in steps + tuple(default_steps):
        n = round(output_step(h) / (1.0 - SHRINK) * 1e7) if output_step(h) != h else round(h * 1e7)
        whole = whole * n // math.gcd(whole, n)
    duration = math.ceil(duration / (whole / 1e7) - 1e-6) * (whole / 1e7)
    kw = dict(ride=ride, t_start=t_start, duration=duration,
              options=RealOptions(tangential=tangential), progress=False)
    runs, cpu = {}, {}
    hr = steps[-1]
    out_of = {h: output_step(h) for h in steps}
    # the reference records every step: a run whose Newton failed somewhere
    # continues on Exudyn's reduced steps (h/2, h/4: multiples of 2.5e-4 s
    # for h >= 5e-4 s), and its samples must still find the reference's
    reference_output_step(steps)       # checks that h_r divides the common grid
    out_of[hr] = hr
    for h in steps:
        c0 = time.process_time()
        runs[h, "tight"] = sim.simulate(track, train, solver=tightened(TIGHT, step=h, output_step=out_of[h]),
                                        **kw)
        cpu[h, "tight"] = time.process_time() - c0
    for h in sorted(set(default_steps) | {sim.DEFAULT_STEP}, reverse=True):
        if TIGHT == 1.0 and (h, "tight") in runs and out_of[h] == output_step(h):
            # the same settings: the tight run is the default run
            runs[h, "default"], cpu[h, "default"] = runs[h, "tight"], cpu[h, "tight"]
            continue
        c0 = time.process_time()
        runs[h, "default"] = sim.simulate(track, train, solver=SolverOptions(step=h, output_step=output_step(h)),
                                          **kw)
        cpu[h, "default"] = time.process_time() - c0
    ref_full = runs[hr, "tight"]
    if save is not None:
        np.savez_compressed(save, **{f"{k}_{h:g}_{tol}": getattr(r, k) for (h, tol), r in runs.items()
                                     for k in ("t", "car_acc", "car_acc_ideal")})
    on_grid = {}        # output step -> (reference on that grid, its vibration)
    sel = ref_full.t >= ref_full.t[0] + T_SKIP
    t_len = float(ref_full.t[sel][-1] - ref_full.t[sel][0])
    bands = _usable_bands(t_len)
    run = train.wheel_table().type_code == 0
    rows, comp = [], []
    for (h, tol), r in runs.items():
        if (h, tol) == (hr, "tight"):
            continue
        ref, mismatch = _on_grid(ref_full, r.t)
        key = round(float(np.median(np.diff(r.t))), 9)
        if key not in on_grid:
            on_grid[key] = _vibration(ref, ref.t >= ref.t[0] + T_SKIP, bands) if bands else None
        vref = on_grid[key]
        d, v = _differences(r, ref, run, bands, vref)
        rich = h * h / (h * h - hr * hr) if tol == "tight" else 1.0
        dts = np.diff(r.t)
        irregular = int(np.count_nonzero(np.abs(dts - np.median(dts)) > 1e-6 * np.median(dts)))
        d.update(window=label, step=h, tolerance=tol, output_step=output_step(h),
                 t_mismatch=mismatch, irregular_samples=irregular, est_error_g=d["max_dg"] * rich,
                 est_error_FN_rel=d["max_dFN_rel"] * rich,
                 est_band_rms_rel=d["max_band_rms_rel"] * rich, cpu_s=cpu[h, tol],
                 real_time_factor=float(r.metadata["real_time_factor"]))
        rows.append(d)
        for b, (name, _, _) in enumerate(bands):
            for c in range(v["rms"].shape[1]):
                for j, ax in enumerate("xyz"):
                    comp.append(dict(window=label, step=h, tolerance=tol, band=name, car=c + 1,
                                     axis=ax, ref_rms_g=vref["rms"][b, c, j], rms_g=v["rms"][b, c, j],
                                     ref_peak_hz=vref["peak_f"][b, c, j], peak_hz=v["peak_f"][b, c, j],
                                     ref_peak_g2_per_hz=vref["peak_p"][b, c, j],
                                     peak_g2_per_hz=v["peak_p"][b, c, j]))
    tight = [r for r in rows if r["tolerance"] == "tight"]
    for a, b in zip(tight[:-1], tight[1:]):   # observed order from successive differences
        b["order_g"] = math.log(a["max_dg"] / max(b["max_dg"], 1e-300)) / math.log(a["step"] / b["step"])
    ok = {r["step"]: _meets(r) for r in rows if _at_default(r)}
    chosen = next(r for r in rows if r["tolerance"] == "default" and r["step"] == sim.DEFAULT_STEP)
    return dict(window=label, s_from=s_from, t_start=t_start, duration=duration, tangential=tangential,
                reference_step=hr, tight_factor=TIGHT, t_skip=T_SKIP, analysed_s=t_len,
                bands=[list(b) for b in bands],
                bands_skipped=[b[0] for b in BANDS if b not in bands],
                s_range=[float(ref_full.s_z[0]), float(ref_full.s_z[-1])],
                v_range=[float(ref_full.v.min()), float(ref_full.v.max())],
                reference_output_step=out_of[hr], reference_cpu_s=cpu[hr, "tight"],
                rows=rows, chosen_step=sim.DEFAULT_STEP,
                chosen_meets_goals=bool(chosen["max_dg"] <= GOAL_G and chosen["max_dFN_rel"] <= GOAL_FN),
                chosen_meets_vibration_goal=ok[sim.DEFAULT_STEP][1],
                largest_step_meeting_goals=max((h for h, m in ok.items() if m[0]), default=None),
                largest_step_meeting_all=max((h for h, m in ok.items() if m[0] and m[1]), default=None),
                first_failing_band=_first_failing(rows)), comp


def _at_default(r):
    """A row run at the default Newton tolerances (with TIGHT = 1 every row)."""
    return r["tolerance"] == "default" or TIGHT == 1.0


def _meets(r):
    """(g-load and wheel-force goals, band-RMS goal) of one row."""
    gf = bool(r["max_dg"] <= GOAL_G and r["max_dFN_rel"] <= GOAL_FN)
    bands = [x["rms_rel"] for n, x in r["bands"].items() if n in PROJECT_BANDS]
    return gf, bool(all(e <= GOAL_BAND for e in bands)) if bands else None


def _first_failing(rows):
    """Band whose RMS error first exceeds GOAL_BAND going up in step (default tolerances)."""
    for r in sorted((r for r in rows if _at_default(r)), key=lambda r: r["step"]):
        worst = max(((n, x) for n, x in r["bands"].items() if n in PROJECT_BANDS),
                    key=lambda kv: kv[1]["rms_rel"], default=None)
        if worst and worst[1]["rms_rel"] > GOAL_BAND:
            return dict(step=r["step"], band=worst[0], rms_rel=worst[1]["rms_rel"])
    return None


def _print(res):
    print(f"window {res['window']}: t = {res['t_start']:.3f} + {res['duration']} s, s_z "
          f"{res['s_range'][0]:.1f}-{res['s_range'][1]:.1f} m, v {res['v_range'][0]:.1f}-"
          f"{res['v_range'][1]:.1f} m/s; differences to step {res['reference_step']:g} s (Newton "
          f"tolerances / {TIGHT:g}) over the {res['analysed_s']:.2f} s after {T_SKIP} s"
          + (f"; bands skipped (record < 1/lo): {', '.join(res['bands_skipped'])}"
             if res["bands_skipped"] else ""))
    names = [b[0] for b in res["bands"]]
    head = "".join(f" {n[:-3]:>9}" for n in names)
    print(f"{'step [s]':>9} {'Newton':>7} {'max dg [g]':>10} {'est [g]':>8} {'order':>5} "
          f"{'dFN rel':>7} {'dFt rel':>7} | band RMS rel. error{head} | peak df [Hz] / dP rel {'cpu [s]':>7} irregular")
    for r in res["rows"]:
        order = f"{r['order_g']:5.2f}" if "order_g" in r else f"{'':5s}"
        bands = "".join(f" {r['bands'][n]['rms_rel']:9.4f}" for n in names)
        peaks = " ".join(f"{r['bands'][n]['peak_df']:.1f}/{r['bands'][n]['peak_p_rel']:.3f}" for n in names)
        print(f"{r['step']:9.2e} {r['tolerance']:>7} {r['max_dg']:10.5f} {r['est_error_g']:8.5f} {order} "
              f"{r['max_dFN_rel']:7.4f} {r['max_dFt_rel']:7.4f} | {'':18s}{bands} | {peaks} {r['cpu_s']:7.1f} "
              f"{r['irregular_samples']:9d}")


def main(argv=None) -> dict:
    global T_SKIP
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("out/step_study"))
    p.add_argument("--s-from", type=float, default=150.0, help="start station [m]")
    p.add_argument("--duration", type=float, default=1.0, help="window [s]")
    p.add_argument("--window", action="append", default=None,
                   help="STATION[:DURATION], STATION in m or element[+offset m] (repeatable)")
    p.add_argument("--t-skip", type=float, default=None,
                   help=f"start transient excluded from every comparison [s] (default {T_SKIP})")
    p.add_argument("--normal-only", action="store_true", help="tangential contact off")
    p.add_argument("--quiet", action="store_true", help="no table on stdout")
    p.add_argument("--save-signals", action="store_true",
                   help="also write each run's t, car_acc, car_acc_ideal (signals_<window>.npz)")
    p.add_argument("--quick", action="store_true",
                   help="smoke test: steps 2e-3 and 1e-3 over 0.25 s")
    args = p.parse_args(argv)
    if args.t_skip is not None:
        T_SKIP = args.t_skip
    steps, default_steps = STEPS, DEFAULT_TOLERANCE_STEPS
    if args.quick:
        steps, default_steps = QUICK_STEPS, QUICK_DEFAULT_TOLERANCE_STEPS
    args.out.mkdir(parents=True, exist_ok=True)
    train = Train.from_file(ROOT / "models" / "default.toml")
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    windows = [parse_window(w, track, args.duration) for w in (args.window or [])] or [
        (f"{args.s_from:g}", args.s_from, args.duration)]
    if args.quick:
        windows = [(lab, s, min(d, T_SKIP + 0.05)) for lab, s, d in windows]
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")
    results, comps = [], []
    for label, s_from, duration in windows:
        save = args.out / f"signals_{label}.npz" if args.save_signals else None
        res, comp = run_window(track, train, ride, label, s_from, duration, steps, default_steps,
                               not args.normal_only, save)
        results.append(res)
        comps += comp
        if not args.quiet:
            _print(res)
    fields = ["window", "step", "tolerance", "max_dg", "max_dg_x", "max_dg_y", "max_dg_z", "max_dFN",
              "max_dFN_rel", "max_dFt", "max_dFt_rel", "output_step", "t_mismatch", "irregular_samples", "est_error_g", "est_error_FN_rel",
              "max_band_rms_rel", "est_band_rms_rel", "order_g", "cpu_s", "real_time_factor"]
    band_fields = [f"{n}_{k}" for n, _, _ in BANDS
                   for k in ("rms_rel", "rms_abs", "peak_df", "peak_p_rel")]
    with open(args.out / "step_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields + band_fields, extrasaction="ignore")
        w.writeheader()
        for res in results:
            for r in res["rows"]:
                flat = dict(r, **{f"{n}_{k}": x for n, b in r["bands"].items() for k, x in b.items()})
                w.writerow(flat)
    with open(args.out / "step_study_bands.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(comps[0]) if comps else ["window"])
        w.writeheader()
        w.writerows(comps)
    result = dict(results[0], windows=results, goals=dict(g=GOAL_G, wheel_force_rel=GOAL_FN,
                                                         band_rms_rel=GOAL_BAND, rel_floor=REL_FLOOR))
    (args.out / "step_study.json").write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()

"""The figures of a scenario run, drawn from its results (by
:func:`coaster_exudyn.app.scenario_run.run_scenario` as it runs, and by
``coaster-exudyn plot`` afterwards from the saved arrays): the ideal ride's,
each contact case's and all cases' side by side. Matplotlib is imported only
when a figure is drawn. Each function here is a job of
:class:`~.drawing.Drawer` (the ``run`` command draws them on a second
process): module-level, picklable arguments, returning the files written
(and, for :func:`scenario_figures_job`, the analysis errors)."""
from __future__ import annotations

import sys

import numpy as np

from ..errors import InputError
from .control import log
from .scenario_file import VIBRATION_SIGNALS


def track_figures(track, d):
    """The track's figures in ``d`` (:func:`~coaster_exudyn.plotting.track_plots.write_track_figures`)."""
    from ..plotting.track_plots import write_track_figures
    return write_track_figures(track, d)


def ideal_figures(d, ride, track, train):
    """``ideal_ride.png`` (speed and rigid-train g-loads over the whole ride,
    track elements named) and its table ``ideal_ride.csv``."""
    from ..ideal.gloads import rigid_train_gloads
    from ..plotting.ride_plots import plot_ideal_ride
    gl = rigid_train_gloads((track, train), ride)
    files = [plot_ideal_ride(ride, gl, d / "ideal_ride.png", track=track)]
    header = "t_s,s_z_m,v_m_s,a_m_s2," + ",".join(
        f"car{c + 1}_{ax}_g" for c in range(train.n_cars) for ax in "xyz")
    table = np.column_stack([ride.t, ride.s_z, ride.v, ride.a, gl[1].reshape(len(ride.t), -1)])
    np.savetxt(d / "ideal_ride.csv", table, delimiter=",", header=header, comments="")
    files.append(d / "ideal_ride.csv")
    return files


def case_figures(figures, case, res, acc, psd, chk, t_start, figs, case_dir, track=None,
                 quiet=True, label=""):
    """The figures of one contact case that ``figures`` names, every time
    axis on the ride's clock (``t_start`` + the run's time) with the track's
    elements named. Without figures matplotlib is not imported (1 s of a
    case process's start)."""
    if not figures:
        return []
    from ..plotting import real_plots as rp
    from ..plotting import vibration_plots as vp
    from ..plotting.elements import RideClock
    log(quiet, f"{label}: figures: {case} contact")
    clock = RideClock.of_result(res, track)
    files = []
    if chk is not None and "envelope" in figures:
        for car in range(1, res.n_cars + 1):
            files.append(vp.plot_acceleration_envelope(chk, car, figs / f"envelope_{case}_car{car}.png",
                                                       case=case))
    if "g_loads" in figures:
        for car in range(res.n_cars):
            files.append(vp.plot_g_loads(res.t + t_start, acc, car,
                                         figs / f"g_loads_{case}_car{car + 1}.png",
                                         title=f"car {car + 1}: chassis g-loads, {case} contact",
                                         clock=clock))
    if "spectrograms" in figures and psd is not None:
        files += vp.plot_spectrograms(psd, figs / f"spectrograms_{case}", t_offset=t_start,
                                      case=case)
    if "real_vs_ideal" in figures:
        files.append(rp.plot_real_vs_ideal_gloads(res, case_dir / "gloads_real_vs_ideal.png",
                                                  track=track))
    if "wheel_forces" in figures:
        files.append(rp.plot_wheel_forces(res, case_dir / "wheel_forces.png", track=track))
    if "energy_balance" in figures:
        files.append(rp.plot_energy_balance(res, case_dir / "energy_balance.png", track=track))
    return files


def scenario_figures_job(scenario, results, psds, t_start, out, track=None):
    """:func:`scenario_figures` as a drawing job: (files, errors)."""
    errors = []
    files = scenario_figures(scenario, results, psds, t_start, out, track, quiet=True,
                             errors=errors)
    return files, errors


def relative_vibration_files(scenario, results, track, train, d, with_max_psd=()):
    """The vibration as real minus ideal and by the paper's high pass under
    ``d`` (CSV and figures, :func:`~coaster_exudyn.plotting.vibration_plots.
    write_relative_vibration`), with the bands of the metrics (so that
    ``band_rms.csv`` holds the numbers of ``summary.json``).
    ``with_max_psd``: the max-PSD figure names drawn beside it in
    ``figures/`` (``max_psd_vs_time``, ``max_psd_vs_frequency``, of the
    scenario's ``analysis.vibration`` signal), which it does not draw again."""
    from ..plotting.vibration_plots import write_relative_vibration
    an = scenario.analysis
    shortest = min(float(r.t[-1] - r.t[0]) for r in results.values())
    bands = [(f"{lo:g}-{hi:g} Hz", lo, hi) for lo, hi in an["bands_hz"]]
    signal = an.get("vibration", VIBRATION_SIGNALS[0])
    drawn = [(signal, name.removeprefix("max_psd_vs_")) for name in with_max_psd]
    return write_relative_vibration(results, track, d, train=train, bands=bands,
                                    window_s=min(an["window_s"], shortest),
                                    overlap=an["overlap"], cutoff_hz=an["cutoff_hz"],
                                    order=an["order"], drawn=drawn)


def animation_file(run_dir, path, frames=50):
    """A saved case's animation (:func:`~coaster_exudyn.plotting.animation.render_animation`)."""
    from ..plotting.animation import render_animation
    return [render_animation(run_dir, path, frames=frames)]


def scenario_figures(scenario, results, psds, t_start, out, track=None, quiet=True, errors=None):
    """The figures of all cases together (``figures/``): the ideal g-loads
    per car and the maximum PSD vs time and vs frequency of every case side
    by side, of a_rel or the paper's high pass (``analysis.vibration``).
    An analysis error of the max-PSD figures goes to ``errors`` as (what,
    InputError) when a list is given (the caller flags the cases), else to
    stderr."""
    an, figs, files = scenario.analysis, out / "figures", []
    if not an["figures"] or not results:
        return files                                    # matplotlib not imported
    from ..plotting import vibration_plots as vp
    from ..plotting.elements import RideClock
    log(quiet, f"{scenario.name}: figures: all cases")
    clock = RideClock.of_result(next(iter(results.values())), track)
    if "g_loads" in an["figures"]:
        res = next(iter(results.values()))
        ideal = np.asarray(res.car_acc_ideal)
        if np.all(np.isfinite(ideal)):
            for car in range(res.n_cars):
                files.append(vp.plot_g_loads(res.t + t_start, ideal, car,
                                             figs / f"g_loads_ideal_car{car + 1}.png",
                                             title=f"car {car + 1}: ideal (rigid-train) g-loads",
                                             clock=clock))
    wanted = [w for w in ("max_psd_vs_time", "max_psd_vs_frequency") if w in an["figures"]]
    if not wanted:
        return files
    from ..analysis.vibration import RelativeVibration
    shortest = min(float(r.t[-1] - r.t[0]) for r in results.values())
    signal = an.get("vibration", VIBRATION_SIGNALS[0])
    try:
        vib = {case: RelativeVibration.from_result(
                   r, None, method=signal, element_extents={},
                   bands=[(f"{lo:g}-{hi:g} Hz", lo, hi) for lo, hi in an["bands_hz"]],
                   window_s=min(an["window_s"], shortest), overlap=an["overlap"],
                   cutoff_hz=an["cutoff_hz"], order=an["order"])
               for case, r in results.items()}
    except InputError as exc:
        if errors is None:
            print(f"  max-PSD figures of {signal}: {exc}", file=sys.stderr, flush=True)
        else:
            errors.append((f"max-PSD figures of {signal}", exc))
        return files
    if "max_psd_vs_time" in wanted:
        files.append(vp.plot_max_psd_vs_time(vib, figs / "max_psd_vs_time.png", t_offset=t_start,
                                             clock=clock))
    if "max_psd_vs_frequency" in wanted:
        files.append(vp.plot_max_psd_vs_frequency(vib, figs / "max_psd_vs_frequency.png"))
    return files

"""Figure of a speed sweep: sigma and zeta against speed per mode family."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_speed_sweep(sweep, path, title=None) -> Path:
    """Two panels, sigma [1/s] and zeta [-] against speed [m/s], one line per
    mode family (the least damped family drawn bold), each critical speed a
    vertical dashed line with its value.

    Parameters
    ----------
    sweep : coaster_exudyn.stability.sweep.SweepResult
    path : path
        PNG to write.
    title : str, optional
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    speed_sweep_figure(sweep, title).savefig(path, dpi=120)
    return path


def speed_sweep_figure(sweep, title=None):
    """The figure of :func:`plot_speed_sweep`, not saved."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(12, 7), layout="constrained")
    ax_s, ax_z = fig.subplots(2, 1, sharex=True)
    least = sweep.least_damped_family
    v = sweep.speeds
    for k, label in enumerate(sweep.labels):
        f = np.nanmean(sweep.frequency[:, k])
        kw = dict(lw=2.5, zorder=3) if k == least else dict(lw=1.0, alpha=0.8)
        # ten colours, then the same with dashes and squares: no two families alike
        kw.update(color=f"C{k % 10}", ls=("-", "--", ":")[min(k // 10, 2)],
                  marker=("o", "s", "^")[min(k // 10, 2)], ms=3)
        name = f"{k}: {label} (~{f:.1f} Hz)" + (" least damped" if k == least else "")
        ax_s.plot(v, sweep.sigma[:, k], label=name, **kw)
        ax_z.plot(v, sweep.zeta[:, k], **kw)
    for ax in (ax_s, ax_z):
        ax.axhline(0.0, color="k", lw=0.8)
        ax.grid(alpha=0.3)
    for c in sweep.critical:
        for ax in (ax_s, ax_z):
            ax.axvline(c["speed"], color="r", ls="--", lw=1.2)
        ax_s.annotate(f"V_crit {c['speed']:.1f} m/s\n(family {c['family']}, {c['frequency']:.1f} Hz)",
                      (c["speed"], 0.0), textcoords="offset points", xytext=(5, 10), color="r",
                      fontsize=8)
    ax_s.set_ylabel("sigma = Re(lambda) [1/s]")
    ax_z.set_ylabel("damping ratio zeta [-]")
    ax_z.set_xlabel("speed v [m/s]")
    ax_s.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="mode family (shape at the first speed)",
                title_fontsize=7)
    ax_s.set_title(title or f"Speed sweep, creep {'on' if sweep.tangential else 'off'}"
                   + ("" if sweep.critical else f": no crossing below {v[-1]:g} m/s"))
    return fig


def plot_parameter_chart(rows, key, path, unit="", title=None) -> Path:
    """Critical speed [m/s] (top) and the least damped mode's sigma [1/s] and
    zeta [-] at the sweep's top speed (bottom, each point with its
    frequency) against a parameter's values; non-numeric values (named
    sets) are placed at equal spacing, values over a decade on a log axis
    ticked at the values. Where an eigenvalue outside the tracked band is
    less damped than the band's least damped mode (``row.largest_real``),
    its real part is drawn too, and the speed from which one is positive
    (``row.unstable_from``) is marked in the top panel."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        x = np.array([float(r.value) for r in rows])
        ticks = None
    except (TypeError, ValueError):
        x = np.arange(len(rows), dtype=float)
        ticks = [str(r.value) for r in rows]
    fig, (ax_c, ax_s) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, layout="constrained")
    vc = np.array([r.critical_speed for r in rows])
    top = rows[0].top_speed if rows else float("nan")
    ax_c.plot(x, vc, "o-", color="r",
              label="critical speed (a mode in the band crosses)" if np.isfinite(vc).any() else None)
    none = ~np.isfinite(vc)
    if none.any():
        # a marker at the top speed for the values without a crossing
        ax_c.plot(x[none], np.full(none.sum(), top), "^", color="0.5",
                  label=f"no crossing below {top:g} m/s")
    sigma = np.array([r.sigma for r in rows])
    big = np.array([getattr(r, "largest_real", np.nan) for r in rows], float)
    v_un = np.array([getattr(r, "unstable_from", np.nan) for r in rows], float)
    if np.isfinite(v_un).any():
        ax_c.plot(x, v_un, "X", color="m", ms=9,
                  label="unstable from: an eigenvalue outside the band has Re > 0")
    ax_c.legend(fontsize=8, loc="lower right")
    ax_c.set_ylim(0, top * 1.1)
    ax_c.set_ylabel("critical speed [m/s]")
    lines = ax_s.plot(x, sigma, "o-", label="sigma of the least damped mode in the band [1/s]")
    for xi, si, r in zip(x, sigma, rows):
        if np.isfinite(si):
            ax_s.annotate(f"{r.frequency:.1f} Hz", (xi, si), textcoords="offset points",
                          xytext=(4, 5), fontsize=7, color="C0")
    if np.any(big > sigma + 1e-6):
        lines += ax_s.plot(x, big, "x:", color="m", ms=8,
                           label="largest Re(lambda) of all eigenvalues [1/s]")
    ax_z = ax_s.twinx()
    z = np.array([r.zeta for r in rows])
    lines += ax_z.plot(x, z, "s--", color="C1", label="its damping ratio zeta [-] (right axis)")
    if np.isfinite(z).any():
        # from zero (or below): a chart whose values agree to 1e-13 must
        # not draw their round-off on an offset axis
        ax_z.set_ylim(1.1 * min(0.0, np.nanmin(z)), 1.1 * max(0.0, np.nanmax(z)) or 1.0)
    ax_s.axhline(0.0, color="k", lw=0.8)
    ax_s.set_ylabel(f"least damped sigma at {top:g} m/s [1/s]")
    ax_z.set_ylabel("its damping ratio zeta [-]")
    ax_s.set_xlabel(f"{key}" + (f" [{unit}]" if unit else ""))
    # below the panels: inside, it hides the points of one of the two axes
    fig.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="outside lower center",
               ncols=2)
    if ticks is not None:
        ax_s.set_xticks(x, ticks)
    elif len(x) > 2 and np.all(x > 0) and x.max() / x.min() >= 10:
        ax_s.set_xscale("log")      # a chart over decades (stiffness, damping)
        # ticked at the values: matplotlib's minor labels (3x10^4 4x10^4 ...) collide
        ax_s.set_xticks(x, [f"{v:g}" for v in x])
        ax_s.xaxis.set_minor_formatter(NullFormatter())
    for ax in (ax_c, ax_s):
        ax.grid(alpha=0.3)
    for ax in (ax_c, ax_s, ax_z):
        ax.margins(x=0.08)          # room for the last point's frequency
    ax_c.set_title(title or f"Stability chart: {key}", fontsize=10)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_speed_spectra(spectra, classes, path, title=None, unit="g", f_max=None) -> Path:
    """PSD per speed on a frequency axis and on a wavelength axis, each peak
    marked by its class (o fixed-frequency, s fixed-wavelength, x unclassified).

    Parameters
    ----------
    spectra : list of coaster_exudyn.stability.spectral.RideSpectrum
    classes : list of coaster_exudyn.stability.spectral.PeakClass
    path : path
        PNG to write.
    f_max : float, optional
        Highest frequency drawn [Hz] (on both axes: lambda >= v / f_max).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, (ax_f, ax_l) = plt.subplots(1, 2, figsize=(13, 5), layout="constrained")
    # the class names of stability.spectral (app layer: not imported here)
    marker = {"fixed-frequency": "o", "fixed-wavelength": "s"}
    for k, sp in enumerate(spectra):
        color = f"C{k}"
        m = (sp.f > 0) & (sp.f <= (np.inf if f_max is None else f_max))
        ax_f.semilogy(sp.f[m], sp.psd[m], color=color, lw=1.0, label=f"{sp.speed:g} m/s")
        ax_l.loglog(sp.wavelength[m], sp.psd_spatial[m], color=color, lw=1.0)
        for c in classes:
            if c.speed != sp.speed:
                continue
            p = np.interp(c.frequency, sp.f, sp.psd)
            mk = marker.get(c.kind, "x")
            ax_f.plot(c.frequency, p, mk, color=color, mfc="none", ms=8)
            ax_l.plot(c.wavelength, p * sp.speed, mk, color=color, mfc="none", ms=8)
    ax_f.set_xlabel("frequency f [Hz]")
    ax_f.set_ylabel(f"PSD [{unit}^2/Hz]")
    ax_l.set_xlabel("wavelength lambda = v / f [m]")
    ax_l.set_ylabel(f"spatial PSD v P(f) [{unit}^2 m]")
    ax_l.invert_xaxis()
    for ax in (ax_f, ax_l):
        ax.grid(alpha=0.3, which="both")
    ax_f.plot([], [], "ko", mfc="none", label="fixed-frequency peak")
    ax_f.plot([], [], "ks", mfc="none", label="fixed-wavelength peak")
    ax_f.plot([], [], "kx", label="unclassified peak")
    ax_f.legend(fontsize=8)
    fig.suptitle(title or "Temporal or spatial: the same section at several speeds")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

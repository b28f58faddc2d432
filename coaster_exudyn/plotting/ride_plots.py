"""Figures of the ideal (one-DOF) ride, written to files (Agg, never a window)."""
from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def plot_ideal_ride(ride, gloads, path, track=None):
    """Speed profile and rigid-train g-loads per car (x, y, z in car axes).

    Parameters
    ----------
    ride : IdealRide
    gloads : (t, acc)
        From :func:`coaster_exudyn.ideal.rigid_train_gloads`: times [s] and
        felt g-loads (nt, n_cars, 3) [g].
    path : str or Path
        PNG file to write.
    track : Track, optional
        Names the track elements along the time axis (:mod:`.elements`).

    Returns
    -------
    Path
    """
    t_g, acc = gloads
    fig = Figure(figsize=(10, 10))
    FigureCanvasAgg(fig)
    axes = fig.subplots(4, 1, sharex=True)
    ax = axes[0]
    ax.plot(ride.t, ride.v, color="k", lw=1.2, label="v = ds_z/dt")
    ax.set_ylabel("speed [m/s]")
    ax2 = ax.twinx()
    # no line down to 0 where a closed track's lap ends (a gap at the wrap)
    s_w = np.array(ride.s_z_wrapped, float)
    s_w[1:][np.diff(s_w) < -0.5 * np.nanmax(s_w)] = np.nan
    ax2.plot(ride.t, s_w, color="tab:blue", lw=0.8, alpha=0.6)
    ax2.set_ylabel("s_z [m]", color="tab:blue")
    title = f"ideal ride: {ride.options.get('train', '')} on {ride.options.get('track', '')}"
    if ride.stalled:
        title += f" - STALLED at s_z = {ride.stall_s:.1f} m"
    ax.set_title(title)
    for k, (axis, label) in enumerate(zip(axes[1:], ("x (forward)", "y (left)", "z (up)"))):
        for c in range(acc.shape[1]):
            axis.plot(t_g, acc[:, c, k], lw=0.9, label=f"car {c + 1}")
        axis.set_ylabel(f"g-load {label} [g]")
        axis.grid(True, alpha=0.3)
    axes[1].legend(loc="upper right", ncol=min(acc.shape[1], 6), fontsize=8)
    axes[0].grid(True, alpha=0.3)
    axes[-1].set_xlabel("ride time t [s]")
    from .elements import label_column, track_extents
    from .layout import fixed_layout, save_figure, top_margin
    extents, period = track_extents(track)
    named = label_column(axes, ride.t, ride.s_z, extents, period) if extents else []
    # fixed margins (a constrained layout measured every element name at each draw)
    fixed_layout(fig, top=top_margin(named, titled=True, suptitle=False), left=0.8, right=0.8,
                 hspace=0.12)
    return save_figure(fig, path, dpi=110)

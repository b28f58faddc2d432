"""A full lap of the demo track with the real system: the long run of ``make bench``.

``main(out_dir) -> dict``. The default train, normal and tangential contact,
the left front-axle bogie on its pitch joint, driven along the ideal lap
(full losses) from t = 0.5 s to 0.5 s before its end (~219 s of ride,
station to station). Reports the end-to-end real-time factor of
``simulate()``, the largest wheel gap and where, the largest deviation of
the chassis g-loads from the rigid train's, and the energy balance
T + V + E_el + D - W_drive over the lap. The result is saved under
``out_dir/lap`` (replay: ``coaster-exudyn replay out/bench/lap``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coaster_exudyn.contact import kernel as K
from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

ROOT = Path(__file__).resolve().parents[1]


def main(out_dir="out/bench", quick=False) -> dict:
    # quick: 0.2 s of real ride on the first drop (from s_z = 150 m)
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    train = Train.from_file(ROOT / "models" / "default.toml")
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, laps=1.0)
    t0, dur = ((float(np.interp(150.0, ride.s_z, ride.t)), 0.2) if quick else
               (0.5, float(ride.t[-1]) - 1.0))
    r = simulate(track, train, ride=ride, t_start=t0, duration=dur,
                 tangential=True, progress=not quick, out_dir=Path(out_dir) / "lap",
                 options=RealOptions(front_axle_bogie_pitch=True))
    gap = -r.wheel_diag[:, :, K.D_DELTA]
    i, w = np.unravel_index(np.argmax(gap), gap.shape)
    return dict(ride_s=float(r.t[-1]), s_end=float(r.s_z[-1]),
                rtf_simulate=float(r.metadata["real_time_factor"]),
                max_wheel_gap_mm=float(gap.max() * 1e3), max_gap_at_s=float(r.s_z[i]),
                max_gap_wheel=list(r.wheel_labels[w]),
                max_gload_deviation_g=float(np.abs(r.car_acc - r.car_acc_ideal).max()),
                energy_balance_J=float(np.ptp(r.total_energy())),
                kinetic_max_J=float(r.kinetic.max()))


def _parse_args(argv=None):
    """``[out_dir] [--quick]``: --quick selects the smallest sizes (a smoke
    test of the script, not a measurement)."""
    import argparse
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="out/bench", help="output directory")
    p.add_argument("--quick", action="store_true", help="smallest sizes (smoke test)")
    return p.parse_args(argv)


if __name__ == "__main__":
    a = _parse_args()
    print(main(a.out, quick=a.quick))

"""The demo lap's sections with the real system: per-section real-time factors.

``main(out_dir, full=False) -> dict``. The default train, creep and rolling
resistance on, driven along the ideal lap (full losses). A full lap is
~250 s of ride, several minutes of wall time even at the goal's RTF of 3,
too long for ``make bench``; so by default this runs a *sample*: a
``WINDOW`` s window from the middle of each section of the lap (station,
lift, drop, turnaround, loop, helix, heartline roll, brake run; the demo
track's elements, see ``_benchlib.SECTIONS``) with ``simulate()`` end to end
and reports per section:

- ``rtf_end_to_end``: simulated s per wall s of ``simulate()`` (building,
  settling, stepping, result), what one short study case costs;
- ``rtf_stepping``: the stepping alone (first to last output time, with the
  recorder), what the section costs inside a long run such as a full lap;
- ``contact_calls_per_step`` and the speed range of the window.

``python scripts/bench_lap.py --full [out_dir]`` runs the whole lap instead
(station to station, 0.5 s from either end) and also reports the largest
wheel gap and the energy balance; its result is saved under ``out_dir/lap``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib  # noqa: E402

WINDOW = 1.5   # [s] of ride per section sample


def _sample(out, quick=False):
    # quick: 0.2 s of the drop only (a smoke test of the script, not a measurement)
    window = 0.2 if quick else WINDOW
    res = {"window_s": window, "sections": {}}
    for name in (("drop",) if quick else _benchlib.SECTIONS):
        t0, extent = _benchlib.section_start(name)
        _r, m = _benchlib.run_window(t0, window, tangential=True)
        m.update(t_start=t0, element_extent_m=extent)
        res["sections"][name] = m
        print(f"   {name:15s} v {m['speed_range'][0]:5.1f}-{m['speed_range'][1]:5.1f} m/s  "
              f"RTF end to end {m['rtf_end_to_end']:5.2f}  stepping {m['rtf_stepping']:5.2f}  "
              f"contact calls/step {m['contact_calls_per_step']:5.2f}", flush=True)
    sec = res["sections"].values()
    res["min_rtf_stepping"] = min(m["rtf_stepping"] for m in sec)
    res["min_rtf_end_to_end"] = min(m["rtf_end_to_end"] for m in sec)
    return res


def _full(out):
    from coaster_exudyn.contact import kernel as contact_kernel
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    ride = _benchlib.ride()
    r = simulate(_benchlib.track(), _benchlib.train(), ride=ride, t_start=0.5,
                 duration=float(ride.t[-1]) - 1.0, progress=True,
                 out_dir=out / "lap", options=RealOptions(tangential=True, front_axle_bogie_pitch=True))
    gap = -r.wheel_diag[:, :, contact_kernel.D_DELTA]
    i, w = np.unravel_index(np.argmax(gap), gap.shape)
    return dict(ride_s=float(r.t[-1]), s_end=float(r.s_z[-1]),
                rtf_simulate=float(r.metadata["real_time_factor"]),
                max_wheel_gap_mm=float(gap.max() * 1e3), max_gap_at_s=float(r.s_z[i]),
                max_gap_wheel=list(r.wheel_labels[w]),
                max_gload_deviation_g=float(np.abs(r.car_acc - r.car_acc_ideal).max()),
                energy_balance_J=float(np.ptp(r.total_energy())),
                kinetic_max_J=float(r.kinetic.max()))


def main(out_dir="out/bench", full=False, quick=False) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = _full(out) if full else _sample(out, quick)
    (out / ("bench_lap_full.json" if full else "bench_lap.json")).write_text(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    a = _benchlib.parse_bench_args(__doc__, full=True)
    print(json.dumps(main(a.out, full=a.full, quick=a.quick), indent=2))

"""The paper's experiment (sect. 3, Figs. 4 and 5): soft excitation of the
default train on the demo track, normal vs normal + tangential contact.

``python scripts/paper_figures.py [--scenario FILE] [--out DIR] [--duration S]``
runs the scenario (``coaster-exudyn run``: g-loads, envelope check, ISO
2631-1 comfort, the paper's high-passed max-PSD figures under ``figures/``)
and then writes under ``vibration/`` both readings of the vibration, cases
side by side:

- a_rel = car_acc - car_acc_ideal, the real train's felt acceleration minus
  the rigid train's (the vibration itself): max PSD vs time and vs frequency
  (the Figs. 4/5 layout), Welch PSD with 90 % bounds, band RMS, band RMS per
  track element, and ``band_rms_comparison.csv`` (creep / normal per band);
- the paper's method, car_acc high-passed at 0.5 Hz: the Figs. 4/5
  analogues, which on this track mostly show the rigid ride's curve entries
  (1-2 Hz), not vibration.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    from coaster_exudyn.commands.run import run
    from coaster_exudyn.errors import CoasterError
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=str(HERE / "scenarios" / "paper_soft.toml"),
                   help="scenario file (default: scripts/scenarios/paper_soft.toml)")
    p.add_argument("--out", default="out/paper", help="output directory")
    p.add_argument("--duration", type=float, default=None, help="shorten the real run [s]")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    args = p.parse_args(argv)
    try:
        rc = run(args.scenario, args.out, args.duration, progress=not args.quiet)
    except CoasterError as exc:
        print(f"paper_figures: error: {exc}", file=sys.stderr)
        return 2
    from coaster_exudyn.excitation.scenarios import Scenario
    from coaster_exudyn.plotting.vibration_plots import write_relative_vibration
    from coaster_exudyn.real.results import RideResult
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train
    scenario = Scenario.from_file(args.scenario)
    results = {case: RideResult.load(Path(args.out) / case) for case in scenario.cases
               if (Path(args.out) / case / "arrays.npz").is_file()}
    vib_dir = Path(args.out) / "vibration"
    if results:
        # a shortened run (--duration) may be shorter than the scenario's window
        shortest = min(float(r.t[-1] - r.t[0]) for r in results.values())
        try:
            write_relative_vibration(results, Track.from_file(scenario.track_path), vib_dir,
                                     train=Train.from_file(scenario.train_path),
                                     window_s=min(scenario.analysis["window_s"], shortest),
                                     overlap=scenario.analysis["overlap"],
                                     cutoff_hz=scenario.analysis["cutoff_hz"],
                                     order=scenario.analysis["order"])
        except CoasterError as exc:
            print(f"paper_figures: error: {exc}", file=sys.stderr)
            return 2
    for what, name in (("a_rel, max PSD vs time", "max_psd_vs_time_relative.png"),
                       ("a_rel, max PSD vs frequency", "max_psd_vs_frequency_relative.png"),
                       ("a_rel, Welch PSD", "welch_psd_relative.png"),
                       ("a_rel, band RMS per element", "element_band_rms_relative_z.png"),
                       ("paper's high pass, Fig. 4 analogue", "max_psd_vs_time_paper_highpass.png"),
                       ("paper's high pass, Fig. 5 analogue",
                        "max_psd_vs_frequency_paper_highpass.png")):
        print(f"{what}: {vib_dir / name}")
    return rc


if __name__ == "__main__":
    sys.exit(main())

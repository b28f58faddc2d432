"""``coaster-exudyn run SCENARIO --out DIR [--duration S] [--quiet]``: run a scenario file.

Runs the ideal ride, the real system for each contact case of the scenario
and the analysis (paper sect. 3), writing results, CSVs and figures into DIR
(see :func:`coaster_exudyn.app.scenario.run_scenario`).

Exit status: 0 when every case ran to the end with all its analyses, 1 when
a case stopped early or an analysis failed, 2 for bad input, 130 after
Ctrl-C (the current case is saved with ``partial: true``).
"""
from __future__ import annotations

from pathlib import Path

from ..app.control import EXIT_INTERRUPTED, StopRequest, compiled_here
from ..errors import InputError


def report(result, out) -> None:
    """Print the status of each case and where the figures are."""
    for case, c in result.cases.items():
        status = c.status if c.status == "ok" else f"{c.status}: {c.message}"
        m = c.metrics
        env = m.get("envelope_passed")
        env_txt = "" if env is None or env != env else f", envelope {'pass' if env else 'FAIL'}"
        rtf = m.get("real_time_factor")
        rtf_txt = "" if rtf is None else f", {rtf:.2f} sim s / wall s"
        if rtf is not None and compiled_here():   # not a speed: the wall time holds the compiling
            rtf_txt = ", first run: includes compiling the numba kernels (no speed measured)"
        print(f"{result.name} [{case}]: {status}{env_txt}{rtf_txt}")
        for err in c.errors:
            print(f"{result.name} [{case}]: error: {err}")
    if result.interrupted:
        print(f"{result.name}: interrupted; the cases not started are missing")
    figs = [f for f in result.files if f.endswith(".png")]
    print(f"window t = {result.t_start:.2f} s + {result.duration:.2f} s; "
          f"{len(figs)} figures under {Path(out)}; summary {Path(out) / 'summary.json'}")


def run(scenario_path, out, duration=None, progress=True, figures="summary") -> int:
    """Load, optionally shorten, run and report a scenario; see the exit status above."""
    from ..app.scenario import Scenario, run_scenario
    scenario = Scenario.from_file(scenario_path)
    if duration is not None:
        try:
            scenario = scenario.with_duration(duration)
        except InputError as exc:   # the value is the command line's, not the file's
            raise InputError(exc.detail, where="--duration") from None
    scenario = scenario.with_figures(figures)
    stop = StopRequest()
    with stop.catch_sigint():
        result = run_scenario(scenario, out, progress=progress, stop=stop)
    report(result, out)
    if result.interrupted:
        return EXIT_INTERRUPTED
    return 0 if result.ok else 1


def _run(args) -> int:
    return run(args.scenario, args.out, args.duration, progress=not args.quiet,
               figures=args.figures)


def add_parser(subparsers):
    p = subparsers.add_parser("run", help="run a scenario file (real system and analysis)",
                              description="Run a scenario TOML: ideal ride, the real system "
                              "for each contact case, PSD / g-load / envelope / comfort analysis.")
    p.add_argument("scenario", help="scenario file (see scripts/scenarios/)")
    p.add_argument("--out", default="out/run", help="output directory")
    p.add_argument("--duration", type=float, default=None,
                   help="cut the real-run window to this many seconds [s]")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    from ..app.figures import FIGURE_CHOICE_HELP
    p.add_argument("--figures", default="summary", help=FIGURE_CHOICE_HELP)
    p.set_defaults(func=_run)
    return p

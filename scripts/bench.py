"""Run every ``scripts/bench_*.py`` and write their results as JSON.

Usage: ``python scripts/bench.py --out out/bench [--only real] [--quick]``.
Each bench module has ``main(out_dir, quick=False) -> dict`` (``quick``: its
smallest sizes, what the tests run); results are ratios measured in
this one run (the machine is shared and noisy, so only ratios within a run
mean much). Everything printed is also written to ``bench.txt``, the
results to ``bench.json``; a failing bench makes the exit status 1 after
the others ran. No timing is asserted.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import time
import traceback
from pathlib import Path

# the command line's process settings (numpy's BLAS on one thread, set when
# coaster_exudyn.cli is imported): the benches run as a user's command does;
# imported before any bench imports numpy
import coaster_exudyn.cli  # noqa: E402,F401

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out/bench", type=Path)
    parser.add_argument("--only", default=None, help="substring of bench module names")
    parser.add_argument("--quick", action="store_true",
                        help="each bench at its smallest sizes (a smoke test, not a measurement)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    failed = 0
    summary = {}
    log = open(args.out / "bench.txt", "w")

    def say(text):
        print(text, flush=True)
        log.write(text + "\n")
        log.flush()

    for path in sorted(HERE.glob("bench_*.py")):
        if args.only and args.only not in path.stem:
            continue
        # the machine's load says how much the wall-clock numbers below mean
        say(f"== {path.stem}   (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
        t0 = time.perf_counter()
        try:
            spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            result = module.main(args.out, quick=True) if args.quick else module.main(args.out)
        except Exception:  # a failing bench must not hide the others
            say(traceback.format_exc())
            failed += 1
            continue
        result = dict(result or {})
        result["wall_time_s"] = time.perf_counter() - t0
        result["load_average_after"] = os.getloadavg()[0]
        summary[path.stem] = result
        for key, value in result.items():
            if isinstance(value, dict):
                for k2, v2 in value.items():
                    say(f"   {key}.{k2}: {v2}")
            else:
                say(f"   {key}: {value}")
    (args.out / "bench.json").write_text(json.dumps(summary, indent=2, default=str))
    say(f"wrote {args.out / 'bench.json'} and {args.out / 'bench.txt'}")
    if not args.quick and {"bench_real", "bench_lap", "bench_step"} <= set(summary):
        # the performance tables of docs/performance.md, from this run's numbers only
        sys.path.insert(0, str(HERE))
        import _benchtable
        (args.out / "bench_tables.md").write_text(_benchtable.tables(summary) + "\n")
        say(f"wrote {args.out / 'bench_tables.md'}")
    log.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

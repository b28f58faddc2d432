"""Run every ``scripts/bench_*.py`` and write their results as JSON.

Usage: ``python scripts/bench.py --out out/bench [--only NAME] [--quick]``.
Each bench module has ``main(out_dir, quick=False) -> dict`` (``quick``: its
smallest sizes, what the tests run); results are ratios measured in this one run
(the machine is shared and noisy, so only ratios within a run mean much).
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
import traceback
from pathlib import Path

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
    for path in sorted(HERE.glob("bench_*.py")):
        if args.only and args.only not in path.stem:
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        print(f"== {path.stem}", flush=True)
        t0 = time.perf_counter()
        try:
            result = module.main(args.out, quick=True) if args.quick else module.main(args.out)
        except Exception:  # a failing bench must not hide the others
            traceback.print_exc()
            failed += 1
            continue
        result = dict(result or {})
        result["wall_time_s"] = time.perf_counter() - t0
        summary[path.stem] = result
        for key, value in result.items():
            print(f"   {key}: {value}")
    (args.out / "bench.json").write_text(json.dumps(summary, indent=2, default=str))
    print(f"wrote {args.out / 'bench.json'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

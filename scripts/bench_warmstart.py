"""Benchmark: the first run after an install against the second (issue 26's warm start).

What a user sees after ``make install``: its warm-up
(:mod:`coaster_exudyn.warmup`) compiles every numba kernel into the
package's ``__pycache__``; the first run after it must then cost at most
1.3 times the second (``first_over_second``, the goal). To measure that
without a new virtual environment, this bench makes a git worktree of this
checkout's HEAD (a copy of the package without any numba cache), runs the
warm-up there as ``make install`` does, and then the same short run twice
(``coaster-exudyn run scripts/scenarios/quick.toml --duration 0.3``), each a
fresh process; wall and CPU time of the process (``resource.getrusage`` of
the children). ``first_compiled`` says whether the first run printed the
compile notice (it must not: the warm-up compiled everything).

Uncommitted changes are not in the worktree: the bench measures HEAD.
``quick=True`` (the tests): no worktree and no warm-up (they take minutes),
one 0.25 s run of this checkout (the shortest window every rule judges) through the same timing and notice check.

Usage: ``python scripts/bench_warmstart.py OUT``.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _benchlib import timed_process  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RUN = ["run", "scripts/scenarios/quick.toml", "--duration", "0.3"]   # not --quiet: the compile notice


def main(out_dir, quick=False) -> dict:
    out = Path(out_dir) / "bench_warmstart"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    if quick:
        r = timed_process(ROOT, ["-m", "coaster_exudyn", *RUN[:2], "--duration", "0.25",
                          "--out", str(out / "quick")], out / "quick.log")
        return {"quick_status": r["status"], "quick_wall_s": r["wall_s"],
                "quick_compiled": "compiling" in (out / "quick.log").read_text().lower()}
    tree = out / "tree"
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), "HEAD"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        return {"skipped": f"git worktree failed: {proc.stderr.strip()}"}
    try:
        res = {"run": " ".join(RUN)}
        warm = timed_process(tree, ["-m", "coaster_exudyn.warmup"], out / "warmup.log")
        res.update(warmup_wall_s=warm["wall_s"], warmup_status=warm["status"])
        runs = []
        for i in range(2):
            d = out / f"run{i}"
            runs.append(timed_process(tree, ["-m", "coaster_exudyn", *RUN, "--out", str(d)],
                               out / f"run{i}.log"))
        first, second = runs
        res.update(first_wall_s=first["wall_s"], second_wall_s=second["wall_s"],
                   first_cpu_s=first["cpu_s"], second_cpu_s=second["cpu_s"],
                   statuses=[r["status"] for r in runs],
                   first_over_second=first["wall_s"] / second["wall_s"],
                   first_over_second_cpu=first["cpu_s"] / second["cpu_s"],
                   first_compiled="compiling" in (out / "run0.log").read_text().lower())
        if warm["status"] != 0 or any(r["status"] not in (0, 3) for r in runs):
            raise RuntimeError(f"warm-up or run failed: {res} (logs in {out})")
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                       capture_output=True)
    (out.parent / "bench_warmstart.json").write_text(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/bench")), indent=2))

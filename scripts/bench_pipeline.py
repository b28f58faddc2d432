"""Benchmark: the commands a user waits for, this commit against a base commit, interleaved.

What a user waits for is the whole command, not the solver: this bench runs
``coaster-exudyn run scripts/scenarios/demo.toml`` (``make demo``) and
``coaster-exudyn decay-map scripts/decay_map.toml --workers 2`` as fresh
processes, from this checkout and from a checkout of ``--base`` (default
:data:`BASE`, the last commit before the work on a case's set-up cost),
alternating A, B, B, A so that a drift of the machine's speed (it moves by
up to 1.8x within an hour) falls on both. Each run's wall time and CPU time
(the process and its children, ``resource.getrusage``) are recorded;
``*_head_over_base`` is the ratio of the means (the goals: at most 0.5 for
both commands). The demo is also run with ``--figures all``
(``demo_head_all_over_base``): this checkout's demo draws the summary set,
the base's drew all 36 figures and the animation. One untimed run per side first compiles numba's kernels
into that checkout's cache (what ``make install`` does for a user).

The numbers must stay: ``*_max_rel_diff`` is the largest relative
difference between the two sides' outputs (``summary.json``'s per-case
metrics; ``decay_map.csv``'s numeric columns), computed over the values
both sides have.

``quick=True`` (the tests) runs this checkout only, once, on a 0.25 s
window (the shortest record every assessment rule can judge: the onset
rate's 0.1 s fit): a smoke test of the plumbing, not a measurement.

Usage: ``python scripts/bench_pipeline.py OUT [--quick] [--base REV] [--rounds N]``.
"""
from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _benchlib import timed_process  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BASE = "f5c63c3"
"""The last commit before issue 26's work (a case's set-up cost); a later
round of work sets its own."""
SAME_INPUTS = ("tracks/demo.toml",)
"""Input files copied from this checkout into the base's: the demo layout
changed after :data:`BASE` (issue 25: pull-out transitions 10 -> 16 m, drop
straight 15.2 -> 12.1 m, block brake 80 -> 25 kN), and the numbers can only be
compared on the same track. The base reads this file format unchanged."""


def _run(tree: Path, args, out: Path, log: Path) -> dict:
    """One fresh ``python -m coaster_exudyn ARGS --out OUT`` from ``tree``: wall, CPU, exit status."""
    return timed_process(tree, ["-m", "coaster_exudyn", *args, "--out", str(out)], log)


def _numbers(obj, prefix=""):
    """Flatten the finite numbers of a JSON value into {dotted key: value}."""
    flat = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            flat.update(_numbers(v, f"{prefix}{k}."))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            flat.update(_numbers(v, f"{prefix}{i}."))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        if math.isfinite(obj):
            flat[prefix.rstrip(".")] = float(obj)
    return flat


_NOT_PHYSICS = ("wall", "time_s", "real_time_factor", "rtf", "timings", "newton")


def _metrics(out: Path) -> dict:
    """Per-case metrics of a scenario result, without the ones that are timings."""
    data = json.loads((out / "summary.json").read_text())
    flat = {}
    for case, c in data.get("cases", {}).items():
        for k, v in _numbers(c.get("metrics", {}), f"{case}.").items():
            if not any(word in k for word in _NOT_PHYSICS):
                flat[k] = v
    return flat


def _csv_numbers(path: Path) -> dict:
    flat = {}
    with open(path, newline="") as fh:
        for i, row in enumerate(csv.DictReader(fh)):
            for k, v in row.items():
                try:
                    x = float(v)
                except (TypeError, ValueError):
                    continue
                if math.isfinite(x) and not any(w in k for w in _NOT_PHYSICS):
                    flat[f"{i}.{k}"] = x
    return flat


def _max_rel_diff(a: dict, b: dict) -> tuple[float, int, str]:
    """Largest |a - b| / max(|a|, |b|) over the keys both have (0 where both are 0)."""
    worst, key = 0.0, ""
    common = set(a) & set(b)
    for k in common:
        scale = max(abs(a[k]), abs(b[k]))
        d = 0.0 if scale == 0.0 else abs(a[k] - b[k]) / scale
        if d > worst:
            worst, key = d, k
    return worst, len(common), key


def _base_tree(out: Path, base: str) -> Path | None:
    tree = out / "base_tree"
    if tree.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                       capture_output=True)
        shutil.rmtree(tree, ignore_errors=True)
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), base],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        return None
    for name in SAME_INPUTS:        # both sides ride the same layout (see SAME_INPUTS)
        shutil.copyfile(ROOT / name, tree / name)
    return tree


def _ab(name, args, trees, out, rounds, outputs, side_args=None):
    """Warm-up per checkout, then rounds of A B B A (A B C C B A for three
    sides); returns the timing dict of ``name``. ``side_args``: more
    arguments of one side (a side may be the same checkout run otherwise)."""
    res = {}
    side_args = side_args or {}
    warmed = set()
    for side, tree in trees.items():                   # compile numba into each side's cache
        if tree in warmed:
            continue
        warmed.add(tree)
        _run(tree, args, out / f"{name}_{side}_warm", out / f"{name}_{side}_warm.log")
    times = {side: [] for side in trees}
    order = []
    for r in range(rounds):
        order += list(trees) if r % 2 == 0 else list(trees)[::-1]
    for i, side in enumerate(order):
        d = out / f"{name}_{side}_{i}"
        shutil.rmtree(d, ignore_errors=True)
        times[side].append(_run(trees[side], [*args, *side_args.get(side, ())], d,
                                out / f"{name}_{side}_{i}.log"))
        outputs[side] = d
    for side, runs in times.items():
        res[f"{name}_{side}_wall_s"] = sum(r["wall_s"] for r in runs) / len(runs)
        res[f"{name}_{side}_cpu_s"] = sum(r["cpu_s"] for r in runs) / len(runs)
        res[f"{name}_{side}_status"] = [r["status"] for r in runs]
    if "base" in trees:
        for side in trees:
            if side == "base":
                continue
            tag = "head" if side == "head" else side
            res[f"{name}_{tag}_over_base"] = res[f"{name}_{side}_wall_s"] / res[f"{name}_base_wall_s"]
            res[f"{name}_{tag}_over_base_cpu"] = (res[f"{name}_{side}_cpu_s"]
                                                 / res[f"{name}_base_cpu_s"])
    return res


def main(out_dir, quick=False, base=BASE, rounds=2) -> dict:
    out = Path(out_dir) / "bench_pipeline"
    out.mkdir(parents=True, exist_ok=True)
    result = {"base": base, "base_inputs_from_head": list(SAME_INPUTS)}
    if quick:
        r = _run(ROOT, ["run", "scripts/scenarios/quick.toml", "--duration", "0.25", "--quiet"],
                 out / "quick", out / "quick.log")
        result.update(quick_wall_s=r["wall_s"], quick_status=r["status"],
                      quick_metrics=len(_metrics(out / "quick")))
        return result
    trees = {"head": ROOT}
    tree = _base_tree(out, base)
    if tree is None:
        result["base_skipped"] = f"git worktree of {base} could not be made"
    else:
        trees["base"] = tree
    try:
        outputs = {}
        # this checkout's demo draws its summary set; the base drew all 36
        # figures and the animation: "head_all" is this checkout with them all
        demo_trees = {"head": ROOT, "head_all": ROOT, **{k: v for k, v in trees.items()
                                                         if k != "head"}}
        result.update(_ab("demo", ["run", "scripts/scenarios/demo.toml", "--quiet"],
                          demo_trees, out, rounds, outputs,
                          side_args={"head_all": ["--figures", "all"]}))
        if "base" in outputs:
            d, n, key = _max_rel_diff(_metrics(outputs["head"]), _metrics(outputs["base"]))
            result.update(demo_max_rel_diff=d, demo_values_compared=n, demo_worst_key=key)
        outputs = {}
        result.update(_ab("decay_map", ["decay-map", "scripts/decay_map.toml", "--workers", "2",
                                        "--quiet"], trees, out, rounds, outputs))
        if "base" in outputs:
            a, b = (outputs[s] / "decay_map.csv" for s in ("head", "base"))
            if a.is_file() and b.is_file():
                d, n, key = _max_rel_diff(_csv_numbers(a), _csv_numbers(b))
                result.update(decay_map_max_rel_diff=d, decay_map_values_compared=n,
                              decay_map_worst_key=key)
    finally:
        if tree is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           capture_output=True)
    (out.parent / "bench_pipeline.json").write_text(json.dumps(result, indent=2, default=str))
    return result


if __name__ == "__main__":
    import argparse
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out", type=Path)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--base", default=BASE, help="the commit to compare with (default: %(default)s)")
    p.add_argument("--rounds", type=int, default=2, help="A B B A rounds of the demo")
    a = p.parse_args()
    print(json.dumps(main(a.out, quick=a.quick, base=a.base, rounds=a.rounds), indent=2, default=str))

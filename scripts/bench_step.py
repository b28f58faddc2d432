"""The step study as part of ``make bench``: errors per step with the error floor removed.

``main(out_dir, quick=False) -> dict`` runs ``scripts/step_study.py`` (tight Newton
tolerances for the steps, then the default step with the default ones, a
1 s window on the first drop) and returns per step the largest g-load and
wheel-force differences to the 2.5e-4 s reference, their Richardson
estimates and the observed order, and whether the default step meets the
accuracy goals of issue 13 (<= 0.002 g, <= 1 % of the largest wheel force).
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(out_dir="out/bench", quick=False) -> dict:
    spec = importlib.util.spec_from_file_location("step_study", HERE / "step_study.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    res = study.main(["--out", str(Path(out_dir) / "step_study"), "--quiet"] + (["--quick"] if quick else []))
    out = {"reference_step": res["reference_step"], "chosen_step": res["chosen_step"],
           "chosen_meets_goals": res["chosen_meets_goals"],
           "largest_step_meeting_goals": res["largest_step_meeting_goals"]}
    for r in res["rows"]:
        key = f"{r['step']:g}_{r['tolerance']}"
        out[f"max_dg_{key}"] = r["max_dg"]
        out[f"est_error_g_{key}"] = r["est_error_g"]
        out[f"max_dFN_rel_{key}"] = r["max_dFN_rel"]
        if "order_g" in r:
            out[f"order_g_{key}"] = r["order_g"]
    return out

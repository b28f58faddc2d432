"""The step study as part of ``make bench``: errors per step with the error floor removed.

``main(out_dir, quick=False) -> dict`` runs ``scripts/step_study.py`` (tight Newton
tolerances for the steps 2e-3 to 5e-4 s against the 2.5e-4 s reference, then the
candidate steps with the default ones) over two 3.2 s windows of the demo track,
default train, creep on: the first drop and its pull-out (``drop+7.4``, s = 150 m)
and the turnaround after its 30 m entry transition (``turnaround+30``). It returns,
for the first window under the plain keys and for the second prefixed with
``turnaround_``, per step: the largest g-load and wheel-force differences to the
reference, their Richardson estimates, the observed order, the largest relative
error of the vibration band RMS (real minus ideal) per band, and whether the
default step meets the accuracy goals of issue 13 (<= 0.002 g, <= 1 % of the
largest wheel force) and the band-RMS goal (``step_study.GOAL_BAND``).
``quick``: one 0.25 s window, steps 2e-3 and 1e-3 s (a smoke test).
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

HERE = Path(__file__).resolve().parent
WINDOWS = ("drop+7.4:3.2", "turnaround+30:3.2")


def _band_key(name: str) -> str:
    return name.replace(" ", "").lower()        # "0.5-5 Hz" -> "0.5-5hz"


def _flatten(res: dict, prefix: str) -> dict:
    out = {f"{prefix}reference_step": res["reference_step"], f"{prefix}chosen_step": res["chosen_step"],
           f"{prefix}chosen_meets_goals": res["chosen_meets_goals"],
           f"{prefix}chosen_meets_vibration_goal": res["chosen_meets_vibration_goal"],
           f"{prefix}largest_step_meeting_goals": res["largest_step_meeting_goals"],
           f"{prefix}largest_step_meeting_all": res["largest_step_meeting_all"],
           f"{prefix}first_failing_band": res["first_failing_band"]}
    for r in res["rows"]:
        key = f"{r['step']:g}_{r['tolerance']}"
        out[f"{prefix}max_dg_{key}"] = r["max_dg"]
        out[f"{prefix}est_error_g_{key}"] = r["est_error_g"]
        out[f"{prefix}max_dFN_rel_{key}"] = r["max_dFN_rel"]
        out[f"{prefix}max_dFt_rel_{key}"] = r["max_dFt_rel"]
        if "order_g" in r:
            out[f"{prefix}order_g_{key}"] = r["order_g"]
        for name, b in r["bands"].items():
            out[f"{prefix}band_rms_rel_{_band_key(name)}_{key}"] = b["rms_rel"]
            out[f"{prefix}band_peak_df_hz_{_band_key(name)}_{key}"] = b["peak_df"]
    return out


def main(out_dir="out/bench", quick=False) -> dict:
    spec = importlib.util.spec_from_file_location("step_study", HERE / "step_study.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    argv = ["--out", str(Path(out_dir) / "step_study"), "--quiet"]
    argv += ["--quick"] if quick else [a for w in WINDOWS for a in ("--window", w)]
    res = study.main(argv)
    out = {}
    for i, w in enumerate(res["windows"]):
        out.update(_flatten(w, "" if i == 0 else w["window"].split("+")[0] + "_"))
    return out

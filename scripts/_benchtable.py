"""Markdown tables of docs/performance.md from one ``make bench`` run.

Usage: ``python scripts/_benchtable.py [out/bench/bench.json]``; prints the
tables (end to end and solver only, lap sections, step study, goals of
issues 13 and 26) to stdout. Reads only the JSON that ``scripts/bench.py`` wrote.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def _f(x, nd=3):
    return "n/a" if x is None else f"{x:.{nd}f}"


def _g(x):
    return "n/a" if x is None else f"{x:.2g}"


def _goals_26(b: dict) -> list:
    """(label, measured, met) of issue 26's goals, from whichever benches ran."""
    def met(ok):
        return "n/a" if ok is None else ("yes" if ok else "no")
    rows = []
    r = b.get("bench_real", {})
    for n in (3, 6):
        if f"rtf_simulate_creep_{n}" in r:
            wall = r[f"rtf_simulate_creep_{n}"] / r[f"rtf_solver_creep_{n}"]
            cpu = r.get(f"ratio_simulate_over_solver_cpu_{n}")
            rows.append((f"`simulate()` end to end >= 0.85 of solver only ({n} cars, creep, 2 s; wall, CPU)",
                         f"{wall:.2f}, {_f(cpu, 2)}", met(wall >= 0.85)))
    st = b.get("bench_study", {})
    if st.get("case_overhead_after_first_s") is not None:
        rows.append(("0.3 s study case after the first: overhead <= 1.5 s beyond its `simulate()`",
                     f"{st['case_overhead_after_first_s']:.2f} s",
                     met(st["case_overhead_after_first_s"] <= 1.5)))
        sim = st["case_simulate_s"][0]
        first = st["first_case_overhead_s"] + sim
        rows.append(("first case of a fresh study <= 3 x (1.5 s + its `simulate()`)",
                     f"{first:.2f} s against {3 * (1.5 + sim):.2f} s", met(first <= 3 * (1.5 + sim))))
    p = b.get("bench_pipeline", {})
    for name, label in (("demo", "`make demo`"), ("decay_map", "`decay-map scripts/decay_map.toml --workers 2`")):
        if f"{name}_head_over_base" in p:
            ratio = p[f"{name}_head_over_base"]
            rows.append((f"{label}: wall <= 0.5 of {p.get('base', 'the base')} (CPU)",
                         f"{ratio:.2f} ({p[f'{name}_head_over_base_cpu']:.2f}); outputs' largest "
                         f"relative difference {_g(p.get(f'{name}_max_rel_diff'))} "
                         f"({p.get(f'{name}_worst_key', 'n/a')})", met(ratio <= 0.5)))
    if "demo_head_all_over_base" in p:
        ratio = p["demo_head_all_over_base"]
        rows.append((f"`make demo` with `--figures all` (the base's figure set) against "
                     f"{p.get('base', 'the base')} (CPU)",
                     f"{ratio:.2f} ({p['demo_head_all_over_base_cpu']:.2f})",
                     "(not a goal)"))
    w = b.get("bench_warmstart", {})
    if "first_over_second" in w:
        rows.append(("first run after install <= 1.3 x the second", f"{w['first_over_second']:.2f}",
                     met(w["first_over_second"] <= 1.3)))
    return rows


def tables(b: dict) -> str:
    r, lap, st = b["bench_real"], b["bench_lap"], b["bench_step"]
    out = ["| run | 3 cars | 6 cars |", "| --- | --- | --- |"]

    def row(label, key, cpu=None):
        cells = []
        for n in (3, 6):
            cell = _f(r[f"{key}_{n}"])
            if cpu:
                cell += f" (CPU {_f(r[f'{cpu}_{n}'])})"
            cells.append(cell)
        out.append(f"| {label} | {cells[0]} | {cells[1]} |")

    row("`simulate()` end to end, normal contact", "rtf_simulate_normal")
    row("`simulate()` end to end, creep + rolling resistance", "rtf_simulate_creep")
    row("solver only, normal contact", "rtf_solver_normal", "rtf_solver_normal_cpu")
    row("solver only, creep", "rtf_solver_creep", "rtf_solver_creep_cpu")
    row("floor: built-in spring-dampers, same topology", "rtf_floor", "rtf_floor_cpu")
    row("ours / floor (creep)", "ratio_ours_over_floor", "ratio_ours_over_floor_cpu")
    row("Newton iterations per step, creep", "newton_per_step_creep")
    row("Newton iterations per step, floor", "newton_per_step_floor")
    row("contact calls per step, creep", "contact_calls_per_step")
    row("share of solver wall time in contact calls", "contact_share_of_solver_wall")
    row("contact Jacobian call [ms]", "contact_jacobian_ms")
    row("solver wall time per Newton iteration [us]", "newton_iteration_us")
    row("solver only, creep, contact calls' time taken out", "rtf_solver_without_contact")
    out += ["", "| Exudyn solver timer, creep run (share of its time) | 3 cars | 6 cars |",
            "| --- | --- | --- |"]
    for name in r["solver_timers_creep_3"]:
        out.append(f"| {name} | {r['solver_timers_creep_3'][name]:.3f} "
                   f"| {r['solver_timers_creep_6'][name]:.3f} |")
    out += ["", "| section | speed [m/s] | RTF stepping | RTF end to end | contact calls per step |",
            "| --- | --- | --- | --- | --- |"]
    for name, m in lap["sections"].items():
        v0, v1 = m["speed_range"]
        out.append(f"| {name} | {v0:.1f}-{v1:.1f} | {m['rtf_stepping']:.2f} | {m['rtf_end_to_end']:.2f} "
                   f"| {m['contact_calls_per_step']:.1f} |")
    out += ["", "| step [s] | Newton tolerances | max g-load difference [g] | Richardson estimate [g] "
            "| observed order | max wheel-force difference / max wheel force |",
            "| --- | --- | --- | --- | --- | --- |"]
    keys = [k[len("max_dg_"):] for k in st if k.startswith("max_dg_")]
    for key in sorted(keys, key=lambda k: (k.split("_")[1] != "tight", -float(k.split("_")[0]))):
        step, tol = key.split("_")
        order = st.get(f"order_g_{key}")
        out.append(f"| {step} | {tol} | {st[f'max_dg_{key}']:.5f} | {st[f'est_error_g_{key}']:.5f} "
                   f"| {'' if order is None else f'{order:.2f}'} | {st[f'max_dFN_rel_{key}']:.1e} |")
    solver_6_3 = r["rtf_solver_creep_3"] / r["rtf_solver_creep_6"]
    goals = [
        ("end to end with creep >= 4 (3 cars)", r["rtf_simulate_creep_3"], r["rtf_simulate_creep_3"] >= 4),
        ("end to end with creep >= 2 (6 cars)", r["rtf_simulate_creep_6"], r["rtf_simulate_creep_6"] >= 2),
        ("cost 6 / 3 cars <= 2.1 (end to end; solver only)",
         f"{r['cost_6_over_3']:.2f}; {solver_6_3:.2f}", r["cost_6_over_3"] <= 2.1),
        ("lap sections: none below 2 (sample, stepping)", lap["min_rtf_stepping"], lap["min_rtf_stepping"] >= 2),
        ("ours / floor <= 1.2 (3 cars)", r["ratio_ours_over_floor_3"], r["ratio_ours_over_floor_3"] <= 1.2),
        ("ours / floor <= 1.2 (6 cars)", r["ratio_ours_over_floor_6"], r["ratio_ours_over_floor_6"] <= 1.2),
        ("default step <= 0.002 g and <= 1 % wheel force", st["chosen_step"], st["chosen_meets_goals"]),
    ]
    out += ["", "| goal of issue 13 | measured | met |", "| --- | --- | --- |"]
    for label, value, ok in goals:
        value = _f(value) if isinstance(value, float) else value
        out.append(f"| {label} | {value} | {'yes' if ok else 'no'} |")
    out += ["", "| goal of issue 26 | measured | met |", "| --- | --- | --- |"]
    for label, value, ok in _goals_26(b):
        out.append(f"| {label} | {value} | {ok} |")
    loads = [v.get("load_average_after") for v in b.values() if isinstance(v, dict)]
    loads = [x for x in loads if x is not None]
    if loads:
        out += ["", f"Load average after the benches: {min(loads):.1f}-{max(loads):.1f} on 2 cores; "
                f"`make bench` wall time {sum(v['wall_time_s'] for v in b.values()) / 60:.1f} min."]
    return "\n".join(out)


if __name__ == "__main__":
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/bench/bench.json")
    print(tables(json.loads(path.read_text())))

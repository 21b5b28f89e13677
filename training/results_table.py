"""Markdown results table of the shipped agents, read from training/models/<env id>/eval.json.

The shipped agent's value; where the eval.json is an aggregate over training seeds
(training/aggregate.py), its IQM and 95 % CI across the seeds next to it.

    python training/results_table.py            # prints the table (pasted into training/RESULTS.md)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

MODELS = Path(__file__).resolve().parent / "models"
# (metric key, column title, format) per env; the training targets next to them.
COLUMNS = {
    "SoftArmReach-v0": [
        ("success_rate", "success rate", "{:.0%}"),
        ("mean_final_error", "final error [m]", "{:.4f}"),
        ("optimal_mode.success_rate", "optimal mode: success rate", "{:.0%}"),
        ("mean_length_error_vs_optimal", "optimal mode: mean abs(l - l*) / l*", "{:.3f}"),
        ("optimal_mode.length_within_5_percent", "optimal mode: l within 5 % of l*", "{:.0%}"),
    ],
    "SoftArmCatapult-v0": [("mean_landing_distance", "landing distance / l", "{:.2f}")],
    "SoftArmSleeve-v0": [
        ("success_rate", "hold rate", "{:.0%}"),
        ("mean_final_error", "final abs(l/l0 - 1)", "{:.3f}"),
    ],
}
COLUMNS["SoftArmReach-v1"] = COLUMNS["SoftArmReach-v0"]
COLUMNS["SoftArmCatapult-v1"] = COLUMNS["SoftArmCatapult-v0"]
COLUMNS["SoftArmSleeve-v1"] = COLUMNS["SoftArmSleeve-v0"]
TARGETS = {
    "SoftArmReach-v0": "success >= 90 %; optimal mode: l within 5 % of l*",
    "SoftArmCatapult-v0": ">= elastica_scripted and > rigid_arm",
    "SoftArmSleeve-v0": "hold >= 90 %",
    "SoftArmReach-v1": "success >= 95 %; optimal mode: l within 5 % of l* in >= 95 %",
    "SoftArmCatapult-v1": "at every load: > elastica_scripted and >= 97 % of open_loop",
    "SoftArmSleeve-v1": "hold >= 95 %",
}


def _lookup(metrics, key):
    """``metrics[key]``; a dotted key reads a nested block ("optimal_mode.success_rate")."""
    for part in key.split("."):
        if not isinstance(metrics, dict) or part not in metrics:
            return None
        metrics = metrics[part]
    return metrics


def _across_seeds(ev, key, fmt):
    """ " (IQM x, 95 % CI [a, b], n seeds)" of ``key`` when ``ev`` holds the aggregate of
    training/aggregate.py, else ""."""
    agg = ev.get("aggregate", {}).get(key)
    if agg is None:
        return ""
    lo, hi = agg["ci95"]
    n = len(ev.get("seeds", []))
    return f" (IQM {fmt.format(agg['iqm'])}, 95 % CI [{fmt.format(lo)}, {fmt.format(hi)}], {n} seeds)"


def table(models=MODELS) -> str:
    lines = ["| env | policy | metric | value | episodes | target |", "|---|---|---|---|---|---|"]
    for env_id, cols in COLUMNS.items():
        path = Path(models) / env_id / "eval.json"
        if not path.is_file():
            lines.append(f"| {env_id} | (no shipped agent) | - | - | - | {TARGETS[env_id]} |")
            continue
        ev = json.loads(path.read_text())
        rows = [(f"{ev.get('algo', '?')} agent", ev)] + list(ev.get("baselines", {}).items())
        for name, m in rows:
            for key, title, fmt in cols:
                v = _lookup(m, key)
                if v is not None:
                    eps = m.get("episodes", ev["episodes"]) if name != "rigid_arm" else "analytic"
                    value = fmt.format(v)
                    if m is ev:
                        value += _across_seeds(ev, key, fmt)
                    lines.append(f"| {env_id} | {name} | {title} | {value} | {eps} | {TARGETS[env_id]} |")
    return "\n".join(lines)


def per_load_table(env_id="SoftArmCatapult-v1", models=MODELS) -> str:
    """Markdown table of an eval.json's ``per_load`` block: at each load ratio the shipped agent,
    its IQM [95 % CI] across seeds, each baseline, and the agent's fraction of the open-loop throw."""
    path = Path(models) / env_id / "eval.json"
    if not path.is_file():
        return ""
    ev = json.loads(path.read_text())
    agg, n = ev.get("aggregate", {}), len(ev.get("seeds", []))

    def across(key):
        a = agg.get(key)
        return f"{a['iqm']:.2f} [{a['ci95'][0]:.2f}, {a['ci95'][1]:.2f}]" if a else "-"

    lines = [
        f"| P/Pcr | agent (shipped) | agent IQM [95 % CI], {n} seeds | elastica_scripted | open_loop "
        "| agent / open_loop, IQM [CI] | rigid_arm |",
        "|---|---|---|---|---|---|---|",
    ]

    def dist(block, name):
        v = block.get("baselines", {}).get(name, {}).get("mean_landing_distance")
        return "-" if v is None else f"{v:.2f}"

    for r, m in (ev.get("per_load") or {}).items():
        lines.append(
            f"| {r} | {m['mean_landing_distance']:.2f} | {across(f'per_load.{r}.mean_landing_distance')} "
            f"| {dist(m, 'elastica_scripted')} | {dist(m, 'open_loop')} "
            f"| {across(f'per_load.{r}.fraction_of_open_loop')} | {dist(m, 'rigid_arm')} |"
        )
    return "\n".join(lines)


def main() -> int:
    print(table())
    per_load = per_load_table()
    if per_load:
        print("\nSoftArmCatapult-v1 at fixed loads (landing distance / l, 100 episodes each):\n")
        print(per_load)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Output of ``softarm bench``: the printed table, the JSON file and the accuracy–speed plot."""

from __future__ import annotations

import json
import math
import pathlib

__all__ = ["TARGETS", "check_targets", "format_table", "write_json", "plot_accuracy_speed"]

#: Targets of the benchmark: (result key, comparison, bound, description).
TARGETS = (
    ("env_overhead_ratio", "<=", 1.5, "env.step within 1.5x its raw physics"),
    ("elastica_fraction", "<=", 0.10, "elastica features <= 10 % of a step"),
    ("pyelastica_speedup", ">=", 300.0, "default model >= 300x faster than PyElastica at 1 % accuracy"),
    ("equal_accuracy_speedup.chain_over_flex", ">=", 10.0, "chain >= 10x faster than flex at 0.5 % of l"),
    ("async_scaling_2", ">=", 1.6, "async scaling on 2 cores >= 1.6x"),
)
#: Env steps/s of a -v1 id over its -v0 twin: 5x for the Catapult (clamp only), 2x with the sleeve.
ENV_SPEEDUP_TARGETS = {"SoftArmCatapult-v1": 5.0, "SoftArmReach-v1": 2.0, "SoftArmSleeve-v1": 2.0}


def check_targets(result):
    """{key: {"worst": value, "bound": b, "met": bool}} for the targets that were measured."""
    out = {}
    for key, op, bound, text in TARGETS:
        val = result
        for part in key.split("."):  # a dotted key names an entry of a dict figure
            val = val.get(part) if isinstance(val, dict) else None
        if isinstance(val, dict):
            if not val:
                continue
            worst = max(val.values()) if op == "<=" else min(val.values())
        elif isinstance(val, (int, float)):
            worst = float(val)
        else:
            continue
        met = worst <= bound if op == "<=" else worst >= bound
        out[key] = dict(worst=float(worst), bound=bound, met=bool(met), target=text)
    for env_id, ratio in result.get("env_speedup_over_flex", {}).items():
        bound = ENV_SPEEDUP_TARGETS.get(env_id)
        if bound is not None:
            out[f"env_speedup_over_flex[{env_id}]"] = dict(
                worst=float(ratio), bound=bound, met=bool(ratio >= bound), target=f"{env_id} >= {bound:g}x its -v0 twin"
            )
    return out


def _fmt(x, spec=".3g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def format_table(result):
    """Human-readable report of a ``run_bench`` result."""
    lines = []
    meta = result.get("meta", {})
    lines.append(f"softarm bench ({'quick' if meta.get('quick') else 'full'}) — {meta.get('machine', '')}")
    lines.append(
        f"load average {_fmt(meta.get('load_average_start'))} -> {_fmt(meta.get('load_average_end'))} "
        f"on {meta.get('cpus')} cores"
    )
    lines.append("")
    lines.append("Physics: raw mj_step rate and static tip error (alpha = pi/2, P/Pcr = 0.5 and 3, max)")
    lines.append(f"  {'backend':8s} {'N':>4s} {'steps/CPUs':>10s} {'x realtime':>11s} {'tip err / l':>12s}")
    for row in result.get("physics", []):
        if "error" in row:
            lines.append(f"  {row['backend']:8s} {row['n_elements']:4d} failed: {row['error']}")
            continue
        lines.append(
            f"  {row['backend']:8s} {row['n_elements']:4d} {row['steps_per_s']:10.0f} "
            f"{row['realtime_factor']:11.1f} {row['tip_error']:12.2e}"
        )
    lines.append(f"  default backend: {result.get('default_backend', '-')}")
    for key, ratio in result.get("equal_accuracy_speedup", {}).items():
        lines.append(f"  {key.replace('_', ' ')} at equal static accuracy (0.5 % of l): {ratio:.1f}x")
    for note in result.get("physics_notes", []):
        lines.append(f"  note: {note}")
    lines.append("")
    lines.append("Environments")
    lines.append(
        "  (steps/s: wall clock, gym.make env, resets included; "
        "ms: CPU time per env step, env.step vs its raw mj_step calls)"
    )
    lines.append(f"  {'id':20s} {'steps/s':>9s} {'env ms':>8s} {'raw ms':>8s} {'overhead':>9s} {'elastica':>9s}")
    for env_id, d in result.get("env_details", {}).items():
        lines.append(
            f"  {env_id:20s} {d['env_steps_per_s']:9.0f} {d['env_step_ms']:8.3f} {d['raw_step_ms']:8.3f} "
            f"{d['overhead_ratio']:9.3f} {100 * d['elastica_fraction']:8.2f}%"
        )
    for env_id, ratio in result.get("env_speedup_over_flex", {}).items():
        lines.append(
            f"  {env_id} over its -v0 twin: {ratio:.2f}x ({result['env_steps_per_s_flex'][env_id]:.0f} steps/s on -v0)"
        )
    for env_id, v in result.get("vector", {}).items():
        lines.append(f"  {env_id} vectorised: " + ", ".join(f"{k} {d['steps_per_s']:.0f}/s" for k, d in v.items()))
        if all("ipc_ms" in d for d in v.values()):
            lines.append(
                "    env.step in its process (ms wall/CPU) and the rest of a vector step (ms): "
                + ", ".join(
                    f"{k} {d['worker_step_ms']:.2f}/{d['worker_step_cpu_ms']:.2f} + {d['ipc_ms']:.2f}"
                    for k, d in v.items()
                )
            )
    if "async_scaling_2" in result:
        cfg = result.get("async_scaling_2_config", "async_2")
        lines.append(f"  async scaling, 2 workers over 1 plain env ({cfg}): {result['async_scaling_2']:.2f}x")
    if "batched_subprocess_scaling_2" in result:
        lines.append(
            "  the same with both blocks in worker processes (the main process waiting): "
            f"{result['batched_subprocess_scaling_2']:.2f}x"
        )
    if "gym_async_scaling_2" in result:
        lines.append(
            "  Gymnasium AsyncVectorEnv, 2 workers of 1 env each, over 1 plain env: "
            f"{result['gym_async_scaling_2']:.2f}x"
        )
    for key in [k for k in result if k.startswith("batched_scaling_")]:
        lines.append(
            f"  the project's vector env with 1 worker ({key[len('batched_scaling_') :]}) over 1 plain env: "
            f"{result[key]:.2f}x"
        )
    if "async_spin_scaling_2" in result:
        lines.append(
            f"  the same with workers that poll before blocking (async_spin): {result['async_spin_scaling_2']:.2f}x"
        )
    if "machine_parallelism_2" in result:
        lines.append(
            f"  machine parallelism at the time (2 busy processes over 1): {result['machine_parallelism_2']:.2f}x"
        )
    for env_id, x in result.get("physics_parallelism_2", {}).items():
        lines.append(f"  {env_id}: 2 processes of its raw physics over 1 (the ceiling of its scaling): {x:.2f}x")
    for note in result.get("env_notes", []):
        lines.append(f"  note: {note}")
    b = result.get("batch")
    if b:
        lines.append("")
        lines.append(f"Batch sweep ({b['batch']} load ratios x {b['nstep']} steps, N = {b['n_elements']}):")
        lines.append("  " + ", ".join(f"{k} {v:.0f} steps/s" for k, v in b["steps_per_s"].items()))
        lines.append(
            f"  rollout (2 threads) over Python loop {b['rollout_2_over_loop']:.2f}x, "
            f"2 threads over 1 {b['rollout_2_over_rollout_1']:.2f}x"
        )
        lines.append(
            f"  rollout completed {b['rollout_completed_steps']} of {b['nstep']} steps; "
            f"largest state difference to the loop {b['max_state_difference']:.1e}"
        )
    for note in result.get("batch_notes", []):
        lines.append(f"  note: {note}")
    pe = result.get("pyelastica", {})
    if pe:
        lines.append("")
        lines.append("PyElastica side by side (short PC preset, alpha = pi/2; CPU s per simulated s at <= 1 % of l)")
        lines.append(
            f"  {'case':10s} {'ours N':>6s} {'ours s/s':>9s} {'err':>8s} "
            f"{'PyE N':>6s} {'PyE dt':>9s} {'PyE s/s':>9s} {'err':>8s} {'speedup':>8s}"
        )
        for case, d in pe.items():
            o, q = d["ours_default"], d["pyelastica"]
            lines.append(
                f"  {case:10s} {o['n_elements']:6d} {o['cpu_per_sim_s']:9.3g} {o['tip_error']:8.1e} "
                f"{q['n_elements']:6d} {q['dt']:9.2e} {q['cpu_per_sim_s']:9.3g} {q['tip_error']:8.1e} "
                f"{result['pyelastica_speedup'][case]:7.1f}x"
            )
            m = d.get("ours_min_elements")
            if m:
                lines.append(
                    f"  {'':10s} ours at the fewest elements meeting 1 %: N = {m['n_elements']}, "
                    f"{m['cpu_per_sim_s']:.3g} s/s "
                    f"({q['cpu_per_sim_s'] / m['cpu_per_sim_s']:.0f}x)"
                )
    for note in result.get("pyelastica_notes", []):
        lines.append(f"  note: {note}")
    lines.append("")
    lines.append("Targets")
    for _, t in result.get("targets", {}).items():
        lines.append(f"  [{'met' if t['met'] else 'MISSED'}] {t['target']}: worst {t['worst']:.3g}")
    return "\n".join(lines)


def write_json(result, path):
    """Write ``result`` as JSON; non-finite numbers are an error, not silently written."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2, allow_nan=False, default=float))
    return path


def plot_accuracy_speed(result, path):
    """Tip error against simulated seconds per wall second, per backend, with PyElastica's points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    backends = sorted({r["backend"] for r in result.get("physics", []) if "error" not in r})
    for bk, marker in zip(backends, "os^"):
        rows = [r for r in result["physics"] if r["backend"] == bk and "error" not in r]
        rows.sort(key=lambda r: r["n_elements"])
        x = [r["realtime_factor"] for r in rows]
        y = [r["tip_error"] for r in rows]
        label = f"MuJoCo {rows[0].get('mujoco_version', '')} {bk} (dt {rows[0]['timestep'] * 1e3:g} ms)"
        ax.loglog(x, y, marker=marker, label=label)
        for r, xi, yi in zip(rows, x, y):
            ax.annotate(f"N={r['n_elements']}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
    pe = result.get("pyelastica", {})
    first = True
    for case, d in pe.items():
        for r in d.get("pyelastica_ladder", []):
            ax.loglog(
                1.0 / r["cpu_per_sim_s"],
                r["tip_error"],
                "kx",
                label="PyElastica (largest stable dt)" if first else None,
            )
            ax.annotate(
                f"N={r['n_elements']} {case}",
                (1.0 / r["cpu_per_sim_s"], r["tip_error"]),
                textcoords="offset points",
                xytext=(4, -9),
                fontsize=7,
            )
            first = False
    ax.axhline(0.01, color="grey", ls="--", lw=0.8)
    ax.text(ax.get_xlim()[0] if ax.get_xlim()[0] > 0 else 1e-2, 0.0105, "1 % of l", fontsize=7, color="grey")
    ax.set_xlabel("simulated seconds per CPU second (one core)")
    ax.set_ylabel("static tip error / l (max over P/Pcr = 0.5, 3; alpha = pi/2)")
    ax.set_title("Accuracy against speed of the clamped soft arm")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path

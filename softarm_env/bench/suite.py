"""``run_bench``: every part of ``softarm bench`` in one run, so that all ratios share the same machine state."""

from __future__ import annotations

import os
import pathlib
import platform
import time

from . import report
from .timing import cpu_count, load_average

__all__ = ["run_bench", "mj3_python", "equal_accuracy_speedups", "EQUAL_ACCURACY", "PARTS"]

#: Static tip error [l] at which the backends' speeds are compared (the accuracy bar of the models).
EQUAL_ACCURACY = 5e-3

REPO = pathlib.Path(__file__).resolve().parents[2]


def mj3_python():
    """Interpreter of the MuJoCo 3.x venv (for the ``cable`` backend): $SOFTARM_MJ3_PYTHON or .venv-mj3."""
    env = os.environ.get("SOFTARM_MJ3_PYTHON")
    return pathlib.Path(env) if env else REPO / ".venv-mj3" / "bin" / "python"


def equal_accuracy_speedups(curve, tip_error=EQUAL_ACCURACY):
    """{"chain_over_<other>": ratio of raw physics steps/s at the same static tip error} (bracketed only)."""
    from .physics import steps_at_accuracy

    chain = steps_at_accuracy(curve, "chain", tip_error)
    out = {}
    for other in sorted({r["backend"] for r in curve} - {"chain"}):
        rate = steps_at_accuracy(curve, other, tip_error)
        if chain and rate:
            out[f"chain_over_{other}"] = chain / rate
    return out


PARTS = ("physics", "batch", "pyelastica", "envs")


def run_bench(
    json_path: str | None = None, quick: bool = False, *, plot_path: str | None = None, parts=PARTS, progress=print
) -> dict:
    """Run the benchmark, print its table, write the JSON (if ``json_path``) and return the result.

    Binding keys: env_steps_per_s, env_overhead_ratio, elastica_fraction {v1 env id: float};
    env_steps_per_s_flex {v1 env id: float} (the same task on the -v0 physics, its -v0 id, in the
    same run); pyelastica_speedup {case: float}; async_scaling_2 float; physics [{backend,
    n_elements, steps_per_s, tip_error}] for every backend; default_backend str;
    equal_accuracy_speedup {"chain_over_flex": float} at a static tip error of 0.5 % of l.
    ``quick`` runs a reduced version of every part (a smoke test of the bench: its numbers are
    not measurements). ``plot_path`` also writes the accuracy–speed plot.
    """
    import mujoco

    from . import batch, envs, physics, pyelastica_compare

    say = progress or (lambda *_: None)
    t_start = time.perf_counter()
    result = dict(
        meta=dict(
            quick=bool(quick),
            machine=f"{platform.processor() or platform.machine()}, {platform.system()}",
            cpus=cpu_count(),
            python=platform.python_version(),
            mujoco=mujoco.__version__,
            load_average_start=load_average(),
            started=time.strftime("%Y-%m-%d %H:%M:%S"),
        )
    )

    if "physics" in parts:
        _physics_part(result, quick, say, physics)
    if "batch" in parts:
        _batch_part(result, quick, say, batch)
    if "pyelastica" in parts:
        say("pyelastica: side by side")
        pe, speedups, pe_notes = pyelastica_compare.compare(quick=quick, progress=say)
        result["pyelastica"] = pe
        result["pyelastica_speedup"] = speedups
        result["pyelastica_notes"] = pe_notes
    if "envs" in parts:
        say("environments")
        env_res = envs.measure_envs(quick=quick, progress=say)
        result.update(env_res)
        result["env_notes"] = list(env_res.get("env_notes", [])) + [
            f"shared machine: load average {load_average():.1f} on {cpu_count()} cores during the run; "
            "scaling figures are depressed by other processes"
        ]

    result["meta"]["load_average_end"] = load_average()
    result["meta"]["wall_s"] = time.perf_counter() - t_start
    result["targets"] = report.check_targets(result)
    print(report.format_table(result))
    if json_path:
        report.write_json(result, json_path)
    if plot_path:
        report.plot_accuracy_speed(result, plot_path)
    return result


def _physics_part(result, quick, say, physics):
    import mujoco

    from ..models import resolve_backend

    say("physics: accuracy–speed curve")
    elements = physics.QUICK_ELEMENTS if quick else physics.FULL_ELEMENTS
    curve = physics.all_backends_curve(elements, quick=quick, progress=lambda r: say(f"  {r}") if not quick else None)
    notes = []
    other = mj3_python()
    if mujoco.__version__.startswith("3"):
        notes.append("running under MuJoCo 3: the cable curve is the local one, flex needs MuJoCo >= 4")
    elif other.exists():
        say(f"physics: cable backend in {other}")
        cable, note = physics.other_venv_curve(other, quick=quick)
        curve += [row for row in cable if row["backend"] == "cable"]
        if note:
            notes.append(note)
    else:
        notes.append(f"no MuJoCo 3 venv at {other} (set SOFTARM_MJ3_PYTHON): cable backend skipped")
    result["physics"] = curve
    result["physics_notes"] = notes
    result["default_backend"] = resolve_backend("auto")
    result["equal_accuracy_speedup"] = equal_accuracy_speedups(curve)


def _batch_part(result, quick, say, batch):
    say("batch: mujoco.rollout sweep")
    nstep = 100 if quick else 1000
    sweep = batch.rollout_sweep(nstep=nstep, n_elements=10 if quick else None)
    batch_notes = []
    if sweep["rollout_completed_steps"] < nstep:
        batch_notes.append(
            f"mujoco.rollout stopped after {sweep['rollout_completed_steps']} of {nstep} steps "
            f"at N = {sweep['n_elements']} "
            "(a MuJoCo warning every step: the flex effective-metric solve does not converge); timed again at N = 20"
        )
        result["batch_default_elements"] = sweep
        sweep = batch.rollout_sweep(nstep=nstep, n_elements=20)
    result["batch"] = sweep
    result["batch_notes"] = batch_notes

r"""Accuracy–speed curve of the rod backends: raw physics steps/s against element count, with the
static tip error against the elastica at each count.

For each element count N the clamped arm of Part I (slide locked, clamp position servo, the
analysis' assumptions: rod weight off, light rod) is

* settled by ``softarm_env.experiments.static_equilibrium`` at the clamp angle ``alpha`` for each
  load ratio; the tip error is |tip_sim - tip_elastica| / l, the elastica tip from
  ``softarm_env.elastica.stable_equilibrium(load_ratio, alpha).tip``; the curve's ``tip_error``
  is the largest over the load ratios;
* timed with bare ``mujoco.mj_step(model, data, nstep)`` calls (no Python in the loop) from the
  straight rod at ``alpha`` falling under its load, i.e. in the dynamic regime an environment
  sees: ``steps_per_s`` = physics steps per second of CPU time of one core (thread CPU time, so
  that other processes on a shared machine do not enter), best of 3.

Every backend the installed MuJoCo supports is measured (``chain`` and ``flex`` on MuJoCo 4,
``chain`` and ``cable`` on 3.x). The ``cable`` curve is measured by running this module in the
MuJoCo 3 venv (``.venv-mj3``) as a subprocess: ``python -m softarm_env.bench.physics --out FILE
[--quick]`` writes its curves as JSON. :func:`steps_at_accuracy` reads a curve at a given tip
error (log-log interpolation between the element counts that bracket it), for the speed ratios
at equal accuracy.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

__all__ = [
    "FULL_ELEMENTS",
    "QUICK_ELEMENTS",
    "LOAD_RATIOS",
    "accuracy_speed_curve",
    "all_backends_curve",
    "raw_steps_per_s",
    "steps_at_accuracy",
    "other_venv_curve",
]

FULL_ELEMENTS = (5, 10, 20, 40, 80)
QUICK_ELEMENTS = (5, 10)
#: The PyElastica comparison cases (short polycarbonate preset, alpha = pi/2), reused here.
LOAD_RATIOS = (0.5, 3.0)
ALPHA = 0.5 * math.pi
REPO = pathlib.Path(__file__).resolve().parents[2]


def raw_steps_per_s(arm, nstep=400, warmup=100, repeat=3):
    """Physics steps per CPU second of bare ``mj_step`` calls on ``arm`` (an ArmModel), best of ``repeat``.

    Each repeat starts from the same state (saved after ``warmup`` steps), so all repeats time the
    same trajectory. CPU time of the thread (``time.thread_time``): on a shared machine wall time
    is inflated at random by descheduling; CPU time is the cost on one core.
    """
    import mujoco

    m, d = arm.model, arm.data
    mujoco.mj_step(m, d, nstep=warmup)
    state = arm.save_state()

    def restore_and_run():
        arm.restore_state(state)
        t0 = time.thread_time()
        mujoco.mj_step(m, d, nstep=nstep)
        return time.thread_time() - t0

    best = min(restore_and_run() for _ in range(max(1, repeat)))
    return nstep / best


def accuracy_speed_curve(
    elements=FULL_ELEMENTS, load_ratios=LOAD_RATIOS, alpha=ALPHA, backend="auto", quick=False, progress=None
):
    """List of {backend, n_elements, steps_per_s, tip_error, ...} for the installed MuJoCo.

    tip_error : max over ``load_ratios`` of |tip - tip_elastica| / l at clamp angle ``alpha``.
    tip_errors : {str(load_ratio): error}. timestep [s]; realtime_factor = steps_per_s * timestep
    (simulated seconds per wall second). A count that fails (divergence, unsupported backend)
    gets an ``error`` entry instead of numbers, so one bad count does not hide the others.
    """
    import mujoco

    from ..elastica import stable_equilibrium
    from ..experiments import make_clamp_arm, static_equilibrium
    from ..models import resolve_backend

    backend = resolve_backend(backend)
    refs = {r: np.asarray(stable_equilibrium(r, alpha).tip, float) for r in load_ratios}
    # Quick mode shortens the settling; the errors are then only indicative.
    periods = dict(rotate_periods=2.0, settle_periods=2.0) if quick else {}
    curve = []
    for n in elements:
        row = dict(backend=backend, n_elements=int(n), mujoco_version=mujoco.__version__)
        try:
            errs = {}
            for r in load_ratios:
                res = static_equilibrium(r, alpha, backend=backend, n_elements=int(n), **periods)
                errs[str(r)] = float(np.linalg.norm(np.asarray(res.tip) - refs[r]))
            steps, secs = 0.0, 0.0
            for r in load_ratios:
                arm = make_clamp_arm(r, backend=backend, n_elements=int(n))
                arm.reset(alpha=alpha)
                sps = raw_steps_per_s(arm, nstep=100 if quick else 400, warmup=50 if quick else 100)
                steps += 1.0
                secs += 1.0 / sps
                timestep = arm.timestep
            row.update(
                steps_per_s=steps / secs,
                tip_error=max(errs.values()),
                tip_errors=errs,
                timestep=timestep,
                realtime_factor=steps / secs * timestep,
                nv=int(arm.model.nv),
            )
        except Exception as err:  # reported in the table, not raised: the other counts still count
            row.update(error=f"{type(err).__name__}: {err}")
        curve.append(row)
        if progress is not None:
            progress(row)
    return curve


def all_backends_curve(elements=FULL_ELEMENTS, quick=False, progress=None):
    """``accuracy_speed_curve`` of every backend the installed MuJoCo supports, in one list."""
    from ..models import available_backends

    return [
        row
        for b in available_backends()
        for row in accuracy_speed_curve(elements, backend=b, quick=quick, progress=progress)
    ]


def steps_at_accuracy(curve, backend, tip_error):
    """Physics steps/s of ``backend`` at the static tip error ``tip_error`` [l], or None if not bracketed.

    Log-log interpolation between the two element counts of the curve whose errors bracket
    ``tip_error`` (the error falls as a power of N, the cost grows as one); the coarsest count
    that already meets it where the curve does not reach above it.
    """
    rows = sorted((r for r in curve if r["backend"] == backend and "error" not in r), key=lambda r: r["n_elements"])
    for coarse, fine in zip(rows, rows[1:]):
        e0, e1 = coarse["tip_error"], fine["tip_error"]
        if e0 > tip_error >= e1 > 0:
            f = math.log(tip_error / e0) / math.log(e1 / e0)
            return math.exp(math.log(coarse["steps_per_s"]) + f * math.log(fine["steps_per_s"] / coarse["steps_per_s"]))
    if rows and rows[0]["tip_error"] <= tip_error:
        return rows[0]["steps_per_s"]
    return None


def other_venv_curve(python, quick=False, timeout=900):
    """Run this module under another interpreter (e.g. the MuJoCo 3 venv for ``cable``).

    Returns (curve, note): the list of rows, or [] and a note saying why not.
    """
    python = pathlib.Path(python)
    if not python.exists():
        return [], f"{python} not found: backend skipped"
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "curve.json"
        cmd = [str(python), "-m", "softarm_env.bench.physics", "--out", str(out)] + (["--quick"] if quick else [])
        env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        try:
            proc = subprocess.run(cmd, cwd=str(REPO), env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return [], f"{python}: timed out after {timeout} s"
        if proc.returncode != 0 or not out.exists():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
            return [], f"{python} failed (rc {proc.returncode}): {tail[0]}"
        data = json.loads(out.read_text())
    return data["curve"], data.get("note", "")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="JSON file to write the curve to")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    elements = QUICK_ELEMENTS if args.quick else FULL_ELEMENTS
    curve = all_backends_curve(elements, quick=args.quick)
    pathlib.Path(args.out).write_text(json.dumps(dict(curve=curve, python=sys.executable)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

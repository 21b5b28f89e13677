r"""Batch experiments without Python in the loop: ``mujoco.rollout`` over a sweep of models.

The experiment: a load-ratio sweep of the clamped arm of Part I (the statics behind thesis
fig. 4.7): B arms at B load ratios (different tip masses, so B models of the same size
signature), released straight at alpha = pi/2 with the clamp servo holding alpha, stepped for
``nstep`` physics steps. Three ways, timed in the same run on the same initial states:

* ``loop``: ``ArmModel.step`` on each arm in turn (what a script does);
* ``rollout_1``: ``mujoco.rollout.rollout(models, [data], state0, control, nstep)``, one thread;
* ``rollout_2``: the same with two MjData, i.e. two threads (the GIL is released).

The rollout is checked against the loop (``max_state_difference``, final states): MuJoCo is
deterministic, so they are identical. ``mujoco.rollout`` stops a trajectory at the first MuJoCo
warning; ``rollout_completed_steps`` reports how far it got (with the flex model at N >= 30 the
effective-metric solve warns at every step, at the time of writing, so the rollout stops after
one step and its timing is then meaningless).
Throughput is reported in physics steps per second summed over the batch.

Not covered by rollout: the free-sleeve experiments (the p_tr sweep of Part II). Their
``ArmModel.step`` updates the channel stiffness and the configurational force in Python before
every ``mj_step`` (``ArmModel._update_channel``), and an open-loop rollout cannot do that; such
sweeps parallelise over processes (see the async vector-env scaling) or over threads with
``mujoco.batch`` once that update is vectorised over the batch.
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = ["sweep_models", "rollout_sweep"]

ALPHA = 0.5 * math.pi


def sweep_models(load_ratios, n_elements=None):
    """ArmModels of Part I at each load ratio, reset straight at alpha = pi/2."""
    from ..experiments import make_clamp_arm

    arms = []
    for r in load_ratios:
        kw = {} if n_elements is None else dict(n_elements=int(n_elements))
        arm = make_clamp_arm(float(r), **kw)
        arm.reset(alpha=ALPHA)
        arms.append(arm)
    return arms


def rollout_sweep(load_ratios=(0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0), nstep=1000, n_elements=None):
    """Time the sweep three ways; returns a dict of steps/s, speedups and the agreement check."""
    import mujoco
    from mujoco import rollout

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    arms = sweep_models(load_ratios, n_elements)
    models = [a.model for a in arms]
    nstate = mujoco.mj_stateSize(models[0], spec)
    state0 = np.empty((len(arms), nstate))
    for i, a in enumerate(arms):
        mujoco.mj_getState(a.model, a.data, state0[i], spec)
    ctrl = np.array([[a.data.ctrl.copy()] for a in arms])  # (B, 1, nu): the servo holds alpha
    # The solver's warm start is not part of the physics state; hand it over so that the
    # rollout starts exactly where ArmModel.step does.
    warm = np.array([a.data.qacc_warmstart.copy() for a in arms])
    batch = len(arms)

    # loop: the script way
    t0 = time.perf_counter()
    for a in arms:
        a.step(nstep)
    t_loop = time.perf_counter() - t0

    def run_rollout(nthread):
        datas = [mujoco.MjData(models[0]) for _ in range(nthread)]
        with rollout.Rollout(nthread=nthread if nthread > 1 else 0) as ro:
            t0 = time.perf_counter()
            states, _ = ro.rollout(models, datas, state0, ctrl, nstep=nstep, initial_warmstart=warm)
            dt = time.perf_counter() - t0
        return dt, states[:, -1, :].copy()

    t_r1, s1 = run_rollout(1)
    t_r2, s2 = run_rollout(2)
    s_loop = np.empty_like(state0)
    for i, a in enumerate(arms):
        mujoco.mj_getState(a.model, a.data, s_loop[i], spec)
    # mujoco.rollout stops a trajectory at the first MuJoCo warning and repeats its last state:
    # the simulated time of the final state tells how many steps it really made.
    dt = models[0].opt.timestep
    completed = int(round(float(np.min(s2[:, 0])) / dt))
    total = batch * nstep
    return dict(
        batch=batch,
        nstep=int(nstep),
        n_elements=int(arms[0].n_elements),
        steps_per_s=dict(loop=total / t_loop, rollout_1=total / t_r1, rollout_2=total / t_r2),
        rollout_2_over_loop=t_loop / t_r2,
        rollout_2_over_rollout_1=t_r1 / t_r2,
        rollout_completed_steps=completed,
        max_state_difference=float(np.abs(s2 - s_loop).max()),
        rollout_1_vs_2_identical=bool(np.array_equal(s1, s2)),
    )

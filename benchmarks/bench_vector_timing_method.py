"""Session 3's timing of the batched vector env beside the current one, in the same run.

    PYTHONPATH=. python benchmarks/bench_vector_timing_method.py

Session 3 timed "batched_2x8" over 12 vector steps a round after 5 warm-up steps; the bench now
times every configuration over the same n_steps / rounds vector steps after WARM_UP_STEPS. This
prints, per env id, one plain env ("sync_1") and batched_2x8 timed both ways, plus
batched_main_2x8 (step_in_main=True), so that a change of method and a change of machine can be
told apart (benchmarks/PERFORMANCE.md, "Session 4"). Run it on an idle machine.
"""

import softarm_env.bench.envs as bench

if __name__ == "__main__":
    warm_up = bench.WARM_UP_STEPS
    for env_id in bench.env_ids():
        bench.WARM_UP_STEPS = 5
        old = bench.vector_scaling(env_id, n_steps=36, rounds=3, configs=(("batched", 2, 8),))["batched_2x8"]["steps_per_s"]
        bench.WARM_UP_STEPS = warm_up
        r = bench.vector_scaling(env_id, n_steps=300, rounds=3, configs=(("sync", 1), ("batched", 2, 8), ("batched_main", 2, 8)))
        s1 = r["sync_1"]["steps_per_s"]
        new, main = r["batched_2x8"]["steps_per_s"], r["batched_main_2x8"]["steps_per_s"]
        print(
            f"{env_id}: sync_1 {s1:.0f}/s; batched_2x8 timed as in session 3 {old:.0f}/s (x{old / s1:.2f}), "
            f"as now {new:.0f}/s (x{new / s1:.2f}); batched_main_2x8 {main:.0f}/s (x{main / s1:.2f})",
            flush=True,
        )

"""Training callbacks: a tqdm progress bar (SB3's own needs ``rich``, which the project does not
install), the run's wall clock and its budget, evaluations logged against wall time, the learner's
own rate, and a success-tolerance curriculum."""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback, EvalCallback


class TqdmCallback(BaseCallback):
    """Progress bar over the env steps of ``model.learn``, updated at every rollout step."""

    def __init__(self, total: int, desc: str = "train"):
        super().__init__()
        self.total = int(total)
        self.desc = desc
        self._bar = None

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=self.total, desc=self.desc, unit="step", mininterval=2.0, dynamic_ncols=True)

    def _on_step(self) -> bool:
        # update() honours tqdm's mininterval, so this costs ~nothing per step.
        self._bar.update(min(self.num_timesteps, self.total) - self._bar.n)
        return True

    def _on_training_end(self) -> None:
        self._bar.n = min(self.num_timesteps, self.total)
        self._bar.close()


class WallClockLimit(BaseCallback):
    """Stop ``model.learn`` once the run's wall time (``clock``, a :class:`RunClock`; default: from
    now) passes ``minutes`` (the run then ends normally)."""

    def __init__(self, minutes: float, clock=None):
        super().__init__()
        self.seconds = 60.0 * float(minutes)
        self.clock = clock if clock is not None else RunClock()
        self.stopped_at = None

    def _on_step(self) -> bool:
        if self.clock.elapsed() > self.seconds:
            self.stopped_at = int(self.num_timesteps)
            return False
        return True


class SaveVecNormalizeOnBest(BaseCallback):
    """EvalCallback's ``callback_on_new_best``: store the VecNormalize statistics next to best_model.zip.

    The statistics keep moving during training, so the best checkpoint needs its own copy
    (``best_vecnormalize.pkl``) to be evaluated with the normalisation it was trained against.
    """

    def __init__(self, path):
        super().__init__()
        self.path = str(path)

    def _on_step(self) -> bool:
        vec = self.model.get_vec_normalize_env()
        if vec is not None:
            vec.save(self.path)
        return True


class SuccessToleranceCurriculum(BaseCallback):
    """Shrink the training envs' success distance geometrically from ``start`` to ``end`` [m] over ``steps`` env steps.

    For Reach (``set_success_tolerance``): a wide success band early lets a noisy training policy
    meet the success condition and see its bonus; the band then closes to the task's. The
    evaluation env is not touched: the EvalCallback and evaluate.py score the task itself.
    The tolerance is updated every ``every`` env steps and logged as ``curriculum/success_tolerance``.
    """

    def __init__(self, start: float, end: float, steps: int, every: int = 1000):
        super().__init__()
        start, end, steps, every = float(start), float(end), int(steps), int(every)
        if not (start > 0 and end > 0):
            raise ValueError(f"success_tolerance_curriculum start and end must be > 0 [m], got {start!r}, {end!r}")
        if steps < 1 or every < 1:
            raise ValueError(f"success_tolerance_curriculum steps and every must be >= 1, got {steps!r}, {every!r}")
        self.start, self.end, self.steps, self.every = start, end, steps, every
        self._last = None

    def tolerance(self, timesteps: int) -> float:
        """start (end / start)^(t / steps), held at ``end`` after ``steps``."""
        return self.start * (self.end / self.start) ** min(timesteps / self.steps, 1.0)

    def _set(self):
        tol = self.tolerance(self.num_timesteps)
        if tol != self._last:
            self.training_env.env_method("set_success_tolerance", tol)
            self._last = tol
        self.logger.record("curriculum/success_tolerance", tol)

    def _on_training_start(self) -> None:
        self._set()

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every < self.training_env.num_envs:
            self._set()
        return True


class RunClock:
    """Wall time of a run in seconds, from ``start()``, plus ``offset_s`` (the earlier processes of a resumed run)."""

    def __init__(self, offset_s: float = 0.0):
        import time

        self.offset_s = float(offset_s)
        self._t0 = time.monotonic()

    def start(self) -> None:
        import time

        self._t0 = time.monotonic()

    def elapsed(self) -> float:
        import time

        return self.offset_s + time.monotonic() - self._t0


class TimedEvalCallback(EvalCallback):
    """SB3's EvalCallback that also logs the run's wall time of each evaluation (``wall_time_s`` in
    evaluations.npz), for learning curves against wall-clock time."""

    def __init__(self, *args, clock: RunClock, **kwargs):
        super().__init__(*args, **kwargs)
        self.clock = clock
        self.wall_times = []

    def _on_step(self) -> bool:
        import numpy as np

        n = len(self.evaluations_timesteps)
        go_on = super()._on_step()
        if len(self.evaluations_timesteps) > n:
            self.wall_times.append(self.clock.elapsed())
            if self.log_path is not None:
                extra = {"successes": self.evaluations_successes} if self.evaluations_successes else {}
                np.savez(
                    self.log_path,
                    timesteps=self.evaluations_timesteps,
                    results=self.evaluations_results,
                    ep_lengths=self.evaluations_length,
                    wall_time_s=self.wall_times,
                    **extra,
                )
        return go_on


class LearnerRate(BaseCallback):
    """The learner's own rate: env steps per second of wall time once learning has started
    (``learning_starts`` env steps of random actions excluded), updates and evaluations included."""

    def __init__(self, learning_starts: int = 0):
        super().__init__()
        self.learning_starts = int(learning_starts)
        self._start = None
        self.steps_per_second = None

    def _on_step(self) -> bool:
        import time

        if self._start is None and self.num_timesteps >= self.learning_starts:
            self._start = (self.num_timesteps, time.monotonic())
        return True

    def _on_training_end(self) -> None:
        import time

        if self._start is not None:
            steps, t = self._start
            dt = time.monotonic() - t
            self.steps_per_second = (self.num_timesteps - steps) / dt if dt > 0 else None

"""Training callbacks: a tqdm progress bar (SB3's own needs ``rich``, which the project does not
install) and a wall-clock budget."""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback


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
    """Stop ``model.learn`` once ``minutes`` of wall time have passed (the run then ends normally)."""

    def __init__(self, minutes: float):
        super().__init__()
        self.seconds = 60.0 * float(minutes)
        self.stopped_at = None

    def _on_training_start(self) -> None:
        import time

        self._t0 = time.monotonic()

    def _on_step(self) -> bool:
        import time

        if time.monotonic() - self._t0 > self.seconds:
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

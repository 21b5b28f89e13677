"""The mp4 writer (softarm_env.video): readable files with the expected frame count, offscreen rollouts."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imageio_ffmpeg")

import softarm_env  # noqa: F401  (headless GL backend)
from softarm_env.video import count_frames, record_episode, write_mp4


def test_write_mp4_round_trip_frame_count_and_content(tmp_path):
    frames = []
    for k in range(17):
        f = np.zeros((64, 96, 3), dtype=np.uint8)
        f[:, : 4 * k + 4] = (200, 40, 40)  # a red bar growing by 4 px a frame
        frames.append(f)
    path = write_mp4(frames, tmp_path / "bars.mp4", fps=10)
    assert count_frames(path) == 17
    import imageio.v2 as imageio

    reader = imageio.get_reader(str(path), format="FFMPEG")
    last = reader.get_data(16)
    reader.close()
    assert last.shape == (64, 96, 3)
    # Lossy codec: the bar's colour and extent survive within a few grey levels / pixels.
    assert abs(int(last[32, 30, 0]) - 200) < 25 and last[32, 90, 0] < 40
    assert abs(int(np.argmax(last[32, :, 0] < 100)) - 68) <= 2


def test_write_mp4_rejects_bad_input(tmp_path):
    with pytest.raises(ValueError, match="fps"):
        write_mp4([np.zeros((16, 16, 3), np.uint8)], tmp_path / "a.mp4", fps=0)
    with pytest.raises(ValueError, match="at least one frame"):
        write_mp4([], tmp_path / "b.mp4")
    with pytest.raises(ValueError, match="uint8"):
        write_mp4([np.zeros((16, 16, 3), np.float32)], tmp_path / "c.mp4")
    with pytest.raises(ValueError, match="frame 1"):
        write_mp4([np.zeros((16, 16, 3), np.uint8), np.zeros((32, 16, 3), np.uint8)], tmp_path / "d.mp4")


def test_record_episode_of_an_env_writes_one_frame_per_step_plus_reset(tmp_path):
    import gymnasium as gym

    from softarm_env.demo import frame_for_video
    from softarm_env.envs import register_envs

    register_envs()
    env = gym.make("SoftArmCatapult-v0", render_mode="rgb_array", width=96, height=80)
    env.reset(seed=0)
    frame_for_video(env)
    hold = lambda obs: np.array([1.0, -1.0], dtype=np.float32)  # noqa: E731  (turn, never release)
    n, info, _ = record_episode(env, hold, tmp_path / "cat.mp4", seed=0, max_steps=6)
    env.close()
    assert n == 7
    assert count_frames(tmp_path / "cat.mp4") == 7
    assert info["clamp_angle"] > 0.1  # the clamp really turned during the recorded steps

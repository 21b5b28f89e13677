"""softarm_env.video: readable mp4 files with the expected frame count, and frames that show what they claim."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import softarm_env  # noqa: F401  (headless GL backend)
from softarm_env.video import count_frames, record_episode, write_mp4

# the mp4 writer's ffmpeg binary comes with the train extra; the rendering itself needs only MuJoCo
needs_ffmpeg = pytest.mark.skipif(
    importlib.util.find_spec("imageio_ffmpeg") is None, reason="imageio-ffmpeg not installed"
)


@needs_ffmpeg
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


@needs_ffmpeg
def test_write_mp4_rejects_bad_input(tmp_path):
    with pytest.raises(ValueError, match="fps"):
        write_mp4([np.zeros((16, 16, 3), np.uint8)], tmp_path / "a.mp4", fps=0)
    with pytest.raises(ValueError, match="at least one frame"):
        write_mp4([], tmp_path / "b.mp4")
    with pytest.raises(ValueError, match="uint8"):
        write_mp4([np.zeros((16, 16, 3), np.float32)], tmp_path / "c.mp4")
    with pytest.raises(ValueError, match="frame 1"):
        write_mp4([np.zeros((16, 16, 3), np.uint8), np.zeros((32, 16, 3), np.uint8)], tmp_path / "d.mp4")


def _hold(n_actions):
    """Turn the clamp at full speed, never release or feed."""
    action = np.zeros(n_actions, dtype=np.float32)
    action[0] = 1.0
    if n_actions > 1:
        action[1] = -1.0
    return lambda obs: action


def _env(env_id):
    import gymnasium as gym

    from softarm_env.envs import register_envs

    register_envs()
    return gym.make(env_id)


@needs_ffmpeg
def test_record_episode_writes_one_frame_per_step_plus_reset(tmp_path):
    env = _env("SoftArmCatapult-v0")
    n, info, _ = record_episode(env, _hold(2), tmp_path / "cat.mp4", seed=0, max_steps=6, width=96, height=80)
    env.close()
    assert n == 7
    assert count_frames(tmp_path / "cat.mp4") == 7
    assert info["clamp_angle"] > 0.1  # the clamp really turned during the recorded steps


# Colour classes of the rendered pixels (lit colours differ from COLORS, the hues do not).
def _rod(img):
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (b - r > 70) & (b - g > 30)  # blue, lit or in the shade of its own curvature


def _trace(img):
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (r > 200) & (g > 120) & (g < 235) & (g - b > 60)  # orange: not the red tip, not the tan ground


def test_frames_show_the_rod_at_its_width_the_trace_ground_and_overlay():
    from softarm_env.video import ArmVideo

    env = _env("SoftArmCatapult-v0")
    u = env.unwrapped
    obs, info = env.reset(seed=0)
    ell = u.arm_length
    box = (-1.5 * ell, 1.5 * ell, u.ground_y - 0.2 * ell, 1.2 * ell)
    tips = []
    H, W = 288, 384  # the strip's 25 mm are 7 px, the thinnest rod drawn 3 px
    with ArmVideo(env, box, width=W, height=H, trace_s=1.0) as video:
        first = video.frame(info)
        hold = _hold(2)
        for _ in range(50):
            obs, _, _, _, info = env.step(hold(obs))
            tips.append(u.arm.tip_position())
            last = video.frame(info)
    env.close()
    assert first.shape == last.shape == (H, W, 3) and last.dtype == np.uint8

    def px(p):  # (row, column) of a point of the plane
        c, r = video.to_pixel(p)
        return int(round(r)), int(round(c))

    # the rod: its pixels at its vertices, and as wide across as the strip (25 mm) at mid-length
    rod = _rod(last)
    pts = u.arm.rod_shape()
    for p in pts[np.hypot(*(pts - tips[-1]).T) > 0.03]:  # the tip mass covers the last vertices
        r, c = px(p)
        assert rod[r - 1 : r + 2, c - 1 : c + 2].any(), p
    k = len(pts) // 2
    t = pts[k + 1] - pts[k - 1]
    normal = np.array([-t[1], t[0]]) / np.hypot(*t)
    width_px = 0.5 * sum(rod[px(pts[k] + s * normal / video.px_per_m)] for s in np.arange(-20.0, 20.5, 0.5))
    want_px = u.arm.params.width * video.px_per_m
    assert abs(width_px - want_px) < 1.5, (width_px, want_px)  # measured 0.6 px narrow (edge antialiasing)

    # the tip trace: absent in the first frame, then along the tip's path away from the rod
    assert not _trace(first).any()
    trace = _trace(last)
    assert trace.sum() > 20
    recent = tips[len(tips) // 2 : -8]  # the older half has faded towards the background
    far = [p for p in recent if np.min(np.hypot(*(pts - p).T)) > 0.05]
    assert far, "no earlier tip position away from the rod"
    hits = 0
    for p in far:
        r, c = px(p)
        hits += bool(trace[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3].any())
    assert hits >= 0.8 * len(far), (hits, len(far))

    # the ground line: a dark row across the frame at y = ground_y
    r = px((0.0, u.ground_y))[0]
    band = last[r - 2 : r + 3].astype(int)
    dark = (band.max(axis=2) < 190).any(axis=0)
    assert dark.mean() > 0.9
    assert (last[r - 12, 5:40] >= 240).all()  # plain background just above it

    # the overlay: dark text in the top left corner only
    corner = last[: H // 4, : W // 3].max(axis=2) < 90
    assert corner.sum() > 30
    assert not (last[H // 3 : 2 * H // 3, 5:40].max(axis=2) < 90).any()


def test_reach_frames_show_the_target_and_the_sleeve():
    from softarm_env.video import ArmVideo

    env = _env("SoftArmReach-v0")
    u = env.unwrapped
    obs, info = env.reset(seed=0)
    L = u.length_range[1]
    with ArmVideo(env, (-1.2 * L, 1.2 * L, -1.2 * L, 1.2 * L), width=160, height=160) as video:
        img = video.frame(info).astype(int)
        c, r = (int(round(v)) for v in video.to_pixel(info["target"]))
        spot = img[r - 1 : r + 2, c - 1 : c + 2]
        assert ((spot[..., 1] > spot[..., 0] + 60) & (spot[..., 1] > spot[..., 2] + 60)).all(), spot  # green
        # the sleeve: grey, behind the clamp, opposite to the rod's way out
        sleeve = u.data.xmat[_body_id(u, "sleeve")].reshape(3, 3)[:2, 0]
        c, r = (int(round(v)) for v in video.to_pixel(-0.6 * L * sleeve))
        px = img[r, c]
        assert px.max() - px.min() < 40 and px.max() < 235, px  # translucent grey over the white background
    env.close()


def _body_id(u, name):
    import mujoco

    return mujoco.mj_name2id(u.model, mujoco.mjtObj.mjOBJ_BODY, name)


def test_overlay_says_time_load_ratio_and_the_tasks_number():
    from softarm_env.video import status_lines

    env = _env("SoftArmCatapult-v0")
    landed = {"load_ratio": 3.0, "released": True, "landed": True, "landing_distance": 4.2, "landing_prediction": 4.3}
    assert status_lines(env, landed, 1.5) == ["t =  1.50 s", "P/Pcr = 3.00", "landed at 4.20 l"]
    flying = dict(landed, landed=False)
    assert status_lines(env, flying, 1.5)[-1] == "in flight, lands at 4.30 l"
    env.close()
    env = _env("SoftArmReach-v0")
    info = {"load_ratio": 2.0, "target": (0.1, 0.1), "distance": 0.0123, "is_success": False, "outer_length": 0.3}
    assert status_lines(env, info, 0.0)[2:] == ["error 12.3 mm", "arm length 300 mm"]
    env.close()

"""mp4 videos of environment rollouts, rendered offscreen (OSMesa headless, EGL with a GPU).

The writer is imageio's FFMPEG plugin; its ffmpeg binary comes from the ``imageio-ffmpeg`` wheel
(part of the ``train`` extra), so no system ffmpeg is needed. H.264 in yuv420p plays everywhere;
frames whose sides are not multiples of 16 are padded by imageio (``macro_block_size``).

* :func:`write_mp4` writes a sequence of RGB frames.
* :func:`count_frames` reads an mp4 back and counts its frames (used by the tests).
* :func:`record_episode` runs one seeded episode of ``policy`` in an ``rgb_array`` env and writes it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = [
    "write_mp4",
    "count_frames",
    "record_episode",
    "fit_camera",
    "plane_to_pixel",
    "draw_marker",
    "fast_software_rendering",
]


def fit_camera(env, xlim, ylim, camera="side"):
    """Move the fixed camera ``camera`` of ``env``'s model so that it frames the box xlim x ylim [m].

    The camera looks along -z onto the motion plane (x right, y up); it is placed over the box
    centre at the distance where the vertical field of view ``cam_fovy`` (and the render aspect
    ratio) covers the box. Changes only this env instance's model.
    """
    import mujoco

    u = env.unwrapped
    m = u.model
    cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        raise ValueError(f"camera must name a camera of the model, got {camera!r}")
    (x0, x1), (y0, y1) = xlim, ylim
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"xlim and ylim must be increasing pairs [m], got {xlim!r}, {ylim!r}")
    aspect = u.width / u.height
    tan_half = np.tan(np.radians(m.cam_fovy[cam]) / 2.0)
    dist = max(0.5 * (y1 - y0), 0.5 * (x1 - x0) / aspect) / tan_half
    m.cam_pos[cam] = [0.5 * (x0 + x1), 0.5 * (y0 + y1), dist]


def plane_to_pixel(env, xy, camera="side"):
    """Pixel (column, row) of the point ``xy`` [m] of the motion plane z = 0 in the fixed ``camera``."""
    import mujoco

    u = env.unwrapped
    m = u.model
    cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    cx, cy, dist = m.cam_pos[cam]
    scale = 0.5 * u.height / (dist * np.tan(np.radians(m.cam_fovy[cam]) / 2.0))  # px per m
    return 0.5 * u.width + (xy[0] - cx) * scale, 0.5 * u.height - (xy[1] - cy) * scale


def draw_marker(frame, col, row, color=(20, 170, 60), size=7, width=2):
    """Draw a cross centred at pixel (col, row) into ``frame`` (in place); returns the frame."""
    h, w = frame.shape[:2]
    c, r = int(round(col)), int(round(row))
    for d in range(-size, size + 1):
        for t in range(-(width // 2), width - width // 2):
            for rr, cc in ((r + t, c + d), (r + d, c + t)):
                if 0 <= rr < h and 0 <= cc < w:
                    frame[rr, cc] = color
    return frame


def fast_software_rendering(env):
    """Switch off shadows and reflections of ``env``'s offscreen renderer (6x faster under OSMesa)."""
    import mujoco

    try:
        viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    except Exception:  # another Gymnasium renderer layout: keep its defaults
        return
    viewer.scn.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    viewer.scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0


def _writer(path, fps):
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary; imageio alone cannot write mp4)
    except ImportError as err:  # pragma: no cover - depends on the installed extras
        raise ImportError("writing mp4 needs imageio and imageio-ffmpeg: pip install 'softarm-env[train]'") from err
    return imageio.get_writer(
        str(path), format="FFMPEG", mode="I", fps=float(fps), codec="libx264", pixelformat="yuv420p", quality=7
    )


def write_mp4(frames, path, fps=30.0) -> Path:
    """Write RGB frames (an iterable of (H, W, 3) uint8 arrays, all the same shape) to an mp4 file.

    Returns the path. ValueError if ``fps`` is not > 0, if there is no frame, or if a frame is not
    an (H, W, 3) uint8 image of the first frame's shape.
    """
    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a finite number > 0 [frames/s], got {fps!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = None
    shape = None
    n = 0
    try:
        for frame in frames:
            f = np.asarray(frame)
            if shape is None:
                if f.ndim != 3 or f.shape[2] != 3 or f.dtype != np.uint8:
                    raise ValueError(f"frames must be (H, W, 3) uint8 RGB images, got {f.shape} {f.dtype}")
                shape = f.shape
                writer = _writer(path, fps)
            elif f.shape != shape or f.dtype != np.uint8:
                raise ValueError(f"frame {n} has shape {f.shape} {f.dtype}, expected {shape} uint8")
            writer.append_data(f)
            n += 1
    finally:
        if writer is not None:
            writer.close()
    if n == 0:
        raise ValueError("frames must hold at least one frame")
    return path


def count_frames(path) -> int:
    """Number of video frames in the file at ``path`` (decoded by ffmpeg, not read from metadata)."""
    import imageio.v2 as imageio

    reader = imageio.get_reader(str(path), format="FFMPEG")
    try:
        return int(reader.count_frames())
    finally:
        reader.close()


def record_episode(env, policy, path, seed=0, fps=None, max_steps=None, annotate=None):
    """Run one episode of ``policy(obs) -> action`` in ``env`` (render_mode="rgb_array") and write an mp4.

    One frame for the reset state and one per step. ``fps`` defaults to the env's real time
    (``metadata["render_fps"]``). ``annotate(frame, info) -> frame`` may draw on each frame (info
    of the state shown). Returns ``(n_frames, last_info, total_reward)``.
    """
    if getattr(env, "render_mode", None) != "rgb_array":
        raise ValueError(f"env must be made with render_mode='rgb_array', got {getattr(env, 'render_mode', None)!r}")
    fps = float(fps if fps is not None else env.metadata.get("render_fps", 30))
    state = {"info": None, "total": 0.0, "frames": 0}

    def draw(frame):
        return frame if annotate is None else annotate(np.ascontiguousarray(frame), state["info"])

    def frames():  # streamed to the writer: a long episode never sits in memory
        obs, state["info"] = env.reset(seed=int(seed))
        if hasattr(policy, "reset"):
            policy.reset()
        yield draw(env.render())
        state["frames"] = 1
        done = False
        while not done and (max_steps is None or state["frames"] <= max_steps):
            obs, reward, terminated, truncated, state["info"] = env.step(policy(obs))
            state["total"] += float(reward)
            yield draw(env.render())
            state["frames"] += 1
            done = terminated or truncated

    write_mp4(frames(), path, fps=fps)
    return state["frames"], state["info"], state["total"]

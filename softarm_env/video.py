"""mp4 videos of the soft-arm envs, rendered offscreen by MuJoCo (OSMesa headless, EGL with a GPU).

* :class:`ArmVideo` renders the current state of a soft-arm env seen face-on (orthographic
  projection of the motion plane, x right, y up) onto a fixed box of the plane. Over MuJoCo's own
  scene it draws, as user geoms of the ``mjvScene``: the rod at its strip width, the sleeve, the
  ground line (Catapult) and the landing point, the target (Reach), a fading trace of the tip, and
  a status overlay (time, load ratio, landing distance or error).
* :func:`record_episode` runs one seeded episode of a policy twice: once to find the box that
  holds the whole motion (rod, flight, landing, target), then again to render it into an mp4.
* :func:`write_mp4` writes RGB frames; :func:`count_frames` reads an mp4 back (used by the tests).

The writer is imageio's FFMPEG plugin; its ffmpeg binary comes from the ``imageio-ffmpeg`` wheel
(part of the ``train`` extra), so no system ffmpeg is needed. H.264 in yuv420p plays everywhere.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["ArmVideo", "COLORS", "episode_box", "record_episode", "status_lines", "write_mp4", "count_frames"]

#: RGBA of what :class:`ArmVideo` draws (the tests look for these colours).
COLORS = {
    "background": (0.97, 0.97, 0.96, 1.0),
    "rod": (0.12, 0.40, 0.85, 1.0),
    "tip": (0.85, 0.20, 0.15, 1.0),
    "trace": (0.90, 0.45, 0.00, 1.0),
    "sleeve": (0.30, 0.30, 0.33, 0.5),
    "ground": (0.62, 0.52, 0.38, 1.0),
    "ground_line": (0.30, 0.22, 0.12, 1.0),
    "target": (0.10, 0.65, 0.25, 1.0),
    "landing": (0.60, 0.05, 0.05, 1.0),
}

# Depths [m] of the drawn layers along the view axis z (the rod lies in z = 0 and, drawn at its
# width, spans |z| <= w/2): the ground in front of the model's backdrop (z = -0.05) and behind the
# rod, the translucent sleeve in front, so that the rod inside the sleeve shows through it, and the
# target's cross hairs in front of everything.
_Z = {
    "ground": -0.045,
    "ground_line": -0.044,
    "target": -0.04,
    "trace": -0.03,
    "tip": 0.03,
    "landing": 0.04,
    "sleeve": 0.05,
    "cross": 0.08,
}


def _geom_type(name):
    import mujoco

    return getattr(mujoco.mjtGeom, f"mjGEOM_{name.upper()}")


class ArmVideo:
    """Offscreen renderer of one soft-arm env (Catapult, Reach or Sleeve) onto the box ``box``.

    :param env: the env (``gym.make`` result or the bare env). Its state is only read; of its model,
        the visual settings are adjusted (offscreen buffer size, capsule tessellation).
    :param box: (x0, x1, y0, y1) [m] of the motion plane to show; it is widened in one direction
        to the aspect ratio of the frame, around its centre.
    :param width, height: frame size [px]; multiples of 16 (the H.264 macroblock) avoid padding.
    :param trace_s: duration [s] of the tip trace, which fades out over it.

    The rod is drawn as capsules between its vertices at the strip's width w (its face: in the
    plane of motion the strip is only its thickness t, a fraction of a pixel at these scales), at
    least 3 px wide. Call :meth:`frame` once per env step, in order (the trace accumulates);
    :meth:`reset_trace` starts a new one.
    """

    def __init__(self, env, box, width=512, height=384, trace_s=1.5):
        import mujoco

        self.env = env.unwrapped
        u = self.env
        m = u.model
        x0, x1, y0, y1 = (float(v) for v in box)
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"box must be (x0, x1, y0, y1) with x1 > x0 and y1 > y0 [m], got {box!r}")
        self.width, self.height = int(width), int(height)
        # widen the box to the frame's aspect ratio, around its centre
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        half_w = max(0.5 * (x1 - x0), 0.5 * (y1 - y0) * self.width / self.height)
        half_h = half_w * self.height / self.width
        self.box = (cx - half_w, cx + half_w, cy - half_h, cy + half_h)
        self.px_per_m = self.width / (2.0 * half_w)
        m.vis.quality.numslices = min(m.vis.quality.numslices, 12)  # capsules a few px wide: 12 sides look round
        m.vis.global_.offwidth = max(m.vis.global_.offwidth, self.width)
        m.vis.global_.offheight = max(m.vis.global_.offheight, self.height)
        try:
            self._renderer = mujoco.Renderer(m, self.height, self.width, max_geom=2000)
        except Exception as err:  # no OpenGL context: say what to install
            from .rendering import OSMESA_HINT

            raise RuntimeError(f"offscreen rendering failed ({err}): {OSMESA_HINT}") from err
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0  # 6x faster under OSMesa, and nothing casts onto the plane
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._option = mujoco.MjvOption()
        self._option.flexgroup[:] = 0  # a flex rod is redrawn at its width (its own rendering is a hairline)
        self._backdrop = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "backdrop")
        self.trace_s = float(trace_s)
        self._trace = []  # (t, x, y) of the tip
        p = u.arm.params
        self._rod_radius = max(0.5 * p.width, 1.5 / self.px_per_m)
        self._line = 1.0 / self.px_per_m  # half-width [m] of 2 px lines
        tip_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tip_mass_geom")
        self._tip_radius = max(float(m.geom_size[tip_geom][0]) if tip_geom >= 0 else 0.015, 4 * self._line)
        self._sleeve_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "sleeve")
        chan = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "channel_upper")
        self._sleeve_length = 2.0 * float(m.geom_size[chan][0]) if chan >= 0 else p.sleeve_length
        self._root_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "root_site")
        self._has_sleeve = u.arm.slide_mode != "locked"  # a locked slide is the plain clamp of Part I

    # --- geometry --------------------------------------------------------------------------------
    def to_pixel(self, xy):
        """(column, row) [px] of the point ``xy`` [m] of the motion plane."""
        x0, _, _, y1 = self.box
        return (xy[0] - x0) * self.px_per_m, (y1 - xy[1]) * self.px_per_m

    def _add(self, kind, size, pos, rgba, mat=None):
        import mujoco

        scn = self._renderer.scene
        if scn.ngeom >= scn.maxgeom:
            return None
        g = scn.geoms[scn.ngeom]
        mat = np.eye(3) if mat is None else mat
        mujoco.mjv_initGeom(
            g,
            _geom_type(kind),
            np.asarray(size, float),
            np.asarray(pos, float),
            np.asarray(mat, float).ravel(),
            np.asarray(rgba, np.float32),
        )
        g.category = mujoco.mjtCatBit.mjCAT_DECOR
        if kind != "capsule" and kind != "sphere":  # flat faces towards the lights: no highlight washing out the colour
            g.specular, g.shininess = 0.0, 0.0
        scn.ngeom += 1
        return g

    def _segment(self, a, b, z, radius, rgba):
        import mujoco

        g = self._add("capsule", (radius, 0, 0), (0, 0, z), rgba)
        if g is not None:
            mujoco.mjv_connector(g, _geom_type("capsule"), radius, np.array([a[0], a[1], z]), np.array([b[0], b[1], z]))

    def _rect(self, x0, x1, y0, y1, z, rgba):
        self._add("box", (0.5 * (x1 - x0), 0.5 * (y1 - y0), 1e-4), (0.5 * (x0 + x1), 0.5 * (y0 + y1), z), rgba)

    def _disc(self, xy, z, radius, rgba):
        self._add("cylinder", (radius, 1e-4, 0), (xy[0], xy[1], z), rgba)

    # --- drawing ---------------------------------------------------------------------------------
    def reset_trace(self):
        self._trace = []

    def frame(self, info=None) -> np.ndarray:
        """The (height, width, 3) uint8 RGB image of the env's current state; ``info`` (the last
        ``step``/``reset`` info) supplies the target, the landing and the overlay's numbers."""

        u, info = self.env, info or {}
        r = self._renderer
        r.update_scene(u.data, camera="side", scene_option=self._option)
        self._orthographic_camera()
        self._restyle_backdrop()
        t = float(u.data.time)
        tip = np.asarray(u.arm.tip_position(), float)
        self._trace.append((t, tip[0], tip[1]))
        while self._trace and self._trace[0][0] < t - self.trace_s:
            self._trace.pop(0)
        x0, x1, y0, y1 = self.box
        if hasattr(u, "ground_y"):
            gy = float(u.ground_y)
            self._rect(x0, x1, y0 - 1.0, gy, _Z["ground"], COLORS["ground"])
            self._rect(x0, x1, gy - self._line, gy + self._line, _Z["ground_line"], COLORS["ground_line"])
            if info.get("landed"):
                lx = float(info["landing_distance"]) * float(u.arm_length)
                self._rect(
                    lx - 1.5 * self._line,
                    lx + 1.5 * self._line,
                    gy - 8 * self._line,
                    gy + 8 * self._line,
                    _Z["landing"],
                    COLORS["landing"],
                )
        if "target" in info:
            tol = float(getattr(u, "success_tolerance", 0.01))
            target = np.asarray(info["target"], float)
            self._disc(target, _Z["target"], max(tol, 5 * self._line), COLORS["target"][:3] + (0.45,))
            # cross hairs in front of the tip mass, which covers the target when it is reached
            arm = 2.5 * self._tip_radius
            for d in ((arm, self._line), (self._line, arm)):
                self._rect(
                    target[0] - d[0],
                    target[0] + d[0],
                    target[1] - d[1],
                    target[1] + d[1],
                    _Z["cross"],
                    COLORS["target"],
                )
        if self._has_sleeve:
            pos = u.data.xpos[self._sleeve_body]
            mat = u.data.xmat[self._sleeve_body].reshape(3, 3)  # local +x: the rod's way out
            centre = pos - 0.5 * self._sleeve_length * mat[:, 0]
            half = (0.5 * self._sleeve_length, self._rod_radius + 3 * self._line, 1e-4)
            self._add("box", half, (centre[0], centre[1], _Z["sleeve"]), COLORS["sleeve"], mat)
        n = len(self._trace)
        back, ink = np.array(COLORS["background"]), np.array(COLORS["trace"])
        for k in range(1, n):  # oldest first, fading into the background (opaque: no depth sorting)
            (_, ax, ay), (_, bx, by) = self._trace[k - 1], self._trace[k]
            self._segment((ax, ay), (bx, by), _Z["trace"], 2.0 * self._line, back + (ink - back) * (0.1 + 0.9 * k / n))
        pts = u.arm.rod_shape()
        if self._root_site >= 0:  # the rod's root, in the clamp or inside the sleeve
            pts = np.vstack([u.data.site_xpos[self._root_site, :2], pts])
        for a, b in zip(pts[:-1], pts[1:]):
            self._segment(a, b, 0.0, self._rod_radius, COLORS["rod"])
        self._add("sphere", (self._tip_radius, 0, 0), (tip[0], tip[1], _Z["tip"]), COLORS["tip"])
        image = r.render()
        return _draw_text(image, status_lines(u, info, t))

    def _orthographic_camera(self):
        # The model's cameras are perspective; an orthographic one maps the plane linearly onto
        # the frame, so the box is what is shown whatever depth a geom has.
        x0, x1, y0, y1 = self.box
        for cam in self._renderer.scene.camera:
            cam.pos[:] = (0.5 * (x0 + x1), 0.5 * (y0 + y1), 2.0)
            cam.forward[:] = (0.0, 0.0, -1.0)
            cam.up[:] = (0.0, 1.0, 0.0)
            cam.orthographic = 1
            cam.frustum_center = 0.0
            cam.frustum_width = 0.5 * (x1 - x0)
            cam.frustum_bottom, cam.frustum_top = -0.5 * (y1 - y0), 0.5 * (y1 - y0)
            cam.frustum_near, cam.frustum_far = 0.5, 4.0

    def _restyle_backdrop(self):
        # The model's checkerboard backdrop, plain and as large as the box, in the scene only.
        import mujoco

        scn = self._renderer.scene
        for k in range(scn.ngeom):
            g = scn.geoms[k]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid == self._backdrop:
                g.matid = -1
                g.rgba[:] = COLORS["background"]
                g.size[:2] = 2.0 * (self.box[1] - self.box[0]) + 2.0 * (self.box[3] - self.box[2])
                g.pos[:2] = (0.5 * (self.box[0] + self.box[1]), 0.5 * (self.box[2] + self.box[3]))

    def close(self):
        self._renderer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def status_lines(env, info, t):
    """The overlay text of a frame: time, load ratio, and the task's landing distance or error."""
    u = env.unwrapped
    lines = [f"t = {t:5.2f} s"]
    if "load_ratio" in info:
        lines.append(f"P/Pcr = {float(info['load_ratio']):.2f}")
    if hasattr(u, "ground_y"):  # Catapult
        if info.get("landed"):
            lines.append(f"landed at {float(info['landing_distance']):.2f} l")
        elif info.get("released"):
            lines.append(f"in flight, lands at {float(info['landing_prediction']):.2f} l")
    elif "target" in info:  # Reach
        lines.append(f"error {1e3 * float(info['distance']):.1f} mm" + ("  reached" if info.get("is_success") else ""))
        lines.append(f"arm length {1e3 * float(info['outer_length']):.0f} mm")
    elif "release_load" in info:  # Sleeve
        p, p_tr = float(info["release_load"]), float(info["p_tr"])
        lines.append(f"p = {p:.2f}, p / p_tr = {p / p_tr if p_tr > 0 else math.inf:.2f}")
        lines.append(f"l / l0 = {float(info['length_ratio']):.3f}  {info.get('outcome', '')}")
    return lines


def _draw_text(image, lines):
    """``lines`` in the top left corner of ``image``, dark on a translucent white box."""
    from PIL import Image, ImageDraw, ImageFont

    size = max(10, image.shape[0] // 26)
    try:
        font = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size
        font = ImageFont.load_default()
    canvas = Image.fromarray(image).convert("RGBA")
    layer = Image.new("RGBA", canvas.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    pad, step = max(3, size // 3), int(1.25 * size)
    text_w = max(draw.textlength(s, font=font) for s in lines)
    draw.rectangle((0, 0, int(text_w) + 2 * pad, len(lines) * step + 2 * pad), fill=(255, 255, 255, 190))
    for k, s in enumerate(lines):
        draw.text((pad, pad + k * step), s, font=font, fill=(20, 20, 20, 255))
    return np.asarray(Image.alpha_composite(canvas, layer).convert("RGB"))


# ------------------------------------------------------------------------------------------------
def _run(env, policy, seed, max_steps):
    """One seeded episode: yields (info, reward) for the reset state (reward 0) and after each step."""
    obs, info = env.reset(seed=int(seed))
    if hasattr(policy, "reset"):
        policy.reset()
    yield info, 0.0
    steps, done = 0, False
    while not done and (max_steps is None or steps < max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        steps += 1
        done = terminated or truncated
        yield info, float(reward)


def episode_box(env, policy, seed=0, max_steps=None, margin=0.08):
    """(x0, x1, y0, y1) [m]: the box holding the rod, the tip's path (throw and landing included),
    the target and the ground line over one seeded episode, widened by ``margin`` of its size."""
    u = env.unwrapped
    pts = [np.zeros((1, 2))]  # the clamp
    for info, _ in _run(env, policy, seed, max_steps):
        pts.append(u.arm.rod_shape())
        pts.append(np.asarray(u.arm.tip_position(), float)[None, :2])
        if "target" in info:
            pts.append(np.asarray(info["target"], float)[None, :])
    if hasattr(u, "ground_y"):
        pts.append(np.array([[0.0, float(u.ground_y)]]))
    pts = np.vstack(pts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = margin * max(float(np.max(hi - lo)), 0.1 * float(u.arm.params.length))
    return (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)


def record_episode(env, policy, path, seed=0, fps=None, max_steps=None, width=512, height=384, trace_s=1.5):
    """Run one seeded episode of ``policy(obs) -> action`` in the soft-arm ``env`` and write an mp4.

    The episode runs twice with the same seed: the first run finds the box that holds the whole
    motion (:func:`episode_box`), the second renders it (:class:`ArmVideo`), one frame for the
    reset state and one per step; ``policy`` must be deterministic (and have ``reset()`` if it
    keeps state). ``fps`` defaults to the env's real time (``metadata["render_fps"]``). Returns
    ``(n_frames, last_info, total_reward)`` of the rendered run.
    """
    fps = float(fps if fps is not None else env.metadata.get("render_fps", 30))
    box = episode_box(env, policy, seed=seed, max_steps=max_steps)
    state = {"info": None, "total": 0.0, "frames": 0}

    def frames(video):  # streamed to the writer: a long episode never sits in memory
        for info, reward in _run(env, policy, seed, max_steps):
            state["info"] = info
            state["total"] += reward
            state["frames"] += 1
            yield video.frame(info)

    with ArmVideo(env, box, width=width, height=height, trace_s=trace_s) as video:
        write_mp4(frames(video), path, fps=fps)
    return state["frames"], state["info"], state["total"]


# ------------------------------------------------------------------------------------------------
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
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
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

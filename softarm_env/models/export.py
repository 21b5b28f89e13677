r"""The assembled arm as one MJCF file, for MuJoCo's own tools (``python -m mujoco.viewer``, ``simulate``).

:func:`arm_xml` writes an ``ArmModel``'s model as it is at the moment of the call: the spec it
was built from (``MjSpec.to_xml``), with every value that was changed in the compiled model since
(the tip mass of the episode, the Rayleigh damping, the hinge stiffnesses of the sleeve) copied
back (``MjSpec.copy_back``), and the current state as the keyframe ``env_state``. The model uses
built-in textures only, so the file refers to no other file and can be moved or shared alone.

Two things differ from the built model, because MJCF cannot hold them:

* The tip mass's free joint becomes three slide joints ``tip_x``, ``tip_y``, ``tip_z`` (along
  the world axes, their ``ref`` at the built position, so that their qpos is the world position
  as for the free joint) and a ball joint ``tip_rot``: MJCF gives a free joint one damping for
  its six degrees of freedom, while the model damps only the three translations (Rayleigh A m,
  plus the tip damper c(l) of eq. 12.3 with a sliding rod). nq, nv and the equations of motion
  are the same; the layout of qpos and qvel too.
* What the Python side of the environment does at every step is not in the file; the file says
  which of these apply in a comment at its top (:func:`python_side_notes`).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

__all__ = ["arm_xml", "python_side_notes", "EXPORT_KEY"]

#: Name of the keyframe that holds the state at export.
EXPORT_KEY = "env_state"


def python_side_notes(arm) -> list[str]:
    """What the stepping of ``arm`` (an ``ArmModel``) adds to the MuJoCo model, one sentence each."""
    notes = [
        "The values are those of the environment's model when it was written (the tip mass of the episode "
        "among them); the keyframe env_state holds its state then.",
        "The tip mass's free joint is written as the slide joints tip_x, tip_y, tip_z and the ball joint tip_rot "
        "(same qpos and qvel layout): MJCF gives a free joint one damping for all six degrees of freedom, and the "
        "model damps only the translations.",
        f"Actuators: clamp_motor is a {arm.clamp_control} servo whose target (ctrl) the environment sets from the "
        "action at every control step; in MuJoCo's tools it is set by hand or stays at the keyframe's value.",
    ]
    if arm.slide_mode == "feed":
        notes.append(
            f"feed_motor is a {arm.feed_control} servo of the outer length, driven by the action in the same way."
        )
    sleeve = arm.layout.get("sleeve")
    if sleeve == "ideal":
        notes.append(
            "Ideal sleeve: before every physics step the environment sets the rod hinges' stiffness and damping "
            "for the current slide position (stiff inside the sleeve, B/h outside) and applies the exit force "
            "M_e^2/(2B) of the configurational force on sleeve_slide (qfrc_applied). The file holds the "
            "stiffnesses of the slide position at export and no exit force: the rod does not slide as in the "
            "environment."
        )
    elif arm.layout.get("channel_bodies"):
        notes.append(
            "Sleeve channel: before every physics step the environment sets the transverse spring of each rod "
            "vertex from its position along the sleeve and applies the configurational force on sleeve_slide "
            "(qfrc_applied). The file holds the springs of the slide position at export and no such force."
        )
    if arm.backend == "flex":
        notes.append(
            "Flex rod: the mass-proportional Rayleigh damping A m of the rod's vertices is not in the file: the "
            "environment adds it to the compiled model, and MuJoCo refuses joint damping on the vertex bodies of "
            "a flex when it compiles one."
        )
    if arm.backend in ("flex", "cable"):
        notes.append(
            "-v0 rod: the environment keeps the model constants of the build-time tip mass (mj_setConst: "
            "invweight0, which sets the constraint softness) when it changes the mass; the file's are "
            "computed for the mass it holds."
        )
    if arm.slide_mode != "locked" and arm.params.damping.tip_ratio > 0.0:
        notes.append(
            "Tip damper: the damping c(l) of eq. 12.3 on the tip's translations follows the outer length l at "
            "every physics step in the environment; the file holds its value at export."
        )
    notes.append(
        "Throws: the equality tip_weld attaches the tip mass, and the catapult environment releases it by "
        "deactivating tip_weld; the file keeps the state it had at export."
    )
    return notes


def _split_free_joint(spec, model, name):
    """Replace the free joint ``name`` by three world-axis slides and a ball with the model's per-dof values."""
    jnt = model.joint(name)
    dof = int(jnt.dofadr[0])
    body = spec.joint(name).parent
    pos = np.array(body.pos, dtype=float)
    per_dof = {
        "damping": model.dof_damping[dof : dof + 6].copy(),
        "armature": model.dof_armature[dof : dof + 6].copy(),
        "frictionloss": model.dof_frictionloss[dof : dof + 6].copy(),
    }
    spec.delete(spec.joint(name))
    for i, axis in enumerate("xyz"):
        direction = [0.0, 0.0, 0.0]
        direction[i] = 1.0
        body.add_joint(
            name=f"tip_{axis}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=direction,
            ref=float(pos[i]),  # qpos = ref + displacement: the world coordinate, as for the free joint
            **{k: float(v[i]) for k, v in per_dof.items()},
        )
    rot = per_dof["damping"][3:], per_dof["armature"][3:], per_dof["frictionloss"][3:]
    if any(np.ptp(v) > 0.0 for v in rot):
        raise ValueError(f"the rotational dofs of {name!r} have different values; a ball joint holds one")
    body.add_joint(
        name="tip_rot",
        type=mujoco.mjtJoint.mjJNT_BALL,
        damping=float(rot[0][0]),
        armature=float(rot[1][0]),
        frictionloss=float(rot[2][0]),
    )


def arm_xml(arm, title: str | None = None) -> str:
    """MJCF text of ``arm`` (an ``ArmModel``) as it is now, with its state as keyframe ``env_state``.

    ``title`` (e.g. the env id and its keyword arguments) heads the comment at the top of the
    file, which also lists :func:`python_side_notes`. The env's own spec and model are not
    changed. See the module docstring for how the file differs from the built model.
    """
    if not hasattr(arm.spec, "copy_back"):
        raise RuntimeError(f"the MJCF export needs mujoco >= 3.3.3 (MjSpec.copy_back); installed {mujoco.__version__}")
    spec = arm.spec.copy()
    model = copy.copy(arm.model)
    tip = model.joint("tip_free")
    dof = int(tip.dofadr[0])
    # copy_back wants one damping per joint: the free joint gets its translational value here and
    # the per-dof values come back in _split_free_joint.
    model.dof_damping[dof + 3 : dof + 6] = model.dof_damping[dof]
    spec.copy_back(model)
    if arm.backend == "flex":
        # MuJoCo refuses joint damping on the vertex bodies of a flex at compilation; ArmModel adds
        # it to the compiled model only (python_side_notes says so).
        for name in arm.layout["vertex_bodies"]:
            for j in spec.body(name).joints:
                j.damping = np.zeros_like(np.asarray(j.damping, dtype=float))
    _split_free_joint(spec, arm.model, "tip_free")
    d = arm.data
    for i in range(arm.model.neq):
        spec.equality(arm.model.equality(i).name).active = bool(d.eq_active[i])
    spec.add_key(
        name=EXPORT_KEY,
        time=float(d.time),
        qpos=d.qpos.tolist(),
        qvel=d.qvel.tolist(),
        act=d.act.tolist(),
        ctrl=d.ctrl.tolist(),
    )
    if hasattr(spec.compiler, "savecompiled"):  # MuJoCo >= 4: numbers as in the spec, exactly
        spec.compiler.savecompiled = False
        spec.compiler.saveinertial = True
    xml = spec.to_xml()
    lines = [title or "softarm_env arm model", f"Written by softarm_env with MuJoCo {mujoco.__version__}."]
    lines += python_side_notes(arm)
    comment = "\n".join(_comment_line(s) for s in lines)
    return f"<!--\n{comment}\n-->\n{xml}"


def _comment_line(text: str, width: int = 100) -> str:
    """``text`` wrapped at ``width``, indented, with no "--" (not allowed inside an XML comment)."""
    import textwrap

    text = text.replace("--", "- -")
    return "\n".join(textwrap.wrap(text, width=width, initial_indent="  ", subsequent_indent="    "))

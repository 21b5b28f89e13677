r"""Build the MuJoCo model of the soft arm from the hand-written MJCF parts in ``assets/``.

Assembly: ``scene.xml`` (options, look, lights, side camera) + ``arm.xml`` (clamp, sleeve, slide,
tip mass, motors, sensors) + a rod part (``rod_flex.xml`` or ``rod_cable.xml``) inserted into the
body ``carriage``. MjSpec has no API for the ``flexcomp``/``composite`` macros, so the rod part is
set up on its XML element (point list, material constants) before parsing; every other change is
made through ``mujoco.MjSpec``.

Geometry (sleeve frame: rod axis = +x, exit at the clamp point x = 0). The rod is a straight chain
of elements of length h; its root edge is clamped to the carriage. The clamp point is put at the
*midpoint* of that root edge: in the discrete elastic rod the turning angle at the first free
vertex then approximates theta'(h/2) by a central difference, and the bending length is exactly

    l = (N + 1/2) h,   N = number of bending elements,

which gives second-order convergence (a clamp at the end of the rigid root edge would lengthen the
arm by h/2, an O(1/N) error). In sleeve modes the rod is longer, ``rod_length`` in total, and
its inner part lies in a frictionless channel that ends at the exit: transverse springs on the
vertices' slides normal to the sleeve axis, stiff inside and zero outside, with a compliant
exit vertex that keeps the bending length equal to l as the rod slides (ArmModel sets them each
step from the vertices' material coordinate; see ``arm.exit_profile``). The configurational
force of the exit is applied explicitly by ArmModel (see ArmModel._update_channel for why a
discrete channel cannot produce it). The channel_upper / channel_lower box geoms only draw the
sleeve; they never collide.
"""

from __future__ import annotations

import copy
import importlib.resources
import math
import pathlib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from .backends import resolve_backend, resolve_elements
from .chain import add_chain
from .ideal_sleeve import IdealSleeve
from .params import ArmParams
from .rollers import MAX_TIMESTEP, RollerGeometry, RollerSleeve
from .sleeves import SLEEVES, FixedClamp, check_sleeve_name
from .spring_channel import SpringChannel

__all__ = ["SLIDE_MODES", "SLEEVES", "CONTROL_MODES", "asset_text", "build_spec", "make_sleeve"]

SLIDE_MODES = ("locked", "feed", "free")
CONTROL_MODES = ("position", "velocity")

_REPO_ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets"

# Inextensible-edge and attachment rows: stiffer than the step (refsafe is off), at max impedance.
_HARD_SOLREF = (5e-4, 1.0)


def asset_text(name):
    """Text of the MJCF part ``name`` from package softarm_env.assets (or the source tree's assets/)."""
    try:
        return importlib.resources.files("softarm_env.assets").joinpath(name).read_text()
    except (ModuleNotFoundError, FileNotFoundError):
        return (_REPO_ASSETS / name).read_text()


def _fmt(values):
    return " ".join(repr(float(v)) for v in np.ravel(values))


def _rod_points(n_points, h):
    pts = np.zeros((n_points, 3))
    pts[:, 0] = h * np.arange(n_points)
    return pts


def _flex_rod_element(params, n_points, h, rod_mass_total, collide):
    root = ET.fromstring(asset_text("rod_flex.xml"))
    flex = root.find("./worldbody/body/flexcomp")
    flex.set("point", _fmt(_rod_points(n_points, h)))
    flex.set("element", " ".join(f"{i} {i + 1}" for i in range(n_points - 1)))
    flex.set("mass", repr(float(rod_mass_total)))
    el = flex.find("elasticity")
    el.set("young", repr(float(params.youngs_modulus)))
    # Half-sizes (in-plane thickness first): the first half-size is the bending direction in the
    # motion plane (checked by the static tests, which would be off by (w/t)^2 otherwise).
    el.set("sectionsize", _fmt([params.thickness / 2, params.width / 2]))
    el.set("damping", repr(float(params.damping.rayleigh_stiffness)))
    if collide:
        con = flex.find("contact")
        con.set("contype", "1")
        con.set("conaffinity", "1")
    return flex


def _cable_rod_element(params, n_points, h, rod_mass_total, timestep):
    root = ET.fromstring(asset_text("rod_cable.xml"))
    comp = root.find("./worldbody/body/composite")
    n_elem = n_points - 1
    comp.set("count", f"{n_points} 1 1")
    comp.set("size", repr(float(n_elem * h)))
    for cfg in comp.find("plugin").findall("config"):
        if cfg.get("key") == "bend":
            cfg.set("value", repr(float(params.youngs_modulus)))
        elif cfg.get("key") == "twist":
            cfg.set("value", repr(float(params.youngs_modulus / (2 * 1.38))))  # G = E / (2 (1 + nu)), nu = 0.38
    geom = comp.find("geom")
    # Box half-sizes across the element: in-plane thickness first, width out of the plane.
    geom.set("size", _fmt([h / 2, params.thickness / 2, params.width / 2]))
    geom.set("mass", repr(float(rod_mass_total / n_elem)))
    joint = comp.find("joint")
    k_bend = params.bending_stiffness / h  # rotational stiffness of one bending hinge [N m/rad]
    # Stiffness-proportional Rayleigh damping of one hinge, B_R k; the plugin's bending force is
    # explicit, so an armature 20 k dt^2 keeps the light elements stable at the step (found by
    # trial: k dt^2 diverges within 0.2 s).
    joint.set("damping", repr(float(params.damping.rayleigh_stiffness * k_bend)))
    joint.set("armature", repr(float(20.0 * k_bend * timestep**2)))
    return comp, root.find("extension")


def build_spec(
    params: ArmParams,
    *,
    backend="auto",
    n_elements=None,
    slide="locked",
    clamp_control="position",
    feed_control="position",
    rod_weight=False,
    rod_mass=None,
    rod_length=None,
    timestep=0.002,
    clamp_gains=None,
    feed_gains=None,
    clamp_torque_limit=None,
    feed_force_limit=None,
    channel_clearance=None,
    sleeve=None,
    rollers=None,
):
    """Assemble the arm as a ``mujoco.MjSpec`` (not compiled) and return (spec, layout).

    Parameters
    ----------
    params : ArmParams. ``params.length`` is the initial outer (bending) length l.
    backend : "auto" (= "chain") | "chain" | "flex" | "cable" | None (the -v0 rod, see backends).
    n_elements : bending elements over l (default per backend, see backends.DEFAULT_ELEMENTS).
    sleeve : the sleeve of slide="feed" / "free". None: the backend's own ("ideal" for chain, the
        transverse-spring channel for flex); "ideal": the frictionless ideal sleeve of
        ``ideal_sleeve`` (chain only); "rollers": the roller device of thesis ch. 14, the rod held
        by frictionless near-rigid contacts only (``rollers``; chain only, timestep <= 1 ms).
    rollers : geometry of sleeve="rollers": a ``rollers.RollerGeometry``, a dict of its fields or
        None (thesis default: 33 pairs, 20 mm, over ``params.sleeve_length``, 0.5 mm clearance).
    slide : "locked" (Part I clamp), "feed" (feed motor on the slide), "free" (frictionless sleeve).
    clamp_control, feed_control : "position" or "velocity" servo.
    rod_weight : include the rod's own weight (False matches the analysis).
    rod_mass : mass of the rod per length l [kg]; None = rho w t l of the params.
    rod_length : total rod length [m] in sleeve modes (default 2 l); must exceed l.
    timestep : physics step [s] (> 0).
    clamp_gains, feed_gains : (kp, kv) of the servos; default from the load and stiffness scales.
    clamp_torque_limit [N m], feed_force_limit [N]: actuator saturation (default 20 x load scale).
    channel_clearance : gap [m] between the rod and each channel wall (default t / 20).

    Returns
    -------
    spec : mujoco.MjSpec
    layout : dict of the geometric facts the ArmModel needs (h, N, names, rod vertex bodies).
    """
    if not isinstance(params, ArmParams):
        raise ValueError(f"params must be an ArmParams, got {type(params).__name__}")
    backend = resolve_backend(backend)
    n = resolve_elements(n_elements, backend)
    if slide not in SLIDE_MODES:
        raise ValueError(f"slide must be one of {SLIDE_MODES}, got {slide!r}")
    if backend == "cable" and slide != "locked":
        # The sleeve channel acts on the translational dofs of the flex vertices; the cable's
        # ball-jointed bodies have none.
        raise ValueError(f"slide={slide!r} needs backend 'chain' or 'flex'; the cable backend supports slide='locked'")
    for name, mode in (("clamp_control", clamp_control), ("feed_control", feed_control)):
        if mode not in CONTROL_MODES:
            raise ValueError(f"{name} must be one of {CONTROL_MODES}, got {mode!r}")
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be > 0 [s], got {timestep!r}")
    holder = make_sleeve(sleeve, backend=backend, slide=slide, rollers=rollers, timestep=timestep)

    ell = params.length
    # chain: hinge 0 at the clamp point, l = N h (chain.py); flex/cable: clamp point at the midpoint
    # of the clamped root edge, l = (N + 1/2) h (module docstring).
    h = ell / n if backend == "chain" else ell / (n + 0.5)
    if slide == "locked":
        total = ell if backend == "chain" else ell + 0.5 * h
    else:
        total = 2.0 * ell if rod_length is None else float(rod_length)
        if not total > ell + h:
            raise ValueError(f"rod_length must exceed the outer length l + h = {ell + h:.4g} m, got {total!r}")
    n_points = int(round(total / h)) + 1
    total = (n_points - 1) * h
    lin_density = (params.density * params.width * params.thickness) if rod_mass is None else rod_mass / ell
    if rod_mass is not None and not (rod_mass > 0 and math.isfinite(rod_mass)):
        raise ValueError(f"rod_mass must be > 0 [kg], got {rod_mass!r}")
    rod_mass_total = lin_density * total

    scene = ET.fromstring(asset_text("scene.xml"))
    arm = ET.fromstring(asset_text("arm.xml"))
    for section in arm:  # merge the arm part into the scene document (same-named sections join)
        target = scene.find(section.tag)
        if target is None:
            scene.append(copy.deepcopy(section))
        else:
            target.extend(copy.deepcopy(list(section)))
    carriage = scene.find(".//body[@name='carriage']")
    # The channel is made of transverse springs on the vertices (below), not of contacts: the
    # box-section contacts of MuJoCo 4 couple into the light per-edge twist dofs (tiny effective
    # mass, so very soft rows) and let the rod sink through the walls under the exit moment.
    collide = False
    if backend == "chain":
        vertex_bodies = last_body = None  # added through MjSpec below
    elif backend == "flex":
        carriage.append(_flex_rod_element(params, n_points, h, rod_mass_total, collide))
        vertex_bodies = [f"rod_{i}" for i in range(2, n_points)]
        last_body = vertex_bodies[-1]
    else:
        comp, extension = _cable_rod_element(params, n_points, h, rod_mass_total, float(timestep))
        carriage.append(comp)
        scene.insert(0, extension)
        n_el = n_points - 1
        vertex_bodies = [f"rodB_{i}" for i in range(1, n_el - 1)] + ["rodB_last"]
        last_body = "rodB_last"

    spec = mujoco.MjSpec.from_string(ET.tostring(scene, encoding="unicode"))
    for eq in spec.equalities:  # the flexcomp's inextensibility row comes unnamed
        if not eq.name:
            eq.name = "rod_edges"
    spec.option.timestep = float(timestep)
    spec.option.gravity = [0.0, -params.gravity, 0.0]
    if backend == "chain":
        segments, last_body = add_chain(
            spec.body("carriage"),
            n_segments=n_points - 1,
            h=h,
            outer_length=ell,
            bending_stiffness=params.bending_stiffness,
            lin_density=lin_density,
            width=params.width,
            thickness=params.thickness,
            rayleigh_mass=params.damping.rayleigh_mass,
            rayleigh_stiffness=params.damping.rayleigh_stiffness,
            gravcomp=0.0 if rod_weight else 1.0,
        )
        vertex_bodies = segments[1:] + [last_body] if slide == "locked" else segments + [last_body]
    layout = dict(channel_bodies=[])
    holder.build(spec, params=params, h=h, n_points=n_points, vertex_bodies=vertex_bodies, layout=layout)

    # Slide: qpos = outer length. Body at q = ell, carriage root at x = ell - total.
    # Locked (Part I): the slide, its lock and the feed motor are removed, so the rod root is
    # rigidly part of the sleeve (no constraint softness, fewer dofs); the outer length is l.
    slide_j = spec.joint("sleeve_slide")
    spec.body("carriage").pos = [ell - total, 0.0, 0.0]
    if slide == "locked":
        spec.delete(slide_j)
        spec.delete(spec.equality("slide_lock"))
        spec.delete(spec.actuator("feed_motor"))
        for sensor in list(spec.sensors):
            if sensor.name in ("feed_force", "outer_length"):
                spec.delete(sensor)
    else:
        slide_j.ref = ell
        slide_j.range = [0.0, total]
        slide_j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        lock = spec.equality("slide_lock")
        lock.data[:5] = [0.0, 1.0, 0.0, 0.0, 0.0]  # q - q0 = a0: a0 = target - ell, set by ArmModel
        lock.active = False
        lock.solref = _HARD_SOLREF

    # Channel walls hug the in-sleeve part of the rod (thickness t in the motion plane).
    clearance = params.thickness / 20 if channel_clearance is None else float(channel_clearance)
    wall = max(params.thickness, 1e-3)
    depth = params.sleeve_length if slide == "locked" else max(params.sleeve_length, total)
    for gname, sign in (("channel_upper", 1.0), ("channel_lower", -1.0)):
        g = spec.geom(gname)
        g.size = [depth / 2, wall / 2, params.width]
        g.pos = [-depth / 2, sign * (params.thickness / 2 + clearance + wall / 2), 0.0]
        if collide:
            g.contype, g.conaffinity = 1, 1

    # Rod vertices: own weight off by gravity compensation (the analysis neglects it; the chain
    # sets its segments' own).
    for bname in vertex_bodies if backend != "chain" else ():
        spec.body(bname).gravcomp = 0.0 if rod_weight else 1.0

    # Tip mass: a free body at the rod end, attached by the releasable equality "tip_weld".
    tip = spec.body("tip")
    tip.pos = [0.0, -ell, 0.0]
    tip_geom = spec.geom("tip_mass_geom")
    tip_geom.mass = max(params.tip_mass, 1e-6)
    tip_geom.size = [max(0.6 * params.width, 0.01), 0, 0]
    weld = spec.equality("tip_weld")
    weld.name2 = last_body
    weld.solref = _HARD_SOLREF
    weld.data[:3] = [0.0, 0.0, 0.0]  # anchor at the tip centre; its rod-side point is matched at qpos0

    # Servos: gains from the natural scales of the load, so that steady tracking errors are tiny.
    load = max(params.load, params.bending_stiffness / ell)  # [N]
    inertia = (params.tip_mass + lin_density * ell / 3) * ell**2 + 1e-6
    kp_c, kv_c = (
        clamp_gains if clamp_gains is not None else (2e4 * load * ell, 2.0 * math.sqrt(2e4 * load * ell * inertia))
    )
    kp_f, kv_f = (
        feed_gains
        if feed_gains is not None
        else (2e4 * load / ell, 2.0 * math.sqrt(2e4 * load / ell * (params.tip_mass + lin_density * total)))
    )
    torque_lim = 20.0 * load * ell if clamp_torque_limit is None else float(clamp_torque_limit)
    force_lim = 20.0 * load if feed_force_limit is None else float(feed_force_limit)
    if not torque_lim > 0:
        raise ValueError(f"clamp_torque_limit must be > 0 [N m], got {clamp_torque_limit!r}")
    if not force_lim > 0:
        raise ValueError(f"feed_force_limit must be > 0 [N], got {feed_force_limit!r}")
    _set_servo(spec.actuator("clamp_motor"), clamp_control, kp_c, kv_c, torque_lim)
    spec.joint("clamp_hinge").armature = _servo_armature(clamp_control, kp_c, kv_c, timestep)
    # Clamp hub inertia comparable with the arm's: a hub much lighter than the rod it drives makes
    # the effective metric M + h^2 K of the flex attachment ill-conditioned.
    clamp = spec.body("clamp")
    clamp.mass = params.tip_mass + lin_density * ell + 1e-3
    clamp.inertia = [inertia, inertia, inertia]
    if slide == "feed":
        _set_servo(spec.actuator("feed_motor"), feed_control, kp_f, kv_f, force_lim)
        slide_j.armature = _servo_armature(feed_control, kp_f, kv_f, timestep)
    elif slide == "free":
        feed = spec.actuator("feed_motor")
        feed.gainprm[:3] = [0.0, 0.0, 0.0]
        feed.biasprm[:3] = [0.0, 0.0, 0.0]
        feed.forcerange = [-force_lim, force_lim]

    # Mass-proportional Rayleigh damping: c = A m on every translational dof (vertex slides).
    a_ray = params.damping.rayleigh_mass
    spec.camera("side").pos = [0.0, 0.0, 3.2 * ell]
    spec.camera("track").pos = [0.0, 0.0, 1.6 * ell]

    layout.update(
        backend=backend,
        n_elements=n,
        h=h,
        rod_length=total,
        n_points=n_points,
        vertex_bodies=vertex_bodies,
        last_body=last_body,
        slide=slide,
        sleeve=holder.name,
        sleeve_object=holder,
        clamp_control=clamp_control,
        feed_control=feed_control,
        rod_weight=rod_weight,
        lin_density=lin_density,
        rayleigh_mass=a_ray,
        servo=dict(clamp=(kp_c, kv_c, torque_lim), feed=(kp_f, kv_f, force_lim)),
    )
    return spec, layout


def make_sleeve(sleeve, *, backend, slide, rollers=None, timestep=0.002):
    """The sleeve object (``sleeves``) of ``build_spec``'s arguments: where ``sleeve`` and ``rollers`` are checked.

    slide="locked": ``FixedClamp``. Sliding: "ideal" (``IdealSleeve``) or "rollers"
    (``RollerSleeve``, timestep <= 1 ms) on the chain rod; None is the backend's own sleeve, the
    ideal sleeve of the chain rod or the spring channel of the flex rod (``SpringChannel``).
    """
    check_sleeve_name("sleeve", sleeve)
    if sleeve == "rollers" and (backend != "chain" or slide == "locked"):
        raise ValueError(
            "sleeve='rollers' needs backend 'chain' and slide 'feed' or 'free', "
            f"got backend {backend!r}, slide {slide!r}"
        )
    if sleeve != "rollers" and rollers is not None:
        raise ValueError(f"rollers needs sleeve='rollers', got sleeve={sleeve!r}")
    if slide == "locked":
        return FixedClamp()
    if sleeve == "rollers":
        geometry = RollerGeometry.coerce(rollers)
        if timestep > MAX_TIMESTEP:
            raise ValueError(
                f"sleeve='rollers' needs timestep <= {MAX_TIMESTEP} s (near-rigid contacts), got {timestep!r}"
            )
        return RollerSleeve(geometry)
    if backend == "chain":
        return IdealSleeve()
    if sleeve is not None:
        raise ValueError(
            f"sleeve={sleeve!r} needs backend 'chain'; the {backend} rod slides in its own channel (sleeve=None)"
        )
    return SpringChannel(slide)


def _servo_armature(mode, kp, kv, timestep):
    r"""Reflected motor inertia [kg m^2 or kg] on a servo's joint: kv h (+ kp h^2 for a position servo).

    MuJoCo's discrete integrator treats a servo's velocity gain implicitly only while the servo's
    force lies inside its forcerange. A saturated force is explicit, and on a joint whose inertia
    I is below kv h / 2 the next step overshoots to the opposite limit and keeps flipping between
    the limits (without this armature the clamp servo did so on 27-29 % of the physics steps of
    random-command Reach and Catapult rollouts, the Reach feed on 74 %; tests/test_models_servos.py).
    With I >= kv h + kp h^2 the saturated step cannot overshoot the unsaturated band. Statics do
    not depend on it.
    """
    return float(kv * timestep + (kp * timestep**2 if mode == "position" else 0.0))


def _set_servo(act, mode, kp, kv, limit):
    if mode == "position":
        act.gainprm[:3] = [kp, 0.0, 0.0]
        act.biasprm[:3] = [0.0, -kp, -kv]
    else:
        act.gainprm[:3] = [kv, 0.0, 0.0]
        act.biasprm[:3] = [0.0, 0.0, -kv]
    act.forcerange = [-limit, limit]
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE

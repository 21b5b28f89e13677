r"""Energy balance of a free release in the roller sleeve against the ideal sleeve (thesis ch. 12-14).

A straight rod at rest at outer length l0 is released in a free (frictionless) sleeve inclined by
a from the upward vertical, with the tip damper c(l) = 2 zeta sqrt(3 m B / l^3) of eq. (12.3) as
the only modelled dissipation. The mechanical energy [J]

    E = T + m g y_tip + sum_i k_i theta_i^2 / 2

(T the kinetic energy 1/2 v^T M v of all bodies, the rod's weight compensated as in the analysis,
k_i the hinge stiffnesses, for the ideal sleeve those of the current slide position) then obeys

    E(0) - E(t) = W_damper(t) - W_clamp(t) + D(t),

with W_damper = int c |v_tip|^2 dt the tip damper's work, W_clamp = int tau omega dt the clamp
servo's work (it holds the sleeve against the reaction moments) and D the rest: the time
discretisation and the constraint rows (tip weld) in both sleeves, and for the rollers the
impacts of the segments' corners on the rollers. The script prints D / W_damper for both
sleeves, the outcome and its time, for each configuration given on the command line.

    python scripts/roller_dissipation.py --p 4.5 --alpha 30 --elements 80 --timestep 5e-4
"""

from __future__ import annotations

import argparse
import json
import math
import time

import mujoco
import numpy as np

from softarm_env.models import ArmModel, ArmParams, Damping


def release_energy(
    p,
    alpha_deg,
    *,
    sleeve,
    n_elements,
    timestep,
    zeta=0.04,
    tau_max=40.0,
    rollers=None,
    injection_ratio=0.1,
    ejection_ratio=2.0,
    rod_mass_ratio=0.02,
):
    """One release; returns a dict of the outcome, its time tau and the energy terms [J]."""
    prm = ArmParams.from_p(p, damping=Damping(0.0, 0.0, zeta))
    kw = dict(rollers=rollers) if sleeve == "rollers" and rollers is not None else {}
    arm = ArmModel(
        prm,
        backend="chain",
        slide="free",
        sleeve=sleeve,
        timestep=timestep,
        n_elements=n_elements,
        rod_mass=rod_mass_ratio * prm.tip_mass,
        rod_length=(ejection_ratio + 0.25) * prm.length,
        **kw,
    )
    m, d = arm.model, arm.data
    a = math.radians(alpha_deg)
    arm.reset(alpha=math.pi - a)
    hinges = [
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"rod_hinge_{i}") for i in range(arm.layout["n_points"] - 1)
    ]
    hq = np.array([m.jnt_qposadr[j] for j in hinges])
    tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "tip")
    tda = arm._tip_dadr
    mass_tip = float(m.body_mass[tip])
    g = -float(m.opt.gravity[1])
    vM = np.zeros(m.nv)

    def energy():
        mujoco.mj_mulM(m, d, vM, d.qvel)
        kinetic = 0.5 * float(d.qvel @ vM)
        springs = 0.5 * float(np.sum(m.jnt_stiffness[hinges] * d.qpos[hq] ** 2))
        return kinetic + mass_tip * g * float(d.xpos[tip, 1]) + springs

    e0 = energy()
    w_damper = w_clamp = 0.0
    ell0 = prm.length
    t_scale = math.sqrt(ell0 / prm.gravity)
    outcome = "undecided"
    n_max = int(math.ceil(tau_max * t_scale / timestep))
    t0 = time.perf_counter()
    for _ in range(n_max):
        arm.step()
        v = d.qvel[tda : tda + 3]
        w_damper += float(np.sum(m.dof_damping[tda : tda + 3] * v * v)) * timestep
        w_clamp += arm.clamp_torque() * arm.clamp_velocity() * timestep
        lam = arm.outer_length() / ell0
        if lam <= injection_ratio or lam >= ejection_ratio:
            outcome = "injection" if lam <= injection_ratio else "ejection"
            break
    arm.check()
    wall = time.perf_counter() - t0
    e1 = energy()
    residual = e0 - e1 - w_damper + w_clamp
    return dict(
        sleeve=sleeve,
        p=p,
        alpha_deg=alpha_deg,
        n_elements=n_elements,
        timestep=timestep,
        outcome=outcome,
        tau=arm.time / t_scale,
        e0_minus_e=e0 - e1,
        w_damper=w_damper,
        w_clamp=w_clamp,
        extra=residual,
        extra_over_damper=residual / w_damper if w_damper > 0 else float("nan"),
        steps_per_s=arm.time / timestep / wall,
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--p", type=float, nargs="+", default=[4.5])
    ap.add_argument("--alpha", type=float, default=30.0, help="sleeve inclination [deg]")
    ap.add_argument("--elements", type=int, nargs="+", default=[80])
    ap.add_argument("--timestep", type=float, default=5e-4)
    ap.add_argument("--zeta", type=float, default=0.04)
    ap.add_argument("--sleeves", nargs="+", default=["rollers", "ideal"])
    ap.add_argument("--solref", type=float, nargs=2, default=None, help="roller contact solref (timeconst, dampratio)")
    args = ap.parse_args()
    rollers = None if args.solref is None else dict(solref=tuple(args.solref))
    for n in args.elements:
        for p in args.p:
            for sleeve in args.sleeves:
                r = release_energy(
                    p, args.alpha, sleeve=sleeve, n_elements=n, timestep=args.timestep, zeta=args.zeta, rollers=rollers
                )
                print(json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()}), flush=True)


if __name__ == "__main__":
    main()

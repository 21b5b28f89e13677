r"""PyElastica side by side: the same clamped rod with a tip load, to static equilibrium.

Case: the short polycarbonate preset (E = 2350 MPa, rho = 1180 kg/m^3, 25 x 3 mm strip,
l = 345 mm) clamped at alpha = pi/2 (pointing horizontally, +x) with the dead tip load P = m g
downwards (-y), at P/Pcr = 0.5 and 3. The reference is the elastica,
``softarm_env.elastica.stable_equilibrium(load_ratio, pi/2).tip``; "equal accuracy" is a tip
error <= 1 % of l.

PyElastica (``pip install pyelastica``; the ``bench`` extra), set up as its examples recommend
and as fairly as we can:

* ``CosseratRod.straight_rod`` along +x, normal +y, then the strip section put in: bending
  stiffnesses E w t^3/12 (in plane, about d2 = z) and E t w^3/12, torsion G J, shear k G A
  (k = 5/6), axial E A, rotational inertia rho I dl per element (G = E / (2 (1 + 0.38))). The
  rod has the preset's real density (a lighter rod would only lower PyElastica's stable step).
* ``OneEndFixedBC`` on node 0 and element 0 (the Timoshenko-beam example's clamp). That clamp
  fixes the director of element 0, so bending starts at the first Voronoi domain, dl/2 past the
  fixed node: a plain rod of length l would bend over l - dl/2 only (an O(1/N) error, 3.6 % of l
  at P/Pcr = 3 with 20 elements). As in our own builder, the rod is therefore longer by dl/2
  and starts dl/2 behind the clamp point, so the bending length is exactly l;
  ``EndpointForces`` with the dead load on the last node, ``PositionVerlet`` (the examples'
  stepper), ``AnalyticalLinearDamper`` with ``uniform_damping_constant`` (the recommended,
  unconditionally stable damper).
* The time step is the largest stable one: bisection with a probe run (finite and bounded
  after 20000 steps), then backed off by 5 % steps until the whole settling run is stable. It
  is set by the shear–rotation mode of the Cosserat element, omega^2 = k G A / (rho I), so it
  does not grow when elements are removed.
* The element count is the smallest of a ladder that meets 1 %.
* Statics do not depend on inertia, so the accuracy runs use the rod's own inertia only (no
  tip mass, the fastest settling, critical damping of its first mode); the cost per simulated
  second is the same with a tip mass (same step, same stable time step).

Our model: the default ``ArmModel`` of Part I (``make_clamp_arm``: default backend, element count,
time step 2 ms and damping) with the same strip mass, released straight at alpha = pi/2 with the
tip mass hanging from it, stepped to equilibrium by ``ArmModel.step``. Also reported: the smallest
element count of ours meeting 1 %.

Metric: time per simulated second, ``pyelastica_speedup[case]`` = PyElastica's / ours (default
model), each at its own stable settings meeting 1 %. Times are CPU seconds of the stepping thread
(``time.thread_time``; both simulators are single-threaded here), so that the load of a shared
machine does not enter the ratio; on an idle machine they equal wall time.
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = [
    "pyelastica_available",
    "PyElasticaCantilever",
    "largest_stable_dt",
    "settle_pyelastica",
    "settle_mujoco",
    "compare",
    "CASES",
]

#: case name -> load ratio P/Pcr (alpha = pi/2, short polycarbonate preset).
CASES = {"P/Pcr=0.5": 0.5, "P/Pcr=3": 3.0}
ALPHA = 0.5 * math.pi
TOLERANCE = 0.01  # tip error / l that counts as "equal accuracy"
POISSON = 0.38
SHEAR_FACTOR = 5.0 / 6.0
FULL_LADDER = (5, 10, 20, 40)
PRESET = "catapult_short"


def pyelastica_available():
    try:
        import elastica  # noqa: F401
    except ImportError:
        return False
    return True


class PyElasticaCantilever:
    """The clamped strip with a dead tip load in PyElastica, ready to step.

    load_ratio : P/Pcr; n_elements : Cosserat elements; dt : time step [s]; damping : uniform
    damping constant nu [1/s] (velocities decay as exp(-nu t)); tip_mass : add the tip mass m to
    the last node (False: the rod's own inertia only).
    """

    def __init__(self, load_ratio, n_elements, dt, damping, tip_mass=False):
        import elastica as ea

        from ..models import ArmParams

        class _Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
            pass

        p = ArmParams.from_load_ratio(float(load_ratio), preset=PRESET)
        self.params = p
        self.dt = float(dt)
        length, w, t, rho, e_mod = p.length, p.width, p.thickness, p.density, p.youngs_modulus
        area = w * t
        g_mod = e_mod / (2.0 * (1.0 + POISSON))
        n = int(n_elements)
        # Total length L with L - dl/2 = l, dl = L / n: the clamp point sits mid element 0.
        total = length / (1.0 - 0.5 / n)
        sim = _Simulator()
        rod = ea.CosseratRod.straight_rod(
            n,
            np.array([length - total, 0.0, 0.0]),
            np.array([1.0, 0.0, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            total,
            math.sqrt(area / math.pi),  # same area, so the same mass per length as the strip
            rho,
            youngs_modulus=e_mod,
            shear_modulus=g_mod,
        )
        # Strip section. Directors: d1 = normal (y), d2 = d3 x d1 = z, d3 = tangent (x); bending in
        # the x-y plane is a rotation about d2, so bend_matrix[1, 1] holds the in-plane E I.
        i_in, i_out = w * t**3 / 12.0, t * w**3 / 12.0
        dl = total / n
        rod.bend_matrix[0, 0, :] = e_mod * i_out
        rod.bend_matrix[1, 1, :] = e_mod * i_in
        rod.bend_matrix[2, 2, :] = g_mod * (i_in + i_out)
        rod.shear_matrix[0, 0, :] = SHEAR_FACTOR * g_mod * area
        rod.shear_matrix[1, 1, :] = SHEAR_FACTOR * g_mod * area
        rod.shear_matrix[2, 2, :] = e_mod * area
        j = np.zeros((3, 3))
        j[0, 0], j[1, 1], j[2, 2] = rho * i_out * dl, rho * i_in * dl, rho * (i_in + i_out) * dl
        rod.mass_second_moment_of_inertia[:] = j[:, :, None]
        rod.inv_mass_second_moment_of_inertia[:] = np.linalg.inv(j)[:, :, None]
        if tip_mass:
            rod.mass[-1] += p.tip_mass
        sim.append(rod)
        sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
        sim.add_forcing_to(rod).using(ea.EndpointForces, np.zeros(3), np.array([0.0, -p.load, 0.0]), ramp_up_time=1e-12)
        sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=float(damping), time_step=self.dt)
        sim.finalize()
        self._sim, self.rod = sim, rod
        self._stepper = ea.PositionVerlet()
        self.time = np.float64(0.0)

    def step(self, n):
        sim, stepper, dt = self._sim, self._stepper, np.float64(self.dt)
        t = self.time
        for _ in range(int(n)):
            t = stepper.step(sim, t, dt)
        self.time = t

    def tip(self):
        """(x, y) / l of the last node."""
        return self.rod.position_collection[:2, -1] / self.params.length

    def bounded(self):
        x = self.rod.position_collection
        return bool(np.isfinite(x).all() and np.abs(x).max() < 2.0 * self.params.length)


def shear_rotation_dt(params):
    """2 / omega of the shear–rotation mode, omega^2 = k G A / (rho I): the Verlet bound [s]."""
    g_mod = params.youngs_modulus / (2.0 * (1.0 + POISSON))
    omega2 = (
        SHEAR_FACTOR
        * g_mod
        * params.width
        * params.thickness
        / (params.density * params.width * params.thickness**3 / 12.0)
    )
    return 2.0 / math.sqrt(omega2)


def rod_first_mode(params):
    """omega_1 [rad/s] of the clamped rod without tip mass: 3.516 sqrt(B / (mu l^4))."""
    mu = params.density * params.width * params.thickness
    return 3.516 * math.sqrt(params.bending_stiffness / (mu * params.length**4))


def largest_stable_dt(load_ratio, n_elements, probe_steps=20000, iterations=5):
    """Largest PositionVerlet step [s] for which a probe of ``probe_steps`` steps stays bounded.

    Bisection (geometric) between 0.5 and 2 times the shear–rotation estimate; returns the
    largest step found stable (resolution 2^(2 / 2^iterations), 4.4 % at 5 iterations).
    """
    from ..models import ArmParams

    p = ArmParams.from_load_ratio(float(load_ratio), preset=PRESET)
    est = shear_rotation_dt(p)
    nu = 2.0 * rod_first_mode(p)

    def stable(dt):
        rod = PyElasticaCantilever(load_ratio, n_elements, dt, nu)
        rod.step(probe_steps)
        return rod.bounded()

    lo, hi = 0.5 * est, 2.0 * est
    if not stable(lo):
        lo = 0.1 * est
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        if stable(mid):
            lo = mid
        else:
            hi = mid
    return lo


def settle_pyelastica(load_ratio, n_elements, dt, periods=10.0, chunk_periods=0.5):
    """Run the rod-only PyElastica cantilever to equilibrium; return a dict of results.

    Critical damping of the first mode (nu = 2 omega_1); runs ``periods`` / omega_1 of simulated
    time in chunks and stops early once the tip moved < 1e-5 l over a chunk. tip_error is
    |tip - tip_elastica| / l; cpu_per_sim_s is CPU seconds (thread time) per simulated second.
    """
    from ..elastica import stable_equilibrium
    from ..models import ArmParams

    p = ArmParams.from_load_ratio(float(load_ratio), preset=PRESET)
    w1 = rod_first_mode(p)
    rod = PyElasticaCantilever(load_ratio, n_elements, dt, 2.0 * w1)
    rod.step(2)  # numba compilation (cached on disk after the first run) stays out of the timing
    chunk = max(1, int(round(chunk_periods / w1 / dt)))
    n_chunks = max(1, int(math.ceil(periods / chunk_periods)))
    prev = rod.tip().copy()
    cpu = 0.0
    steps = 0
    for _ in range(n_chunks):
        t0 = time.thread_time()
        rod.step(chunk)
        cpu += time.thread_time() - t0
        steps += chunk
        if not rod.bounded():
            raise RuntimeError(f"PyElastica diverged at dt = {dt:.3g} s, {n_elements} elements")
        tip = rod.tip().copy()
        if np.linalg.norm(tip - prev) < 1e-5:
            break
        prev = tip
    ref = np.asarray(stable_equilibrium(float(load_ratio), ALPHA).tip, float)
    sim_time = steps * dt
    return dict(
        n_elements=int(n_elements),
        dt=float(dt),
        tip_error=float(np.linalg.norm(rod.tip() - ref)),
        sim_time=float(sim_time),
        cpu=float(cpu),
        cpu_per_sim_s=float(cpu / sim_time),
        us_per_step=float(1e6 * cpu / steps),
    )


def settle_mujoco(load_ratio, n_elements=None, periods=12.0, chunk_periods=0.25, **model_kwargs):
    """Release our clamped arm straight at alpha = pi/2 under its tip load and step to equilibrium.

    The default model of ``make_clamp_arm`` with the preset's real strip mass; ``periods`` is in
    units of T = sqrt(m l^3 / 3B). Returns the same fields as ``settle_pyelastica`` plus
    ``t_equilibrium``, the simulated time after which the tip stays within 1e-3 l of its end value.
    """
    from ..elastica import stable_equilibrium
    from ..experiments import make_clamp_arm

    kw = dict(rod_mass_ratio=None)
    kw.update(model_kwargs)
    if n_elements is not None:
        kw["n_elements"] = int(n_elements)
    arm = make_clamp_arm(float(load_ratio), **kw)
    arm.reset(alpha=ALPHA)
    p = arm.params
    chunk = max(1, int(round(chunk_periods * p.time_scale / arm.timestep)))
    n_chunks = int(math.ceil(periods / chunk_periods))
    tips = []
    cpu = 0.0
    for _ in range(n_chunks):
        t0 = time.thread_time()
        arm.step(chunk)
        cpu += time.thread_time() - t0
        tips.append(arm.tip_position() / p.length)
    arm.check()
    tips = np.array(tips)
    ref = np.asarray(stable_equilibrium(float(load_ratio), ALPHA).tip, float)
    far = np.flatnonzero(np.linalg.norm(tips - tips[-1], axis=1) > 1e-3)
    t_eq = (far[-1] + 1 if far.size else 0) * chunk * arm.timestep
    steps = n_chunks * chunk
    sim_time = steps * arm.timestep
    return dict(
        n_elements=int(arm.n_elements),
        backend=arm.backend,
        dt=float(arm.timestep),
        tip_error=float(np.linalg.norm(tips[-1] - ref)),
        sim_time=float(sim_time),
        cpu=float(cpu),
        cpu_per_sim_s=float(cpu / sim_time),
        us_per_step=float(1e6 * cpu / steps),
        t_equilibrium=float(t_eq),
    )


def compare(quick=False, ladder=FULL_LADDER, mujoco_ladder=(5, 10, 20), progress=print):
    """Both simulators on every case of ``CASES``; returns (results, speedups, notes).

    Quick mode: one element count (10), the shear–rotation estimate of the time step without the
    bisection, and a short run; the numbers are then a smoke test, not a measurement.
    """
    notes = []
    if not pyelastica_available():
        notes.append("pyelastica not installed (pip install pyelastica, the `bench` extra): comparison skipped")
        return {}, {}, notes
    from ..models import ArmParams

    results, speedups = {}, {}
    for case, r in CASES.items():
        ours = settle_mujoco(r, periods=3.0 if quick else 12.0)
        pe_rows = []
        chosen = None
        for n in (10,) if quick else ladder:
            p = ArmParams.from_load_ratio(r, preset=PRESET)
            dt = 0.9 * shear_rotation_dt(p) if quick else largest_stable_dt(r, n)
            # Near the bound the instability grows slowly, so a step that passed the probe can
            # still fail over the full run: back off by 5 % until the whole run is stable.
            for _ in range(10):
                try:
                    row = settle_pyelastica(r, n, dt, periods=0.5 if quick else 10.0)
                    break
                except RuntimeError:
                    dt *= 0.95
            else:
                raise RuntimeError(f"PyElastica unstable at every time step tried ({case}, N = {n})")
            pe_rows.append(row)
            if progress:
                progress(
                    f"  pyelastica {case}: N={n} dt={dt:.3g} s err={row['tip_error']:.4f} l  "
                    f"{row['cpu_per_sim_s']:.3g} s/sim s"
                )
            if row["tip_error"] <= TOLERANCE:
                chosen = row
                break
        if chosen is None:
            chosen = pe_rows[-1]
            notes.append(
                f"{case}: PyElastica missed 1 % up to {chosen['n_elements']} elements; its finest count is used"
            )
        ours_min = None
        if not quick:
            for n in mujoco_ladder:
                row = settle_mujoco(r, n_elements=n)
                if row["tip_error"] <= TOLERANCE:
                    ours_min = row
                    break
        results[case] = dict(
            load_ratio=r, ours_default=ours, ours_min_elements=ours_min, pyelastica=chosen, pyelastica_ladder=pe_rows
        )
        speedups[case] = chosen["cpu_per_sim_s"] / ours["cpu_per_sim_s"]
        if progress:
            progress(
                f"  {case}: ours {ours['cpu_per_sim_s']:.3g} s/sim s (N={ours['n_elements']}, "
                f"err {ours['tip_error']:.4f} l), speedup {speedups[case]:.1f}x"
            )
    if quick:
        notes.append("quick mode: PyElastica at 10 elements, estimated time step, short runs (a smoke test)")
    return results, speedups, notes

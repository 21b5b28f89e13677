r"""Physical parameters of the soft arm: a strip of elastic material with a lumped tip mass.

Units are SI throughout (m, kg, s, N, Pa). The strip bends in its weak direction, so

    B = E I,   I = w t^3 / 12                      (bending stiffness [N m^2], thesis sec. 7.1)
    Pcr = pi^2 B / (4 l^2)                          (Euler load of the clamped-free rod [N], eq. 3.26)
    P = m g                                         (tip dead load [N])
    load_ratio = P / Pcr                            (the only parameter of Part I, ch. 3-5)
    p = m g l^2 / B = (pi^2 / 4) P / Pcr            (dimensionless load of Part II, eq. 11.13)

where w is the strip width (out of the motion plane), t its thickness (in the plane), l the
bending length (from the clamp point, or the sleeve exit, to the tip mass).

The presets reproduce the experimental set-ups of thesis ch. 7 (compass/catapult) and ch. 14
(sleeve); see docs/design.md. Only the tip mass differs between the runs of one set-up, so the
constructors ``from_load_ratio`` and ``from_p`` pick the tip mass for a dimensionless target.

Damping is described by ``Damping``: Rayleigh damping of the rod as in the Abaqus model of thesis
sec. 6.3 (mass-proportional ``rayleigh_mass`` A [1/s], stiffness-proportional ``rayleigh_stiffness``
B [s]) and/or the viscous tip damper of eq. (12.3), c(t) = 2 zeta sqrt(3 m B / l(t)^3), given by its
damping ratio ``tip_ratio`` zeta.
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ["Damping", "ArmParams", "PRESETS", "preset"]

G_EARTH = 9.81


def _check_positive(name, value, allow_zero=False):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if allow_zero and value < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    if not allow_zero and value <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")


@dataclasses.dataclass(frozen=True)
class Damping:
    """Dissipation of the model (all >= 0).

    rayleigh_mass : A [1/s], mass-proportional Rayleigh coefficient (FE model: 1e-2).
    rayleigh_stiffness : B [s], stiffness-proportional Rayleigh coefficient (FE model: 5e-3).
    tip_ratio : zeta [-], damping ratio of the tip damper c = 2 zeta sqrt(3 m B / l^3), eq. (12.3).
    """

    rayleigh_mass: float = 1e-2
    rayleigh_stiffness: float = 5e-3
    tip_ratio: float = 0.0

    def __post_init__(self):
        _check_positive("damping.rayleigh_mass", self.rayleigh_mass, allow_zero=True)
        _check_positive("damping.rayleigh_stiffness", self.rayleigh_stiffness, allow_zero=True)
        _check_positive("damping.tip_ratio", self.tip_ratio, allow_zero=True)

    @classmethod
    def fe_model(cls):
        """Rayleigh damping of the thesis' Abaqus model (sec. 6.3): A = 1e-2 1/s, B = 5e-3 s."""
        return cls(1e-2, 5e-3, 0.0)

    @classmethod
    def tip(cls, zeta):
        """Only the viscous tip damper of eq. (12.3) with damping ratio ``zeta``."""
        return cls(0.0, 0.0, zeta)


@dataclasses.dataclass(frozen=True)
class ArmParams:
    """Physical parameters of the arm (SI units), validated on construction.

    youngs_modulus E [Pa], density rho [kg/m^3], width w [m] (out of plane), thickness t [m]
    (in plane), length l [m] (bending length, clamp point to tip mass), tip_mass m [kg],
    gravity g [m/s^2], damping (see ``Damping``), sleeve_length [m] (length of the guiding
    channel behind the exit; thesis ch. 14: 825 mm).
    """

    youngs_modulus: float
    density: float
    width: float
    thickness: float
    length: float
    tip_mass: float
    gravity: float = G_EARTH
    damping: Damping = Damping()
    sleeve_length: float = 0.825
    name: str = "custom"

    def __post_init__(self):
        for field in ("youngs_modulus", "density", "width", "thickness", "length", "gravity", "sleeve_length"):
            _check_positive(field, getattr(self, field))
        _check_positive("tip_mass", self.tip_mass, allow_zero=True)
        if not isinstance(self.damping, Damping):
            raise ValueError(f"damping must be a Damping instance, got {self.damping!r}")
        if self.thickness > self.width:
            raise ValueError(
                f"thickness must be <= width (the strip bends about its weak axis), got {self.thickness} > {self.width}"
            )
        if self.width >= self.length:
            raise ValueError(f"width must be < length (a slender strip), got {self.width} >= {self.length}")

    # --- derived quantities -------------------------------------------------------------------------
    @property
    def second_moment(self):
        """I = w t^3 / 12 [m^4]."""
        return self.width * self.thickness**3 / 12.0

    @property
    def bending_stiffness(self):
        """B = E w t^3 / 12 [N m^2]."""
        return self.youngs_modulus * self.second_moment

    B = bending_stiffness

    @property
    def rod_mass(self):
        """Mass of the strip of length l [kg]: rho w t l."""
        return self.density * self.width * self.thickness * self.length

    @property
    def load(self):
        """Tip dead load P = m g [N]."""
        return self.tip_mass * self.gravity

    @property
    def critical_load(self):
        """Euler load of the clamped-free rod, Pcr = pi^2 B / (4 l^2) [N]."""
        return math.pi**2 * self.bending_stiffness / (4.0 * self.length**2)

    Pcr = critical_load

    @property
    def load_ratio(self):
        """P / Pcr [-]."""
        return self.load / self.critical_load

    @property
    def p(self):
        """Dimensionless sleeve load p = m g l^2 / B [-] (eq. 11.13); p = (pi^2/4) P/Pcr."""
        return self.load * self.length**2 / self.bending_stiffness

    @property
    def omega_l(self):
        """l sqrt(P/B) = (pi/2) sqrt(P/Pcr), the argument of the closed-form elastica."""
        return math.sqrt(self.p)

    @property
    def time_scale(self):
        """T = sqrt(m l^3 / (3 B)) [s]: 1 / natural circular frequency of the mass on the cantilever."""
        return math.sqrt(max(self.tip_mass, 1e-300) * self.length**3 / (3.0 * self.bending_stiffness))

    def tip_damper(self, length=None):
        """c = 2 zeta sqrt(3 m B / l^3) [N s/m], eq. (12.3), at outer length ``length`` (default l)."""
        ell = self.length if length is None else length
        return 2.0 * self.damping.tip_ratio * math.sqrt(3.0 * self.tip_mass * self.bending_stiffness / ell**3)

    # --- constructors -------------------------------------------------------------------------------
    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def preset(cls, name, **changes):
        """The thesis set-up ``name`` (one of PRESETS), optionally with fields changed."""
        return preset(name, **changes)

    @classmethod
    def from_load_ratio(cls, load_ratio, preset="catapult_short", **changes):
        """The preset with the tip mass chosen so that P / Pcr = ``load_ratio`` (> 0)."""
        _check_positive("load_ratio", load_ratio)
        base = globals()["preset"](preset, **changes)
        return base.replace(tip_mass=load_ratio * base.critical_load / base.gravity)

    @classmethod
    def from_p(cls, p, preset="sleeve_pc_550", **changes):
        """The preset with the tip mass chosen so that p = m g l^2 / B = ``p`` (> 0)."""
        _check_positive("p", p)
        base = globals()["preset"](preset, **changes)
        return base.replace(tip_mass=p * base.bending_stiffness / (base.gravity * base.length**2))


_PC = dict(youngs_modulus=2350e6, density=1180.0, width=0.025)
_CARBON = dict(youngs_modulus=80148e6, density=1620.0, width=0.025)

#: Experimental set-ups of thesis ch. 7 and 14 (the tip mass is a placeholder: runs vary it).
PRESETS = {
    "catapult_short": ArmParams(**_PC, thickness=0.003, length=0.345, tip_mass=0.1, name="catapult_short"),
    "catapult_long": ArmParams(**_PC, thickness=0.00285, length=0.700, tip_mass=0.1, name="catapult_long"),
    "sleeve_pc_550": ArmParams(**_PC, thickness=0.00295, length=0.550, tip_mass=0.1, name="sleeve_pc_550"),
    "sleeve_pc_800": ArmParams(**_PC, thickness=0.00295, length=0.800, tip_mass=0.1, name="sleeve_pc_800"),
    "sleeve_carbon": ArmParams(**_CARBON, thickness=0.002, length=0.800, tip_mass=0.1, name="sleeve_carbon"),
}


def preset(name, **changes):
    """The preset ``name`` with optional field changes; ValueError lists the valid names."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {name!r}")
    base = PRESETS[name]
    return base.replace(**changes) if changes else base

"""The MuJoCo 3.x composite-cable backend (skips under MuJoCo 4; run by scripts/test_mujoco3.sh)."""

import math

import numpy as np
import pytest
from conftest import requires_cable

from softarm_env.elastica import clamp
from softarm_env.experiments import static_equilibrium
from softarm_env.models import ArmModel, ArmParams

pytestmark = requires_cable


def _err(load_ratio, alpha, **kw):
    sim = static_equilibrium(load_ratio, alpha, backend="cable", **kw)
    ref = clamp.stable_equilibrium(load_ratio, alpha)
    assert sim.out_of_plane < 1e-6
    return float(np.hypot(*(sim.tip - ref.tip))), sim, ref


# At P/Pcr = 8 the cable leaves the stable branch before 0.9 alpha_s (the flex does not); the bar
# is checked up to 0.8 alpha_s there.
@pytest.mark.parametrize(
    "load_ratio, alpha",
    [
        (1.0, math.pi / 2),
        (3.0, 0.9 * clamp.snap_angle(3.0)),
        (5.0, 0.9 * clamp.snap_angle(5.0)),
        (8.0, 0.8 * clamp.snap_angle(8.0)),
    ],
)
def test_cable_static_tip_default_resolution(load_ratio, alpha):
    err, sim, ref = _err(load_ratio, alpha)
    assert err < 5e-3, err
    assert sim.clamp_moment == pytest.approx(ref.clamp_moment, abs=1e-2)


def test_cable_convergence_order():
    errs = [_err(1.0, math.pi / 2, n_elements=n)[0] for n in (10, 20)]
    order = math.log(errs[0] / errs[1]) / math.log(2.0)
    assert order > 1.6, (errs, order)


def test_cable_rejects_sleeve_modes():
    with pytest.raises(ValueError, match="slide"):
        ArmModel(ArmParams.from_p(1.0), backend="cable", slide="free")

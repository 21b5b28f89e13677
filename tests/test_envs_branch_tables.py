"""The elastica lookup tables of ``softarm_env.elastica.tables``; branch_prediction's pruned branch
selection gives exactly the exhaustive answer.

``branch_prediction`` solves the exact elastica only for a branch that can be the nearest to the
simulated tip; the others are ruled out by the coarse ``BranchTipGrid`` and its error bound. The
oracle here solves every candidate branch with the public ``stable_branch_state`` and applies the
documented rule (the preferred branch within ``accept`` of the simulated tip, else the nearest,
the first candidate on a tie). The tip must agree bit for bit: shipped agents are re-evaluated.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from softarm_env.elastica import table_store
from softarm_env.elastica.clamp_fast import (
    MAX_LOAD_RATIO,
    primary_tip_or_none,
    snap_angle_fast,
    stable_branch_state,
    tabulated_snap_angle,
)
from softarm_env.elastica.sleeve_static import sleeve_equilibrium_load
from softarm_env.elastica.tables import (
    BranchSurface,
    BranchTable,
    BranchTipGrid,
    EquilibriumLoadTable,
    branch_prediction,
    branch_prediction_tabulated,
    branch_surface,
    branch_tip_grid,
)

TWO_PI = 2.0 * math.pi


def _exact_primary(r, a):
    try:
        st = stable_branch_state(r, a)
    except ValueError:
        return None
    return float(st.x), float(st.y)


def _oracle(r, alpha, tip, prefer, accept=0.25):
    """Every candidate branch k (the primary branch at alpha - 2 pi k) solved; the documented choice."""
    if r <= 1.0:  # one stable branch, 2 pi periodic: k = 0
        return _exact_primary(r, alpha) + (0,)
    k0 = math.floor(alpha / TWO_PI + 0.5)
    cands = [k0, k0 - 1, k0 + 1] if alpha - TWO_PI * k0 >= 0.0 else [k0, k0 + 1, k0 - 1]
    if prefer is None and tip is None:
        prefer = 0
    if prefer is not None:
        cands = [prefer] + [k for k in cands if k != prefer]
    best = None
    for k in cands:
        ak = alpha - TWO_PI * k
        t = None if (r > 1.0 and abs(ak) >= TWO_PI) else _exact_primary(r, ak)
        if t is None:
            continue
        if tip is None:
            return t[0], t[1], k
        d = (t[0] - tip[0]) ** 2 + (t[1] - tip[1]) ** 2
        if k == prefer and d < accept * accept:
            return t[0], t[1], k
        if best is None or d < best[0]:
            best = (d, t[0], t[1], k)
    return None if best is None else best[1:]


def test_primary_tip_or_none_is_stable_branch_state():
    rng = np.random.default_rng(11)
    n_none = 0
    for _ in range(1500):
        r = float(rng.uniform(0.02, MAX_LOAD_RATIO))
        a = float(rng.uniform(-2.2 * math.pi, 2.2 * math.pi))
        want = _exact_primary(r, a)
        assert primary_tip_or_none(r, a) == want, (r, a)
        n_none += want is None
    assert 100 < n_none < 1400  # both outcomes exercised
    with pytest.raises(ValueError, match="load_ratio"):
        primary_tip_or_none(30.0, 0.1)
    with pytest.raises(ValueError, match="alpha"):
        primary_tip_or_none(2.0, math.nan)


def test_tabulated_snap_angle():
    r = np.linspace(1.01, MAX_LOAD_RATIO, 50)
    got = np.array([tabulated_snap_angle(x) for x in r])
    assert np.max(np.abs(got - snap_angle_fast(r))) < 1e-6
    assert tabulated_snap_angle(0.7) == math.inf
    with pytest.raises(ValueError, match="load_ratio"):
        tabulated_snap_angle(26.0)


def test_tip_grid_error_bound_and_existence():
    grid = branch_tip_grid()
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(1500):
        r = float(
            1.0 + (rng.uniform(math.sqrt(BranchTipGrid.MIN_LOAD_RATIO - 1.0), math.sqrt(MAX_LOAD_RATIO - 1.0))) ** 2
        )
        a_s = float(snap_angle_fast(r))
        a = float(rng.choice([rng.uniform(-1.0, 1.0) * a_s, math.copysign(a_s, rng.uniform(-1, 1))]))
        exact = primary_tip_or_none(r, a)
        approx = grid.tip(r, a)
        assert exact is not None and approx is not None, (r, a)
        worst = max(worst, math.hypot(approx[0] - exact[0], approx[1] - exact[1]))
        assert grid.tip(r, a_s + 1e-4) is None  # past the fold: no branch
    # 8.5e-4 l was the largest error on 2e5 points while writing this; the bound keeps a margin
    assert worst < BranchTipGrid.ERROR_BOUND / 5.0, worst
    assert worst > 1e-6  # an interpolation, not the exact solve


@pytest.mark.parametrize("near_bisector", [False, True])
def test_branch_prediction_matches_exhaustive_oracle(near_bisector):
    rng = np.random.default_rng(5 + near_bisector)
    checked = 0
    while checked < 600:
        r = float(rng.choice([rng.uniform(0.05, 1.0), rng.uniform(1.0, 1.002), rng.uniform(1.0, MAX_LOAD_RATIO)]))
        a = float(rng.uniform(-2.5 * math.pi, 2.5 * math.pi))
        prefer = [None, 0, 1, -1][int(rng.integers(4))]
        if near_bisector:  # simulated tip between two coexisting branch tips: the distances nearly tie
            tips = [
                t for k in (-1, 0, 1) if abs(a - TWO_PI * k) < TWO_PI for t in [_exact_primary(r, a - TWO_PI * k)] if t
            ]
            if len(tips) < 2:
                continue
            w = rng.uniform(0.3, 0.7)
            tip = (w * tips[0][0] + (1 - w) * tips[1][0] + rng.normal(0, 0.02), w * tips[0][1] + (1 - w) * tips[1][1])
        else:
            tip = None if rng.random() < 0.1 else (float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)))
        assert branch_prediction(r, a, tip, prefer=prefer) == _oracle(r, a, tip, prefer), (r, a, tip, prefer)
        checked += 1


@pytest.mark.parametrize("load_ratio", [0.5, 0.999, 1.2, 3.0, 7.8])
def test_branch_table_matches_fast_path(load_ratio):
    table = BranchTable(load_ratio)
    top = float(snap_angle_fast(load_ratio)) if load_ratio > 1 else math.pi
    alphas = np.concatenate([np.linspace(-top, top, 301), top * (1 - np.geomspace(1e-8, 1e-2, 20))])
    for a in alphas:
        st = stable_branch_state(load_ratio, a)
        x, y, k = table.predict(a)
        assert k == 0
        assert math.hypot(x - float(st.x), y - float(st.y)) < 1e-5, a
    # Branch choice by the simulated tip, in the bistable range after a snap-back (P > Pcr).
    if load_ratio > 1:
        a = 0.5 * (2 * math.pi - top + top)  # = pi, both branches exist
        xm, ym, _ = branch_prediction(load_ratio, a - 2 * math.pi)
        x, y, k = table.predict(a, (xm, ym))
        assert k == 1 and math.hypot(x - xm, y - ym) < 1e-5


def _surface_points(rng, n):
    """(P/Pcr, alpha) over the whole table: both tables, the exact band around Pcr, the folds."""
    for _ in range(n):
        kind = int(rng.integers(5))
        if kind == 0:
            r = float(rng.uniform(1e-6, BranchSurface.LOW_HIGH))
        elif kind == 1:
            r = float(rng.uniform(0.85, 1.15))
        elif kind == 2:
            r = float(min(BranchSurface.HIGH_LOW + rng.exponential(0.4), MAX_LOAD_RATIO))
        else:
            r = float(rng.uniform(BranchSurface.HIGH_LOW, MAX_LOAD_RATIO))
        if r > 1.0 and kind == 4:  # at and around the fold
            a = math.copysign(float(snap_angle_fast(r)) * (1.0 + rng.normal(0.0, 2e-3)), rng.uniform(-1, 1))
        else:
            a = float(rng.uniform(-2.2 * math.pi, 2.2 * math.pi))
        yield r, a


def test_branch_surface_error_bound_and_existence():
    surface = branch_surface()
    rng = np.random.default_rng(21)
    worst, n_none, n_table = 0.0, 0, 0
    for r, a in _surface_points(rng, 4000):
        exact = primary_tip_or_none(r, a)
        approx = surface.tip(r, a)
        assert (exact is None) == (approx is None), (r, a)  # "no branch" exactly where the fast path says so
        if exact is None:
            n_none += 1
            continue
        err = math.hypot(approx[0] - exact[0], approx[1] - exact[1])
        n_table += err > 0.0
        worst = max(worst, err)
    # 8.0e-6 l was the largest error on 6000 random points while writing this (the low table
    # at small P/Pcr); the bound keeps a margin
    assert worst < BranchSurface.ERROR_BOUND, worst
    assert worst > 1e-8  # an interpolation, not the exact solve
    assert n_none > 100 and n_table > 2000


def test_branch_surface_cache_round_trip(tmp_path, monkeypatch):
    monkeypatch.setenv("SOFTARM_CACHE", str(tmp_path))
    monkeypatch.setattr(table_store, "SHIPPED_DIR", tmp_path / "no_shipped_tables")  # the cache alone
    built = branch_surface.__wrapped__()  # computed and stored
    assert list(tmp_path.glob("branch_surface_*.npz"))
    loaded = branch_surface.__wrapped__()
    for r, a in [(0.3, 2.0), (3.0, -1.0), (24.0, 4.0), (1.0, 1.0)]:
        assert loaded.tip(r, a) == built.tip(r, a)
    for f in tmp_path.glob("branch_surface_*.npz"):
        f.write_bytes(b"not a table")
    assert branch_surface.__wrapped__().tip(3.0, -1.0) == built.tip(3.0, -1.0)  # a bad file is recomputed


def test_branch_prediction_tabulated_matches_the_exact_choice():
    rng = np.random.default_rng(23)
    for r, a in _surface_points(rng, 1500):
        prefer = [None, 0, 1, -1][int(rng.integers(4))]
        tip = None if rng.random() < 0.1 else (float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)))
        want = _oracle(r, a, tip, prefer)
        got = branch_prediction_tabulated(r, a, tip, prefer=prefer)
        assert (want is None) == (got is None), (r, a, tip, prefer)
        if want is None:
            continue
        assert math.hypot(got[0] - want[0], got[1] - want[1]) < BranchSurface.ERROR_BOUND, (r, a, tip, prefer)
        if got[2] != want[2]:  # only a tie within the table's error can choose the other branch
            ds = [(x - tip[0]) ** 2 + (y - tip[1]) ** 2 for x, y in (got[:2], want[:2])]
            assert abs(math.sqrt(ds[0]) - math.sqrt(ds[1])) < 2 * BranchSurface.ERROR_BOUND, (r, a, tip, prefer)


def test_equilibrium_load_table():
    table = EquilibriumLoadTable()
    a = np.concatenate([np.linspace(0.0, 0.5 * math.pi, 5001), 0.5 * math.pi - np.geomspace(1e-12, 1e-1, 100)])
    err = max(abs(table(float(x)) - sleeve_equilibrium_load(float(x))) for x in a)
    # 4.4e-9 was the largest error on these points while writing this
    assert 1e-12 < err < EquilibriumLoadTable.ERROR_BOUND, err
    assert table(-1e-9) == 0.0 and table(0.5 * math.pi + 1e-9) == 0.0 and table(3.0) == 0.0


def test_tables_import_neither_mujoco_nor_gymnasium():
    code = (
        "import sys; import softarm_env.elastica.tables; "
        "bad = [m for m in ('mujoco', 'gymnasium') if m in sys.modules]; assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)

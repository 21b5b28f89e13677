"""Transition load p_tr(alpha), lowest ejecting load and the outcome map (thesis ch. 13).

Budget choice: the four published p_tr are checked with the *full* algorithm (coarse grid, fine
scan, bisection of eqs. 13.4-13.5 to 5e-4) in the default run, nothing cached: the releases of
the four angles are integrated as shared vectorised batches (~470 releases, ~15-20 s on one free
core). The window structure at 20 deg, the insensitivity to the injection threshold and the
figures are @slow.
"""

import math

import numpy as np
import pytest

from softarm_env.elastica import lowest_ejecting_load, release_map, simulate_release, transition_load, transition_loads

PUBLISHED = [(15, 9.87), (30, 3.74), (45, 1.84), (60, 0.946)]


def test_transition_loads_reproduce_thesis():
    """All four published angles in one call (their releases share vectorised batches)."""
    results = transition_loads(np.radians([d for d, _ in PUBLISHED]), processes=1)
    for (deg, published), res in zip(PUBLISHED, results):
        assert res.p_tr == pytest.approx(published, rel=0.02), deg
        # eq. (13.5) met: the final bracket is within the bisection tolerance, and it is a real bracket
        assert res.p_max_injection < res.p_tr < res.p_min_ejection
        assert (res.p_min_ejection - res.p_max_injection) / res.p_tr < 2e-3
        outcome = dict(res.samples)
        assert outcome[res.p_max_injection] is False and outcome[res.p_min_ejection] is True
        # "every release above p_tr ejects" on the scans: no injecting sample above the bracket
        assert not any(p > res.p_max_injection and not ej for p, ej in res.samples)
        assert max(p for p, _ in res.samples) > 1.5 * res.p_tr


def test_scalar_transition_load_is_the_batched_one():
    a = math.radians(60)
    kw = dict(processes=1, scan_step=0.02, rtol=5e-3)  # coarse settings: this checks the wrapper only
    assert transition_load(a, **kw) == transition_loads([a], **kw)[0].p_tr


def test_transition_load_limits():
    assert transition_load(0.0) == math.inf
    assert transition_load(math.pi / 2) == 0.0
    assert lowest_ejecting_load(0.0) == math.inf


def test_lowest_ejecting_load_finds_the_window_at_15_degrees():
    # At 15 deg the first ejection window opens far below p_tr = 9.87.
    p_low = lowest_ejecting_load(math.radians(15), p_min=4.5, p_max=7.0, processes=1)
    assert 0.5 * 9.87 < p_low < 0.6 * 9.87
    a = math.radians(15)
    assert simulate_release(p_low * 1.002, a, max_step=0.1).outcome == "ejection"
    assert simulate_release(p_low * 0.998, a, max_step=0.1).outcome == "injection"


def test_lowest_ejecting_load_is_p_tr_without_windows():
    p_low = lowest_ejecting_load(math.radians(45), p_min=1.6, p_max=2.0, processes=1)
    assert p_low == pytest.approx(1.84, rel=0.01)


def test_release_map_matches_single_releases():
    alphas = np.radians([20.0, 50.0, 110.0])
    ps = np.array([0.5, 2.0, 12.0])
    m = release_map(alphas, ps, processes=1, progress=False)
    assert m.ejected.shape == (3, 3)
    for i, a in enumerate(alphas):
        for j, p in enumerate(ps):
            assert m.ejected[i, j] == (simulate_release(p, a, max_step=1.0).outcome == "ejection")
    assert np.all(m.energy_residual_max < 2e-4)


def test_release_map_parallel_equals_serial():
    alphas = np.radians([50.0, 70.0])
    ps = np.geomspace(3.0, 30.0, 24)  # 48 quick ejections: the pool path is taken
    serial = release_map(alphas, ps, processes=1, progress=False)
    parallel = release_map(alphas, ps, processes=2, progress=False)
    np.testing.assert_array_equal(serial.termination, parallel.termination)
    assert serial.ejected.all()


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(alpha=-0.1),
        dict(alpha=math.pi / 2 + 1e-6),
        dict(alpha=np.nan),
        dict(damping_ratio=-1e-3),
        dict(damping_ratio=np.nan),
    ],
)
def test_transition_load_rejects_bad_input(kwargs):
    args = dict(alpha=0.5, damping_ratio=0.04) | kwargs
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        transition_load(**args)
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        lowest_ejecting_load(**args)


@pytest.mark.parametrize("ps", [[0.0, 1.0], [np.nan], [-1.0]])
def test_release_map_rejects_bad_loads(ps):
    with pytest.raises(ValueError, match="p"):
        release_map([0.5], ps, progress=False)


@pytest.mark.slow
def test_windows_at_20_degrees():
    a = math.radians(20)
    p_tr = transition_load(a)
    p_low = lowest_ejecting_load(a, p_min=3.0, p_max=p_tr)
    assert 6.6 < p_tr < 6.9  # upper boundary (thesis Fig. 13.3 shows ~6.8 at 20 deg)
    assert p_low < 0.65 * p_tr  # a window well inside the injection range
    assert simulate_release(0.5 * (p_low + p_tr), a).outcome == "injection"


@pytest.mark.slow
def test_outcomes_do_not_depend_on_the_injection_threshold():
    ps = np.arange(5.0, 11.0, 0.02)
    a = np.radians([15.0])
    m1 = release_map(a, ps, injection_ratio=0.05, progress=False)
    m2 = release_map(a, ps, injection_ratio=0.01, progress=False)
    np.testing.assert_array_equal(m1.ejected, m2.ejected)


@pytest.mark.slow
def test_write_figures(tmp_path):
    from softarm_env.figures.sleeve import write_figures

    paths = write_figures(tmp_path)
    assert [p.name for p in paths] == ["sleeve_release_map.png", "sleeve_release_dynamics.png"]
    assert all(p.stat().st_size > 20_000 for p in paths)

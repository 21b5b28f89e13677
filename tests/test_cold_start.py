"""Cold start: the registered ids build no table on a fresh machine; the shipped tables are the computed ones;
the disk cache is written atomically and built once when two processes ask for it together.

The shipped tables (softarm_env/data/tables, written by scripts/ship_tables.py) are recomputed
here and compared bit for bit: the quick ones (the branch surface, one optimal arm) in the default
suite, all of them under ``-m slow`` (the five p_tr nodes take about a minute).
"""

import json
import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from softarm_env.elastica import table_store, tables
from softarm_env.elastica.table_store import SHIPPED_DIR, stored_table, table_file_name, table_key

ROOT = Path(__file__).resolve().parents[1]


def _run(code, cache, *args, timeout=300):
    """Run ``code`` in a fresh interpreter with SOFTARM_CACHE=cache; returns the CompletedProcess."""
    env = dict(os.environ, SOFTARM_CACHE=str(cache), PYTHONWARNINGS="ignore")
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code), *map(str, args)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


# --- the registered ids on a fresh machine -------------------------------------------------------

_COLD = """
import json, sys
import gymnasium as gym
import softarm_env
from softarm_env.elastica import reach, table_store
from softarm_env.envs import ENV_IDS

opened = set()

def audit(event, args):
    # every file the process opens; the shipped tables among them are what it used
    if event == "open" and isinstance(args[0], str) and args[0].startswith(str(table_store.SHIPPED_DIR)):
        opened.add(args[0].rsplit("/", 1)[1])

sys.addaudithook(audit)
solved = []
solve = reach._solve_optimal_arm
reach._solve_optimal_arm = lambda phi: solved.append(phi) or solve(phi)

for env_id in ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
print(json.dumps({"opened": sorted(opened), "solved": solved}))
"""


def test_registered_ids_start_without_building_a_table(tmp_path):
    """Every registered id at its defaults: make, reset, step with an empty cache computes no table.

    Nothing is printed, nothing is written to the cache, no optimal arm is solved, and every shipped
    file is one that the registered ids read (none is stale).
    """
    cache = tmp_path / "cache"
    proc = _run(_COLD, cache)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "softarm_env: building" not in proc.stderr, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["solved"] == []
    assert not cache.exists() or not any(cache.iterdir()), list(cache.iterdir())
    shipped = sorted(p.name for p in SHIPPED_DIR.glob("*.npz"))
    assert shipped and out["opened"] == shipped


def test_optimal_arm_returns_the_shipped_arm_only_at_its_phi(monkeypatch):
    from softarm_env.elastica import optimal_arm, reach

    arms = tables.shipped_optimal_arms()
    assert len(arms) == 11
    phi = sorted(arms)[3]
    solved = []
    monkeypatch.setattr(reach, "_solve_optimal_arm", lambda p: solved.append(p) or "solved")
    got = optimal_arm(phi)
    assert solved == []
    assert [getattr(got, f) for f in tables.OPTIMAL_ARM_FIELDS] == arms[phi]
    assert isinstance(got.on_boundary, bool)
    near = math.nextafter(phi, 4.0)  # one ulp away: not shipped, solved
    assert near not in arms
    assert optimal_arm(near) == "solved" and solved == [near]


# --- the shipped tables are the computed ones ------------------------------------------------------


def _shipped(name_prefix):
    (path,) = SHIPPED_DIR.glob(f"{name_prefix}_*.npz")
    with np.load(path) as z:
        return json.loads(str(z["__key__"])), {k: z[k] for k in z.files if k != "__key__"}


def test_shipped_branch_surface_is_the_computed_one():
    key, arrays = _shipped("branch_surface")
    assert key["params"] == tables.branch_surface_params()
    computed = tables.compute_branch_surface()
    assert set(arrays) == set(computed)
    for k, v in computed.items():
        assert np.array_equal(arrays[k], v), k  # bit for bit


def _check_optimal_arms(count):
    from softarm_env.elastica.reach import _solve_optimal_arm

    arms = tables.shipped_optimal_arms()
    for phi in sorted(arms)[:count]:
        solved = _solve_optimal_arm(phi)
        assert [float(getattr(solved, f)) for f in tables.OPTIMAL_ARM_FIELDS] == arms[phi], phi


def test_shipped_optimal_arm_is_the_solved_one():
    """One of the shipped arms solved again (about a second)."""
    _check_optimal_arms(1)


@pytest.mark.slow
def test_every_shipped_optimal_arm_is_the_solved_one():
    _check_optimal_arms(None)


@pytest.mark.slow
def test_shipped_transition_loads_are_the_computed_ones():
    from softarm_env.elastica.sleeve_map import transition_load

    key, arrays = _shipped("p_tr")
    p = key["params"]
    values = [
        float(transition_load(a, p["damping_ratio"], rtol=p["rtol"], scan_step=p["scan_step"], tau_max=p["tau_max"]))
        for a in p["alpha"]
    ]
    assert values == arrays["p_tr"].tolist()


def test_shipped_transition_loads_are_those_of_the_sleeve_defaults():
    """The sleeve env at its defaults asks for exactly the shipped p_tr key; the thesis values as a check."""
    import inspect

    from softarm_env.envs.sleeve import _N_PTR_NODES, _PTR_KW, SoftArmSleeveEnv

    lo, hi = inspect.signature(SoftArmSleeveEnv).parameters["alpha_range"].default
    k = np.arange(_N_PTR_NODES)
    nodes = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(math.pi * k / (_N_PTR_NODES - 1))
    params = tables.transition_load_params(nodes, 0.04, **_PTR_KW)
    assert (SHIPPED_DIR / table_file_name("p_tr", params)).is_file()
    values = tables.transition_load_values(nodes, 0.04, **_PTR_KW)
    # thesis ch. 13: p_tr = 3.74 at 30 deg, 0.946 at 60 deg; the table's nodes are solved to rtol 2e-2
    assert values[0] == pytest.approx(3.74, rel=2.5e-2) and values[-1] == pytest.approx(0.946, rel=2.5e-2)


def test_wheel_ships_the_tables(wheel_names):
    names = wheel_names
    shipped = [p.name for p in SHIPPED_DIR.glob("*.npz")]
    assert shipped
    for name in shipped:
        assert f"softarm_env/data/tables/{name}" in names


# --- the disk cache ---------------------------------------------------------------------------------


def test_tables_not_shipped_are_computed_once_with_a_note(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SOFTARM_CACHE", str(tmp_path))
    calls = []

    def compute():
        calls.append(1)
        return {"values": [1.0, 2.5, math.pi]}

    args = ("test_table", {"n": 3, "x": 0.1}, compute)
    first = stored_table(*args, what="a test table", duration="no time")
    err = capsys.readouterr().err
    assert err.count("softarm_env: building a test table (no time)") == 1 and str(tmp_path) in err
    second = stored_table(*args, what="a test table", duration="no time")
    assert capsys.readouterr().err == ""
    assert calls == [1]
    assert first["values"].tolist() == second["values"].tolist() == [1.0, 2.5, math.pi]
    assert second["values"].dtype == np.float64
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == sorted([table_file_name(*args[:2]), table_file_name(*args[:2]) + ".lock"])
    # other parameters: another file
    stored_table("test_table", {"n": 4, "x": 0.1}, compute, what="a test table", duration="no time")
    assert calls == [1, 1]


def test_a_damaged_or_foreign_cache_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("SOFTARM_CACHE", str(tmp_path))
    params = {"n": 1}
    path = tmp_path / table_file_name("test_table", params)
    path.write_bytes(b"PK\x03\x04 truncated")
    got = stored_table("test_table", params, lambda: {"v": [7.0]}, what="t", duration="d")
    assert got["v"].tolist() == [7.0]
    # a file under the same name with another key (a hash collision, a changed format) is not used
    table_store.write_table(tmp_path, "other_table", None, {"v": [1.0]})
    (tmp_path / "other_table.npz").replace(path)
    assert stored_table("test_table", params, lambda: {"v": [8.0]}, what="t", duration="d")["v"].tolist() == [8.0]


def test_an_unwritable_cache_still_gives_the_table(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder should be")
    monkeypatch.setenv("SOFTARM_CACHE", str(blocker / "cache"))
    got = stored_table("test_table", {}, lambda: {"v": [3.0]}, what="t", duration="d")
    assert got["v"].tolist() == [3.0]
    assert "not writable" in capsys.readouterr().err


def test_bad_tables_are_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("SOFTARM_CACHE", str(tmp_path))
    with pytest.raises(ValueError, match="table name"):
        table_key("bad name!", {})
    with pytest.raises(TypeError, match="dict of arrays"):
        stored_table("test_table", {"a": 1}, lambda: [1.0], what="t", duration="d")
    with pytest.raises(ValueError, match="array names"):
        stored_table("test_table", {"a": 2}, lambda: {"__key__": [1.0]}, what="t", duration="d")
    with pytest.raises(ValueError):  # NaN is not a key
        table_key("test_table", {"a": math.nan})


def test_transition_load_values_say_what_they_build(tmp_path, monkeypatch, capsys):
    """Non-default inclinations: computed once (here by a stand-in solver), with the note naming p_tr."""
    from softarm_env.elastica import sleeve_map

    monkeypatch.setenv("SOFTARM_CACHE", str(tmp_path))
    seen = []

    def fake(alpha, zeta, **kw):
        seen.append((alpha, zeta, kw))
        return 1.0 / alpha

    monkeypatch.setattr(sleeve_map, "transition_load", fake)
    kw = dict(rtol=0.02, scan_step=0.1, tau_max=30.0)
    values = tables.transition_load_values([0.2, 0.3], 0.05, **kw)
    assert values == [1.0 / 0.2, 1.0 / 0.3]
    assert seen == [(0.2, 0.05, kw), (0.3, 0.05, kw)]
    err = capsys.readouterr().err
    assert "transition load p_tr at 2 inclinations in [0.2000, 0.3000] rad (zeta = 0.05)" in err
    assert "about 20 s" in err
    assert tables.transition_load_values([0.2, 0.3], 0.05, **kw) == values and len(seen) == 2


_RACER = """
import json, os, sys, time
from pathlib import Path
from softarm_env.elastica.table_store import stored_table

log, go = Path(sys.argv[1]), Path(sys.argv[2])
while not go.exists():  # both processes start the race together
    time.sleep(0.005)

def compute():
    with open(log, "a") as fh:
        fh.write(f"{os.getpid()}\\n")
    time.sleep(1.5)  # a table that takes a while
    return {"v": [float(i) ** 0.5 for i in range(1000)]}

got = stored_table("race_table", {"k": 1}, compute, what="the race table", duration="1.5 s")
print(json.dumps(got["v"].tolist()))
"""


def test_two_processes_building_the_same_table_compute_it_once(tmp_path):
    cache, log, go = tmp_path / "cache", tmp_path / "computed.log", tmp_path / "go"
    env = dict(os.environ, SOFTARM_CACHE=str(cache), PYTHONWARNINGS="ignore")
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _RACER, str(log), str(go)],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    time.sleep(0.5)
    go.touch()
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-2000:] for o in outs]
    assert len(log.read_text().split()) == 1  # one of them computed, the other read its result
    values = [json.loads(o[0]) for o in outs]
    assert values[0] == values[1] == [float(i) ** 0.5 for i in range(1000)]
    assert sum("softarm_env: building the race table" in o[1] for o in outs) == 1
    name = table_file_name("race_table", {"k": 1})
    assert sorted(p.name for p in cache.iterdir()) == [name, name + ".lock"]  # no temporary file left
    with np.load(cache / name) as z:
        assert z["v"].tolist() == values[0]


# --- the bench entry ---------------------------------------------------------------------------------


def test_cold_start_bench_entry():
    from softarm_env.bench.cold_start import format_table, measure_cold_start

    with pytest.raises(ValueError, match="unknown env ids"):
        measure_cold_start(["NoSuchEnv-v0"], repeats=1, progress=None)
    with pytest.raises(ValueError, match="repeats"):
        measure_cold_start(repeats=0, progress=None)
    result = measure_cold_start(["SoftArmCatapult-v1"], repeats=1, progress=None)
    r = result["cold_start"]["SoftArmCatapult-v1"]
    assert r["built_tables"] == [] and r["cache_files"] == []
    assert r["cpu_s"] > 0.1 and r["wall_s"] > 0.1
    table = format_table(result)
    assert "| SoftArmCatapult-v1 |" in table and "| none |" in table

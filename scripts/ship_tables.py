"""Write the tables that the registered env ids build at their defaults into softarm_env/data/tables/.

Every registered id is made and reset once with no shipped tables and an empty cache: the stored
tables it builds (``softarm_env.elastica.table_store.stored_table``: the sleeve's p_tr, the branch
surface) are what the package ships, and the optimal arms it solves (eq. 5.9, Reach) are shipped
as one point set. Run it after a change of the code behind a table (tests/test_cold_start.py
fails until then); it takes about two minutes of one core.

    python scripts/ship_tables.py
"""

from __future__ import annotations

import pathlib
import shutil
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    import os

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        os.environ["SOFTARM_CACHE"] = str(tmp / "cache")

        import gymnasium as gym

        import softarm_env  # noqa: F401  (registers the ids)
        from softarm_env.elastica import reach, table_store, tables
        from softarm_env.envs import ENV_IDS

        table_store.SHIPPED_DIR = tmp / "no_shipped_tables"  # build everything from the code
        tables.shipped_optimal_arms.cache_clear()
        solved = {}
        solve = reach._solve_optimal_arm

        def recording_solve(phi):
            solved[phi] = arm = solve(phi)
            return arm

        reach._solve_optimal_arm = recording_solve
        for env_id in ENV_IDS:
            print(f"{env_id} ...", flush=True)
            env = gym.make(env_id)
            env.reset(seed=0)
            env.close()

        out = ROOT / "softarm_env" / "data" / "tables"
        out.mkdir(parents=True, exist_ok=True)
        for old in out.glob("*.npz"):
            old.unlink()
        for built in sorted((tmp / "cache").glob("*.npz")):
            shutil.copyfile(built, out / built.name)
            print(f"shipped {built.name}")
        if solved:
            arms = [solved[phi] for phi in sorted(solved)]
            fields = {f: [float(getattr(a, f)) for a in arms] for f in tables.OPTIMAL_ARM_FIELDS}
            path = table_store.write_table(out, "optimal_arms", None, fields)
            print(f"shipped {path.name} ({len(arms)} arms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Cold start: the time from a fresh interpreter to the first step of every registered id, with an empty cache.

Each id runs in its own new process, ``python -c "import gymnasium, softarm_env; env = gym.make(id);
env.reset(seed=0); env.step(env.action_space.sample())"``, with ``SOFTARM_CACHE`` pointing to a new
empty folder: what a new user, a CI job or a fresh Ray worker without a shared cache waits for.
Measured are the wall time of the process and its CPU time (user + system, from the OS's
accounting of the finished child), which stays meaningful on a loaded machine where the wall
time does not. The process also reports whether it had to build a table (the note
``softarm_env: building ...`` on its stderr) and whether it left anything in the cache.

    python -m softarm_env.bench.cold_start [--repeats N] [--ids ID ...] [--json PATH] [--source DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

from .timing import cpu_count, load_average

__all__ = ["measure_cold_start", "format_table", "main", "SCRIPT"]

#: The program each measurement runs (the id is its first argument).
SCRIPT = (
    "import sys, gymnasium as gym, softarm_env\n"
    "env = gym.make(sys.argv[1])\n"
    "env.reset(seed=0)\n"
    "env.step(env.action_space.sample())\n"
    "env.close()\n"
)


def _children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cold_start_once(env_id: str, source=None) -> dict:
    """One fresh process for ``env_id`` with an empty cache: {wall_s, cpu_s, built_tables, cache_files}.

    ``source``: a checkout of softarm-env to import instead of the installed package (to compare
    two versions on one machine).
    """
    with tempfile.TemporaryDirectory(prefix="softarm-cold-") as cache:
        env = dict(os.environ, SOFTARM_CACHE=cache, PYTHONWARNINGS="ignore")
        if source is not None:
            env["PYTHONPATH"] = os.pathsep.join([str(source), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        cpu0 = _children_cpu()
        t0 = time.perf_counter()
        # run in the empty folder: the current directory would come first on sys.path (a checkout)
        proc = subprocess.run(
            [sys.executable, "-c", SCRIPT, env_id], env=env, cwd=cache, capture_output=True, text=True
        )
        wall = time.perf_counter() - t0
        cpu = _children_cpu() - cpu0
        if proc.returncode != 0:
            raise RuntimeError(f"cold start of {env_id} failed:\n{proc.stderr[-2000:]}")
        built = [line for line in proc.stderr.splitlines() if line.startswith("softarm_env: building")]
        files = sorted(p.name for p in pathlib.Path(cache).iterdir())
    return dict(wall_s=wall, cpu_s=cpu, built_tables=built, cache_files=files)


def measure_cold_start(env_ids=None, repeats: int = 3, progress=print, source=None) -> dict:
    """Cold start of every id (default: all registered), ``repeats`` fresh processes each; the median counts.

    ``source``: see :func:`cold_start_once`.
    Returns {"meta": {...}, "cold_start": {id: {wall_s, cpu_s (medians), wall_all, cpu_all,
    built_tables, cache_files}}}.
    """
    from ..envs import ENV_IDS

    if not (isinstance(repeats, int) and 1 <= repeats <= 100):
        raise ValueError(f"repeats must be an integer in [1, 100], got {repeats!r}")
    ids = list(ENV_IDS if env_ids is None else env_ids)
    unknown = [i for i in ids if i not in ENV_IDS]
    if unknown:
        raise ValueError(f"unknown env ids {unknown}; registered: {list(ENV_IDS)}")
    say = progress or (lambda *_: None)
    out = {}
    load0 = load_average()
    for env_id in ids:
        runs = [cold_start_once(env_id, source) for _ in range(repeats)]
        walls = sorted(r["wall_s"] for r in runs)
        cpus = sorted(r["cpu_s"] for r in runs)
        out[env_id] = dict(
            wall_s=walls[len(walls) // 2],
            cpu_s=cpus[len(cpus) // 2],
            wall_all=[r["wall_s"] for r in runs],
            cpu_all=[r["cpu_s"] for r in runs],
            built_tables=sorted({b for r in runs for b in r["built_tables"]}),
            cache_files=sorted({f for r in runs for f in r["cache_files"]}),
        )
        say(f"  {env_id}: wall {out[env_id]['wall_s']:.2f} s, cpu {out[env_id]['cpu_s']:.2f} s")
    meta = dict(
        repeats=repeats,
        cpus=cpu_count(),
        load_average_start=load0,
        load_average_end=load_average(),
        python=sys.version.split()[0],
        started=time.strftime("%Y-%m-%d %H:%M:%S"),
        source=None if source is None else str(source),
    )
    return {"meta": meta, "cold_start": out}


def format_table(result: dict) -> str:
    """Markdown table of a :func:`measure_cold_start` result."""
    rows = [
        "| id | wall [s] | CPU [s] | tables built |",
        "|---|---|---|---|",
    ]
    for env_id, r in result["cold_start"].items():
        built = "; ".join(b.split(" (")[0].removeprefix("softarm_env: building ") for b in r["built_tables"]) or "none"
        rows.append(f"| {env_id} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {built} |")
    m = result["meta"]
    rows.append("")
    rows.append(
        f"Median of {m['repeats']} fresh processes per id, empty cache; {m['cpus']} usable core(s), "
        f"load average {m['load_average_start']:.1f} -> {m['load_average_end']:.1f}."
    )
    return "\n".join(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m softarm_env.bench.cold_start", description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="fresh processes per id (default 3; the median counts)")
    parser.add_argument("--ids", nargs="+", default=None, help="env ids (default: every registered id)")
    parser.add_argument("--json", default=None, help="write the result as JSON to this path")
    parser.add_argument("--source", default=None, help="import softarm_env from this checkout (compare versions)")
    args = parser.parse_args(argv)
    if args.source is not None and not (pathlib.Path(args.source) / "softarm_env" / "__init__.py").is_file():
        parser.error(f"--source must be a checkout holding softarm_env/__init__.py, got {args.source!r}")
    result = measure_cold_start(args.ids, repeats=args.repeats, source=args.source)
    print(format_table(result))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

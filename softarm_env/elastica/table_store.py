r"""Storage of the deterministic tables the environments build: shipped with the package, else cached on disk.

A table is a set of float arrays computed by the package's own code from a few parameters (the
nodes of the sleeve's p_tr(alpha), the constants of the branch surface, the target directions of
the optimal arms). :func:`stored_table` returns it from, in this order:

1. the tables shipped in the package (``softarm_env/data/tables/``), which cover the parameters
   of the registered ids at their defaults, so that a fresh install never computes them;
2. the disk cache (``$SOFTARM_CACHE``, else ``$XDG_CACHE_HOME/softarm_env``, else
   ``~/.cache/softarm_env``), for any other parameters;
3. its computation, announced once on stderr (what is built and roughly how long it takes), then
   written to the disk cache.

A table's file name is ``<name>_<hash of its key>.npz``; the key (the table's name, the storage
format and the parameters, as canonical JSON) is stored in the file and compared on reading, so
a file of other parameters is never used. The arrays are stored as float64, exactly: a stored
table is bit for bit the one the code computes (tests/test_cold_start.py recomputes the shipped
ones).

Concurrency: the cache file is written to a temporary file in the same folder and renamed over
the final name (``os.replace``, atomic), so a reader sees either no file or a complete one. The
computation runs under an exclusive lock of ``<file>.lock`` (``fcntl.flock``, POSIX): a second
process that asks for the same table meanwhile (a vector env's workers, Ray workers on one node)
waits for the first one and reads its result instead of computing it again. Where no lock is
available (Windows) or the cache folder is not writable, the table is computed without one; the
atomic rename still keeps the file whole.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pathlib
import sys
import tempfile
import zipfile

import numpy as np

__all__ = [
    "stored_table",
    "read_shipped",
    "write_table",
    "table_key",
    "table_file_name",
    "cache_dir",
    "SHIPPED_DIR",
    "FORMAT",
]

#: Version of the storage layout, part of every key (a change makes the old files unused).
FORMAT = 1

#: The tables shipped in the package (package data ``softarm_env.data``).
SHIPPED_DIR = pathlib.Path(__file__).resolve().parents[1] / "data" / "tables"


def cache_dir() -> pathlib.Path:
    """The disk cache: ``$SOFTARM_CACHE``, else ``$XDG_CACHE_HOME/softarm_env``, else ``~/.cache/softarm_env``."""
    root = os.environ.get("SOFTARM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "softarm_env"
    )
    return pathlib.Path(root)


def table_key(name: str, params: dict) -> str:
    """Canonical JSON of the table's name, the storage format and its parameters (floats written exactly)."""
    if not name or not name.replace("_", "").isalnum():
        raise ValueError(f"table name must be a non-empty identifier of letters, digits and '_', got {name!r}")
    return json.dumps({"table": name, "format": FORMAT, "params": params}, sort_keys=True, allow_nan=False)


def table_file_name(name: str, params: dict) -> str:
    """``<name>_<first 16 hex digits of sha1(key)>.npz``."""
    return f"{name}_{hashlib.sha1(table_key(name, params).encode()).hexdigest()[:16]}.npz"


def _read(path: pathlib.Path, key: str):
    """The arrays stored at path under key, or None (no file, another key, or an unreadable file)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            if str(z["__key__"]) != key:
                return None
            return {k: z[k] for k in z.files if k != "__key__"}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):  # e.g. a truncated file: absent
        return None


def _write_atomic(path: pathlib.Path, key: str, arrays: dict) -> None:
    """Write the arrays to a temporary file beside path, then rename it over path (atomic on one file system)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would keep a shared cache from other users
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, __key__=np.array(key), **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def _exclusive(fh, waiting_note: str):
    """Hold an exclusive lock of the open file fh (blocking; says once on stderr when it has to wait)."""
    try:
        import fcntl
    except ImportError:  # no flock (Windows): no lock, the atomic rename keeps the file whole
        yield
        return
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(waiting_note, file=sys.stderr, flush=True)
        fcntl.flock(fh, fcntl.LOCK_EX)
    try:
        yield
    finally:
        fcntl.flock(fh, fcntl.LOCK_UN)


def _as_arrays(values: dict, name: str) -> dict:
    if not isinstance(values, dict) or not values:
        raise TypeError(f"the computation of table {name!r} must return a non-empty dict of arrays")
    out = {}
    for k, v in values.items():
        if k == "__key__" or not k.isidentifier():
            raise ValueError(f"table {name!r}: array names must be identifiers other than '__key__', got {k!r}")
        out[k] = np.asarray(v, dtype=np.float64)
    return out


def read_shipped(name: str):
    """The arrays of the shipped point set ``<name>.npz`` (its key: ``table_key(name, {})``), or None.

    A point set holds solved points keyed by their inputs, which are arrays of the file (the
    optimal arms by their phi), rather than one table keyed by its parameters.
    """
    return _read(SHIPPED_DIR / f"{name}.npz", table_key(name, {}))


def write_table(folder, name: str, params: dict | None, arrays: dict) -> pathlib.Path:
    """Write a table (``params`` a dict) or a point set (``params`` None) into folder, atomically; its path.

    What the package ships is written with it, into :data:`SHIPPED_DIR`.
    """
    folder = pathlib.Path(folder)
    if params is None:
        path, key = folder / f"{name}.npz", table_key(name, {})
    else:
        path, key = folder / table_file_name(name, params), table_key(name, params)
    folder.mkdir(parents=True, exist_ok=True)
    _write_atomic(path, key, _as_arrays(arrays, name))
    return path


def stored_table(name: str, params: dict, compute, what: str, duration: str) -> dict:
    """The arrays of table ``name`` at ``params``: shipped, else from the disk cache, else computed and cached.

    ``compute()`` returns a dict of float arrays (array name -> values); it runs only when neither
    the package nor the cache holds the table, after the one-line note
    ``softarm_env: building <what> (<duration>) ...`` on stderr, under the cache file's lock (see
    the module docstring). Returns a dict of float64 numpy arrays.
    """
    key = table_key(name, params)
    fname = table_file_name(name, params)
    found = _read(SHIPPED_DIR / fname, key)
    if found is not None:
        return found
    folder = cache_dir()
    path = folder / fname
    found = _read(path, key)
    if found is not None:
        return found
    note = f"softarm_env: building {what} ({duration})"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        lock_file = open(path.with_name(fname + ".lock"), "a")  # closed by the with below
    except OSError:  # the cache is not writable: compute, and keep the result in this process only
        print(f"{note}; the cache {folder} is not writable", file=sys.stderr, flush=True)
        return _as_arrays(compute(), name)
    with lock_file, _exclusive(lock_file, f"softarm_env: waiting for another process building {what}"):
        found = _read(path, key)  # written by the process that held the lock before this one
        if found is not None:
            return found
        print(f"{note}; cached in {path}", file=sys.stderr, flush=True)
        arrays = _as_arrays(compute(), name)
        with contextlib.suppress(OSError):  # a full disk loses the cache, not the table
            _write_atomic(path, key, arrays)
        return arrays

"""Sheared granular suspension engine (the model: docs/model.md; usage: README.md)."""
import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _cache_per_source_version() -> None:
    """Numba's cache checks only the file of the function it holds: a function compiled
    with another module's code inlined is reused after that module changes (a `git pull`,
    an edit), which can crash. So the compiled code goes into one directory per version of
    the engine's source (unless NUMBA_CACHE_DIR says where)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    digest = hashlib.sha1()
    for path in sorted(Path(__file__).parent.glob("*.py")):     # the kernels; analysis/ has none
        digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    numba.config.CACHE_DIR = str(base / "granular-shear" / "numba" / digest.hexdigest()[:16])


_cache_per_source_version()


def _start_thread_pool() -> None:
    """Start Numba's thread pool now. A cached function that calls a parallel one crashes
    when loaded from the cache into a process whose pool has not started yet
    (numba/numba#8578): here the FIRE relaxation, which builds lists in parallel."""
    import numba

    numba.get_num_threads()


_start_thread_pool()

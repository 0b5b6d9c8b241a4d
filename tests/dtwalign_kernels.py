"""objective-rating-metrics' DTW kernels (dtwalign), compiled with numba's on-disk cache.

objective-rating-metrics (VSI TU Graz's ISO/TS 18571 implementation, a dev dependency that
tests/criteria/test_comparison_iso18571.py runs as the independent reference) aligns signals
with dtwalign, whose two numba kernels are built without `cache=True`: every process compiles
them on its first rating, about 9 s of CPU. Here the same Python functions are compiled the same
way (nopython, no fastmath) but cached beside the engine's kernels (plumbing/kernel_cache.py's
root, folder tests.dtwalign/<key>), keyed by the content of the installed dtwalign package's
sources: every checkout and virtual environment with the same dtwalign loads them. The
algorithm and its figures are dtwalign's.

    with cached_kernels():        # dtwalign.dtw calls the cached kernels inside the block
        ...
    python -m tests.dtwalign_kernels   # compile them into the cache (tests/warm_caches.py does,
                                       # at low priority beside the engine's precompile)

Compiling them into the cache holds a file lock (compile_lock): a test process that needs the
kernels while the warm-up compiles them waits for its cache files (its core meanwhile free for
the warm-up) instead of compiling the same kernels a second time.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import importlib
import importlib.util
from collections.abc import Iterator
from pathlib import Path

from plumbing import kernel_cache

# dtwalign.dtw's names of the kernels -> their modules (the first part of a cache file's name)
KERNELS = {"_calc_cumsum_matrix_jit": "cost", "_backtrack_jit": "backtrack"}


@functools.cache
def package_dir() -> Path:
    """The installed dtwalign package's folder."""
    return Path(importlib.util.find_spec("dtwalign").origin).resolve().parent


@functools.cache
def cache_dir() -> Path:
    """Where the kernels' machine code is kept: the engine's kernel cache root, tests.dtwalign,
    a SHA-256 of every source file of the installed dtwalign package (relative path and bytes)."""
    package = package_dir()
    h = hashlib.sha256()
    for f in sorted(package.rglob("*.py")):
        h.update(f.relative_to(package).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return kernel_cache.cache_root() / "tests.dtwalign" / h.hexdigest()[:24]


class _PackageLocator(kernel_cache.KeyedLocator):
    """numba's cache locator for dtwalign's functions inside cached_kernels(): cache_dir(), its
    key the stamp (the package's content, wherever it is installed)."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != package_dir():
            return None
        self = cls(py_func, str(cache_dir()), cache_dir().name)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def is_cached() -> bool:
    """Whether every kernel has a cache index in cache_dir() (its machine code was written for
    some signature; numba itself checks the index against the source when it loads)."""
    return all(any(cache_dir().glob(f"{module}.{name}-*.nbi")) for name, module in KERNELS.items())


@contextlib.contextmanager
def cached_kernels() -> Iterator[None]:
    """dtwalign.dtw's kernels replaced, inside the block, by the same functions compiled with
    their machine code cached in cache_dir()."""
    import numba

    dtwalign_dtw = importlib.import_module("dtwalign.dtw")  # the module, not dtwalign.dtw()
    classes = kernel_cache.locator_classes()
    classes.insert(0, _PackageLocator)  # read once, when each locator is made
    try:
        cached = {name: numba.njit(cache=True)(getattr(dtwalign_dtw, name).py_func) for name in KERNELS}
    finally:
        classes.remove(_PackageLocator)
    real = {name: getattr(dtwalign_dtw, name) for name in KERNELS}
    try:
        for name, kernel in cached.items():
            setattr(dtwalign_dtw, name, kernel)
        yield
    finally:
        for name, kernel in real.items():
            setattr(dtwalign_dtw, name, kernel)


@contextlib.contextmanager
def compile_lock() -> Iterator[None]:
    """The cache's lock file held (an flock: released when the holder exits, also when it is
    killed)."""
    lock = cache_dir().with_name(cache_dir().name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def compile_into_cache() -> None:
    """One small rating by objective-rating-metrics with the cached kernels: they compile for the
    argument types its ratings pass (the tests' signals are float64 series, as here). Under
    compile_lock(); nothing to do when another process cached them meanwhile."""
    import numpy as np
    from objective_rating_metrics.rating import ISO18571

    with compile_lock():
        if is_cached():
            return
        t = np.arange(0.0, 0.15, 1e-4)
        with cached_kernels():
            ISO18571(np.column_stack((t, np.sin(20 * t))),
                     np.column_stack((t, 1.3 * np.sin(20 * t)))).overall_rating(-1)


if __name__ == "__main__":
    compile_into_cache()

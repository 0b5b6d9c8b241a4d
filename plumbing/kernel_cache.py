"""Where the engine's numba kernels keep their machine code: a cache keyed by the content of the
sources they are compiled from, shared by every checkout of the repository on the machine.

Every engine module with `@njit(cache=True)` kernels imports `njit` from here. Importing this
module puts `ContentLocator` first among numba's cache locators, so that a kernel of a file inside
this repository is cached in

    <root>/<module>/<key>/            e.g. ~/.cache/roadside-kernels/occupant.rhs/3fa1c0.../

where <key> is a SHA-256 of the module's source and of every repository file it imports at module
level, directly or through other imports (`dependencies`): the callees numba links into the
machine code and the module-level constants it freezes. numba's own locators key a kernel on its
own file and on the checkout's path, so a fresh clone, a second worktree or a branch switched
back recompiles everything (about 75 CPU-s) and a changed callee leaves a caller's code stale;
here the same sources load the same machine code wherever they are checked out, and any change
to a file a kernel depends on gives it a new key. numba itself still checks the rest (its
version, the Python version, the CPU and the argument types of each compiled signature).

<root>: $ROADSIDE_KERNEL_CACHE, else $NUMBA_CACHE_DIR (numba's own variable: an empty folder
there gives a cold compile, as numba's locator would), else $XDG_CACHE_HOME/roadside-kernels,
else ~/.cache/roadside-kernels. Each module keeps its KEEP_KEYS most recently written keys
(a full set of the engine's kernels is about 10 MB); `rm -rf ~/.cache/roadside-kernels` forgets
them all. Functions outside the repository (other libraries' kernels) keep numba's locators.

This module is the one place in plumbing/ that imports numba; the modules without kernels never
import it.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
import shutil
from pathlib import Path

from numba import njit  # noqa: F401  (re-exported: the engine's kernels are declared with it)
from numba.core import caching

ROOT = Path(__file__).resolve().parents[1]  # the repository
KEEP_KEYS = 8  # keys (source versions) kept per module
_KEY_CHARS = 24  # of the SHA-256 hex digest, in the folder's name


def cache_root() -> Path:
    """$ROADSIDE_KERNEL_CACHE, else $NUMBA_CACHE_DIR, else $XDG_CACHE_HOME/roadside-kernels,
    else ~/.cache/roadside-kernels."""
    for variable in ("ROADSIDE_KERNEL_CACHE", "NUMBA_CACHE_DIR"):
        if os.environ.get(variable):
            return Path(os.environ[variable])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "roadside-kernels"


def module_level(body: list[ast.stmt]):
    """The module-level statements (into if / try blocks, except `if TYPE_CHECKING:`): the
    globals compiled code can see."""
    for node in body:
        if isinstance(node, ast.If):
            if not (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"):
                yield from module_level(node.body + node.orelse)
        elif isinstance(node, ast.Try):
            yield from module_level(node.body + node.orelse + node.finalbody
                                    + [s for h in node.handlers for s in h.body])
        else:
            yield node


def parse(path: Path) -> ast.Module:
    return _parse(path, path.stat().st_mtime_ns)


@functools.cache
def _parse(path: Path, _mtime_ns: int) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def _module_file(root: Path, dotted: str) -> Path | None:
    base = root.joinpath(*dotted.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate.resolve()
    return None


def _imported_files(root: Path, path: Path) -> frozenset[Path]:
    """Files under root that `path` imports at module level (absolute imports)."""
    return _imports(root, path, path.stat().st_mtime_ns)


@functools.cache
def _imports(root: Path, path: Path, _mtime_ns: int) -> frozenset[Path]:
    out = set()
    for node in module_level(parse(path).body):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        out.update(f for f in (_module_file(root, n) for n in names) if f is not None)
    return frozenset(out)


SELF = Path("plumbing", "kernel_cache.py")  # this file: it compiles nothing into a kernel


def dependencies(path: Path, root: Path = ROOT) -> list[Path]:
    """Every file under root (the repository) that `path` imports at module level, directly or
    through other imports (not itself, nor this module, which every kernel module imports for
    its `njit` and which puts nothing into the machine code)."""
    path, root = path.resolve(), root.resolve()
    seen, todo = {root / SELF}, [path]
    while todo:
        for dep in _imported_files(root, todo.pop()):
            if dep not in seen and dep != path:
                seen.add(dep)
                todo.append(dep)
    return sorted(seen - {root / SELF})


def source_key(path: Path, root: Path = ROOT) -> str:
    """SHA-256 (hex) of the file and of every repository file it depends on (`dependencies`):
    each file's path relative to root and its bytes, in path order."""
    path, root = path.resolve(), root.resolve()
    files = [path, *dependencies(path, root)]
    return _key(tuple((f, f.stat().st_mtime_ns, f.stat().st_size) for f in files), root)


@functools.cache
def _key(stamped: tuple[tuple[Path, int, int], ...], root: Path) -> str:
    h = hashlib.sha256()
    for f, _mtime_ns, _size in stamped:
        h.update(f.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def module_name(path: Path, root: Path = ROOT) -> str:
    """occupant/rhs.py -> "occupant.rhs"."""
    return ".".join(path.resolve().relative_to(root.resolve()).with_suffix("").parts)


def prune(module_dir: Path, keep: int = KEEP_KEYS) -> list[Path]:
    """Remove all but the `keep` most recently written key folders of one module; returns the
    folders removed."""
    try:
        keys = sorted((d for d in module_dir.iterdir() if d.is_dir()),
                      key=lambda d: d.stat().st_mtime_ns, reverse=True)
    except OSError:
        return []
    removed = []
    for old in keys[keep:]:
        shutil.rmtree(old, ignore_errors=True)
        removed.append(old)
    return removed


class ContentLocator(caching._CacheLocator):
    """numba's cache locator for the functions of the repository's files: the folder and the
    freshness stamp are the source key of the function's file (`source_key`)."""

    def __init__(self, py_func, py_file):
        path = Path(py_file).resolve()
        self._py_file = str(path)
        self._lineno = py_func.__code__.co_firstlineno
        self._stamp = source_key(path)
        self._module_dir = cache_root() / module_name(path)
        self._cache_path = str(self._module_dir / self._stamp[:_KEY_CHARS])

    def ensure_cache_path(self):
        new = not os.path.isdir(self._cache_path)
        super().ensure_cache_path()
        if new:
            prune(self._module_dir)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        path = Path(py_file)
        if not path.is_file() or not path.resolve().is_relative_to(ROOT):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:  # not writable: numba's next locator decides
            return None
        return self


def install() -> None:
    """ContentLocator first among numba's cache locators (once a process)."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    if ContentLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, ContentLocator)


install()

"""Where the engine's numba kernels keep their machine code: a cache keyed by the content of the
sources they are compiled from, shared by every checkout of the repository on the machine.

Every engine module with `@njit(cache=True)` kernels imports `njit` from here. Importing this
module puts `ContentLocator` first among numba's cache locators, so that a kernel of a file inside
this repository is cached in

    <root>/<module>/<key>/            e.g. ~/.cache/roadside-kernels/occupant.rhs/3fa1c0.../

where <key> is a SHA-256 of the module's source and of every repository file it imports,
directly or through other imports (`dependencies`): the callees numba links into the machine
code and the module-level constants it freezes. An import counts wherever it stands (in a
function, a class, a `with` block; not under `if TYPE_CHECKING:`), relative or absolute, with
the `__init__.py` of every package it runs: over-counting recompiles, under-counting would load
stale code. What the key cannot see is a global read at import from a data file or the
environment: the engine's kernel modules read none (tests/plumbing/test_kernel_cache.py checks
them and every file their keys cover). numba's own locators key a kernel on its
own file and on the checkout's path, so a fresh clone, a second worktree or a branch switched
back recompiles everything (about 75 CPU-s) and a changed callee leaves a caller's code stale;
here the same sources load the same machine code wherever they are checked out, and any change
to a file a kernel depends on gives it a new key. numba itself still checks the rest (its
version, the Python version, the CPU and the argument types of each compiled signature).

<root>: $ROADSIDE_KERNEL_CACHE, else $NUMBA_CACHE_DIR (numba's own variable: an empty folder
there gives a cold compile, as numba's locator would), else $XDG_CACHE_HOME/roadside-kernels,
else ~/.cache/roadside-kernels. Each module keeps its KEEP_KEYS most recently used keys (written
into, or imported by a process: `prune`), and every key used in the last IN_USE_S seconds (a
full set of the engine's kernels is about 10 MB); `rm -rf ~/.cache/roadside-kernels` forgets
them all. Functions outside the repository (other libraries' kernels) keep numba's locators, as
does every kernel when the root cannot be made or a dependency cannot be read.

Two processes may compile or prune one module's folder at once: numba writes each file through
a temporary name and a rename, saves into one key folder are serialised by a file lock
(`_saved_under_lock`), and a data file gone between reading the index and loading it (pruned,
deleted) or an index that cannot be read is compiled again, not an error.

This module is the one place in plumbing/ that imports numba; the modules without kernels never
import it.
"""

from __future__ import annotations

import ast
import contextlib
import fcntl
import functools
import hashlib
import os
import pickle
import shutil
import time
from pathlib import Path

from numba import njit  # noqa: F401  (re-exported: the engine's kernels are declared with it)
from numba.core import caching

ROOT = Path(__file__).resolve().parents[1]  # the repository
KEEP_KEYS = 8  # keys (source versions) kept per module
IN_USE_S = 3600.0  # a key folder used this recently is never pruned
_KEY_CHARS = 24  # of the SHA-256 hex digest, in the folder's name


def cache_root() -> Path:
    """$ROADSIDE_KERNEL_CACHE, else $NUMBA_CACHE_DIR, else $XDG_CACHE_HOME/roadside-kernels,
    else ~/.cache/roadside-kernels."""
    for variable in ("ROADSIDE_KERNEL_CACHE", "NUMBA_CACHE_DIR"):
        if os.environ.get(variable):
            return Path(os.environ[variable]).expanduser().absolute()  # not the cwd's
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "roadside-kernels"


def module_level(body: list[ast.stmt]):
    """The module-level statements (into if / try blocks, except `if TYPE_CHECKING:`): the
    globals compiled code can see."""
    for node in body:
        if isinstance(node, ast.If):
            if not _is_type_checking(node.test):
                yield from module_level(node.body + node.orelse)
        elif isinstance(node, ast.Try):
            yield from module_level(node.body + node.orelse + node.finalbody
                                    + [s for h in node.handlers for s in h.body])
        else:
            yield node


def _is_type_checking(test: ast.expr) -> bool:
    """`TYPE_CHECKING` or `typing.TYPE_CHECKING`: a block the interpreter never runs."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def import_statements(body: list[ast.stmt]):
    """Every import statement of the statements, at any depth (functions, classes, `with`
    blocks included: a function run at import time can set a global, and an import anywhere
    can register numba overloads), except those of `if TYPE_CHECKING:` blocks."""
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.If) and _is_type_checking(node.test):
            yield from import_statements(node.orelse)
        else:
            for field in ("body", "orelse", "finalbody"):
                yield from import_statements(getattr(node, field, None) or [])
            for block in (*getattr(node, "handlers", ()), *getattr(node, "cases", ())):
                yield from import_statements(block.body)


# A file whose inode changed (ctime) less than this long ago may change again within the same
# tick of the file system's clock, keeping its mtime and size: its digest is then computed
# from its bytes rather than taken from this process's memo.
_RACY_NS = 2 * 10**9


def _stamp(path: Path) -> tuple[tuple[int, int, int, int], bool]:
    """(mtime ns, ctime ns, size, inode) of the file, and whether it changed too recently for
    that stamp to vouch for its content."""
    st = path.stat()
    stamp = (st.st_mtime_ns, st.st_ctime_ns, st.st_size, st.st_ino)
    return stamp, time.time_ns() - st.st_ctime_ns < _RACY_NS


@functools.cache
def _digest_by_stamp(path: Path, _stamp: tuple) -> bytes:
    return hashlib.sha256(path.read_bytes()).digest()


def digest(path: Path) -> bytes:
    """SHA-256 of the file's bytes: memoised by its stat stamp, read afresh while racy."""
    stamp, racy = _stamp(path)
    if racy:
        return hashlib.sha256(path.read_bytes()).digest()
    return _digest_by_stamp(path, stamp)


_PARSED: dict[tuple[Path, bytes], ast.Module] = {}  # (file, digest of its bytes) -> tree


def _parse_digest(path: Path) -> tuple[ast.Module, bytes]:
    """The file's syntax tree and the digest of the bytes it was parsed from."""
    known = digest(path)
    tree = _PARSED.get((path, known))
    if tree is not None:
        return tree, known
    data = path.read_bytes()
    # bytes: the parser honours a coding declaration, as the interpreter does
    tree = ast.parse(data, filename=str(path))
    parsed = hashlib.sha256(data).digest()
    _PARSED[(path, parsed)] = tree
    return tree, parsed


def parse(path: Path) -> ast.Module:
    return _parse_digest(path)[0]


def _module_file(root: Path, dotted: str) -> Path | None:
    """The file of module `dotted` under root (a.b: a/b.py or a/b/__init__.py), or None;
    remembered while the folder holding it is unchanged (a file added or removed there changes
    the folder's mtime)."""
    base = root.joinpath(*dotted.split("."))
    try:
        folder_ns = base.parent.stat().st_mtime_ns
    except OSError:
        return None
    return _module_file_in(base, folder_ns)


@functools.cache
def _module_file_in(base: Path, _folder_mtime_ns: int) -> Path | None:
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate  # not resolved: a symlink inside root keeps its name under root
    return None


def _with_packages(root: Path, dotted: str) -> list[Path]:
    """The file of module `dotted` and the `__init__.py` of each package above it (importing
    a.b.c runs a, a.b and a.b.c; `import a.b` binds the name a)."""
    parts = dotted.split(".")
    found = (_module_file(root, ".".join(parts[:i])) for i in range(1, len(parts) + 1))
    return [f for f in found if f is not None]


def _package(root: Path, path: Path) -> list[str]:
    """The package of a file under root, as its dotted parts (a/b/c.py and a/b/__init__.py:
    ["a", "b"])."""
    return list(path.relative_to(root).parent.parts)


_IMPORTED: dict[tuple[Path, Path, bytes], frozenset[Path]] = {}  # (root, file, digest) -> files


def _imported_files(root: Path, path: Path) -> frozenset[Path]:
    """Files under root that `path` imports anywhere in its text (`import_statements`),
    absolute and relative imports, with the packages above each."""
    known = _IMPORTED.get((root, path, digest(path)))
    if known is not None:
        return known
    tree, parsed = _parse_digest(path)
    found = _IMPORTED[(root, path, parsed)] = _imports(root, path, tree)
    return found


def _imports(root: Path, path: Path, tree: ast.Module) -> frozenset[Path]:
    out = set()
    for node in import_statements(tree.body):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                if not path.is_relative_to(root):
                    continue  # a file outside root: no package here to resolve it against
                package = _package(root, path)
                if node.level - 1 > len(package):
                    continue  # beyond the top package: the import fails at run time
                base = package[:len(package) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if not module:
                names = [a.name for a in node.names]
            else:
                names = [module] + [f"{module}.{a.name}" for a in node.names]
        else:
            names = [a.name for a in node.names]
        for name in names:
            out.update(_with_packages(root, name))
    return frozenset(out)


SELF = Path("plumbing", "kernel_cache.py")  # this file: it compiles nothing into a kernel


def dependencies(path: Path, root: Path = ROOT) -> list[Path]:
    """Every file under root (the repository) that `path` imports (`import_statements`),
    directly or through other imports, and the `__init__.py` of the packages above `path` and
    above each of those (not `path` itself, nor this module, which every kernel module imports
    for its `njit` and which puts nothing into the machine code)."""
    path, root = path.resolve(), root.resolve()
    seen = {root / SELF}
    todo = [path]
    if path.is_relative_to(root):
        above = _with_packages(root, module_name(path, root))
        todo += [p for p in above if p != path]
        seen.update(todo[1:])
    while todo:
        for dep in _imported_files(root, todo.pop()):
            if dep not in seen and dep != path:
                seen.add(dep)
                todo.append(dep)
    return sorted(seen - {root / SELF, path})


# (file, root) -> (the stat stamps of the files its key covers, the key): a module's kernels
# share one key, worked out once a process while none of those files changes
_KEYS: dict[tuple[Path, Path], tuple[tuple[tuple[Path, tuple], ...], str]] = {}


def source_key(path: Path, root: Path = ROOT) -> str:
    """SHA-256 (hex) of the file and of every repository file it depends on (`dependencies`):
    each file's path relative to root and the SHA-256 of its bytes, in path order."""
    path, root = path.resolve(), root.resolve()
    known = _KEYS.get((path, root))
    if known is not None and all(_stamp(f) == (stamp, False) for f, stamp in known[0]):
        return known[1]
    files = [path, *dependencies(path, root)]
    h = hashlib.sha256()
    for f in files:
        name = f.relative_to(root) if f.is_relative_to(root) else f
        h.update(name.as_posix().encode())
        h.update(b"\0")
        h.update(digest(f))
    key = h.hexdigest()
    stamps = [(f, _stamp(f)) for f in files]
    if not any(racy for _, (_, racy) in stamps):  # a file changed just now may change again
        _KEYS[(path, root)] = (tuple((f, stamp) for f, (stamp, _) in stamps), key)
    return key


def module_name(path: Path, root: Path = ROOT) -> str:
    """occupant/rhs.py -> "occupant.rhs"."""
    return ".".join(path.resolve().relative_to(root.resolve()).with_suffix("").parts)


def prune(module_dir: Path, keep: int = KEEP_KEYS, grace_s: float = IN_USE_S) -> list[Path]:
    """Remove all but the `keep` most recently used key folders of one module (a folder's
    mtime: written, or touched by a process that imports its kernels), and none used in the
    last `grace_s` seconds (a process may be about to write into it); returns the folders
    removed."""
    try:
        keys = sorted(((d.stat().st_mtime_ns, d) for d in module_dir.iterdir() if d.is_dir()),
                      reverse=True)
    except OSError:
        return []
    recent = time.time_ns() - grace_s * 1e9
    removed = []
    for mtime_ns, old in keys[keep:]:
        if mtime_ns > recent:
            continue
        shutil.rmtree(old, ignore_errors=True)
        removed.append(old)
    return removed


class KeyedLocator(caching._CacheLocator):
    """A numba cache locator whose folder and freshness stamp are given (a content key), the
    function told apart from others of its file by its first line."""

    def __init__(self, py_func, cache_path: str, stamp: str):
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = cache_path
        self._stamp = stamp

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)


class ContentLocator(KeyedLocator):
    """numba's cache locator for the functions of the repository's files: the folder and the
    freshness stamp are the source key of the function's file (`source_key`)."""

    def __init__(self, py_func, py_file):
        path = Path(py_file).resolve()
        self._py_file = str(path)
        stamp = source_key(path)
        self._module_dir = cache_root() / module_name(path)
        super().__init__(py_func, str(self._module_dir / stamp[:_KEY_CHARS]), stamp)

    def ensure_cache_path(self):
        new = not os.path.isdir(self._cache_path)
        super().ensure_cache_path()
        if new:
            prune(self._module_dir)

    @classmethod
    def from_function(cls, py_func, py_file):
        path = Path(py_file)
        if not path.is_file() or not path.resolve().is_relative_to(ROOT):
            return None
        try:
            self = cls(py_func, py_file)
            self.ensure_cache_path()
        except (OSError, RuntimeError, SyntaxError, ValueError):
            # no cache folder to write (not writable, no home directory) or a dependency that
            # cannot be read or parsed: numba's next locator decides
            return None
        with contextlib.suppress(OSError):  # in use: the last a prune removes
            os.utime(self._cache_path)
        _OURS.add(self._cache_path)
        return self


_OURS: set[str] = set()  # the key folders ContentLocator gives numba, this process


def _saved_under_lock(save):
    """numba's `IndexDataCacheFile.save` (read the index, write it with the new signature's
    data file name, write that data file) holding an exclusive lock on `<index>.lock`, in the
    key folders of this module: without it two processes saving different signatures of one
    kernel at once can both take data file 1, leaving the index naming one signature and the
    file holding the other's code (a key folder is shared by every checkout of the same
    sources). Other caches save as numba does."""

    @functools.wraps(save)
    def locked(self, key, data):
        if self._cache_path not in _OURS:
            return save(self, key, data)
        with open(self._index_path + ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            return save(self, key, data)

    locked.unlocked = save
    return locked


_UNREADABLE = (EOFError, pickle.UnpicklingError, ValueError, TypeError, AttributeError)


def _unreadable_as_missing(load, missing):
    """numba's `IndexDataCacheFile._load_index` or `load`, a file it cannot read (truncated, not
    a pickle: no write of numba's leaves one, a disk or a hand can) counting as missing
    (`missing`: an empty index, no data) in this module's key folders: the kernel is compiled
    and the file written afresh instead of every run failing on it."""

    @functools.wraps(load)
    def tolerant(self, *args):
        if self._cache_path not in _OURS:
            return load(self, *args)
        try:
            return load(self, *args)
        except _UNREADABLE:
            return missing()

    tolerant.strict = load
    return tolerant


def locator_classes() -> list:
    """numba's list of cache locator classes, tried in order for each cached function (the list
    itself: inserting into it changes what numba tries)."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    return impl._locator_classes


def install() -> None:
    """ContentLocator first among numba's cache locators, its folders' saves locked and their
    unreadable files read as missing (once a process)."""
    classes = locator_classes()
    if ContentLocator not in classes:
        classes.insert(0, ContentLocator)
    files = caching.IndexDataCacheFile
    if not hasattr(files.save, "unlocked"):
        files.save = _saved_under_lock(files.save)
    if not hasattr(files._load_index, "strict"):
        files._load_index = _unreadable_as_missing(files._load_index, dict)
    if not hasattr(files.load, "strict"):
        files.load = _unreadable_as_missing(files.load, lambda: None)


install()

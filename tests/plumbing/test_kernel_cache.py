"""plumbing/kernel_cache.py: the engine's numba kernels cached by the content of their sources,
so that two checkouts of the same sources share machine code and a changed callee or constant
recompiles its callers (and only them)."""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from plumbing import kernel_cache
from tests.conftest import ROOT

LEAF = "from plumbing.kernel_cache import njit\n\n\n@njit(cache=True)\ndef f(x):\n    return x + 1.0\n"
CALLER = ("from pkg.consts import K\nfrom pkg.leaf import f\nfrom plumbing.kernel_cache import njit\n\n\n"
          "@njit(cache=True)\ndef g(x):\n    return f(x) + K\n")
OTHER = "X = 1\n"


def checkout(where: Path) -> Path:
    """A small repository: this plumbing package and a package `pkg` of two kernels (g calls f
    and reads the constant K of consts.py) and an unrelated module."""
    (where / "plumbing").mkdir(parents=True)
    for name in ("__init__.py", "kernel_cache.py"):
        shutil.copy(ROOT / "plumbing" / name, where / "plumbing" / name)
    pkg = where / "pkg"
    pkg.mkdir()
    for name, text in {"__init__.py": "", "consts.py": "K = 1.0\n", "leaf.py": LEAF,
                       "caller.py": CALLER, "other.py": OTHER}.items():
        (pkg / name).write_text(text)
    return where


def deps(where: Path, name: str) -> set[str]:
    """The dependencies of checkout file `name`, relative to the checkout."""
    return {p.relative_to(where).as_posix() for p in kernel_cache.dependencies(where / name, where)}


def test_the_key_follows_the_content_of_the_file_and_its_imports_not_its_place(tmp_path):
    a, b = checkout(tmp_path / "a"), checkout(tmp_path / "b")
    key = kernel_cache.source_key(a / "pkg" / "caller.py", a)
    assert key == kernel_cache.source_key(b / "pkg" / "caller.py", b)  # another checkout
    assert deps(a, "pkg/caller.py") == {"pkg/__init__.py", "pkg/consts.py", "pkg/leaf.py",
                                         "plumbing/__init__.py"}
    (b / "pkg" / "other.py").write_text("X = 2\n")  # not imported by caller.py
    assert kernel_cache.source_key(b / "pkg" / "caller.py", b) == key
    with open(b / "plumbing" / "kernel_cache.py", "a") as fh:  # where njit comes from
        fh.write("# a comment\n")
    assert kernel_cache.source_key(b / "pkg" / "caller.py", b) == key
    (b / "pkg" / "consts.py").write_text("K = 2.0\n")  # a constant compiled into g
    assert kernel_cache.source_key(b / "pkg" / "caller.py", b) != key
    assert kernel_cache.source_key(b / "pkg" / "leaf.py", b) == kernel_cache.source_key(
        a / "pkg" / "leaf.py", a)  # leaf does not import consts
    assert kernel_cache.module_name(a / "pkg" / "caller.py", a) == "pkg.caller"


def test_prune_keeps_the_most_recent_keys(tmp_path):
    for i in range(5):
        (tmp_path / f"k{i}").mkdir()
        os.utime(tmp_path / f"k{i}", ns=(i * 10**9, i * 10**9))
    removed = kernel_cache.prune(tmp_path, keep=3)
    assert sorted(p.name for p in removed) == ["k0", "k1"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k2", "k3", "k4"]


RUN = ("import json\nfrom pkg.caller import g\nfrom pkg.leaf import f\n"
       "value = g(1.0) + 0.0 * f(1.0)\n"
       "print(json.dumps({'value': value, 'f_hits': sum(f.stats.cache_hits.values()),"
       " 'g_hits': sum(g.stats.cache_hits.values()),"
       " 'g_dir': g._cache._cache_path}))\n")


def _env(where: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env.update(ROADSIDE_KERNEL_CACHE=str(cache), PYTHONPATH=str(where))
    return env


def run(where: Path, cache: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", RUN], cwd=where, env=_env(where, cache),
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.splitlines()[-1])


@pytest.mark.slow
def test_a_second_checkout_loads_the_first_ones_machine_code_until_a_callee_changes(tmp_path):
    """Fresh interpreters: checkout a compiles g and f; checkout b (same sources elsewhere)
    loads both from the cache; once b's constant changes, b's g is compiled again (with the
    new constant) while f still loads."""
    cache = tmp_path / "cache"
    a, b = checkout(tmp_path / "a"), checkout(tmp_path / "b")
    first = run(a, cache)
    assert (first["value"], first["f_hits"], first["g_hits"]) == (3.0, 0, 0)
    assert Path(first["g_dir"]).parent == cache / "pkg.caller"
    second = run(b, cache)
    assert (second["value"], second["f_hits"], second["g_hits"]) == (3.0, 1, 1)
    assert second["g_dir"] == first["g_dir"]
    (b / "pkg" / "consts.py").write_text("K = 2.0\n")
    third = run(b, cache)
    assert (third["value"], third["f_hits"], third["g_hits"]) == (4.0, 1, 0)
    assert third["g_dir"] != first["g_dir"]
    assert sorted(p.name for p in (cache / "pkg.caller").iterdir()) == sorted(
        [Path(first["g_dir"]).name, Path(third["g_dir"]).name])


def test_the_engine_s_kernels_are_declared_with_the_content_keyed_njit():
    """Every engine module that compiles numba kernels with an on-disk cache takes `njit` from
    plumbing.kernel_cache (a module importing numba's own would cache by numba's locators when
    it is the first kernel module a process imports)."""
    offenders = []
    for package in ("plumbing", "criteria", "vehicle", "occupant", "pipeline"):
        for path in sorted((ROOT / package).rglob("*.py")):
            text = path.read_text(encoding="utf-8")
            if ("cache=True" in text and "from numba import njit" in text
                    and path != ROOT / "plumbing" / "kernel_cache.py"):
                offenders.append(str(path.relative_to(ROOT)))
    assert offenders == []
    from occupant.integrate import integrate_dopri

    assert isinstance(integrate_dopri._cache._impl.locator, kernel_cache.ContentLocator)


def write(where: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (where / name).parent.mkdir(parents=True, exist_ok=True)
        (where / name).write_text(text, encoding="utf-8")


def test_imports_inside_functions_and_with_blocks_are_dependencies(tmp_path):
    """A global set at import time by a function that imports its value, or by an import in a
    `with` block, is frozen into the kernel as surely as a module-level import's."""
    a = checkout(tmp_path / "a")
    write(a, {"pkg/table.py": "K = 1.0\n", "pkg/guarded.py": "G = 1.0\n",
              "pkg/hints.py": "H = 1\n", "pkg/lazy.py": (
                  "import contextlib\nfrom typing import TYPE_CHECKING\n"
                  "from plumbing.kernel_cache import njit\n\n"
                  "if TYPE_CHECKING:\n    import pkg.hints\n\n\n"
                  "def _k():\n    from pkg.table import K\n    return K\n\n\n"
                  "K = _k()\nwith contextlib.suppress(ImportError):\n"
                  "    from pkg.guarded import G\n\n\n"
                  "@njit(cache=True)\ndef h(x):\n    return x * K * G\n")})
    assert {"pkg/table.py", "pkg/guarded.py"} <= deps(a, "pkg/lazy.py")
    assert "pkg/hints.py" not in deps(a, "pkg/lazy.py")  # never run
    key = kernel_cache.source_key(a / "pkg" / "lazy.py", a)
    (a / "pkg" / "table.py").write_text("K = 2.0\n")
    assert kernel_cache.source_key(a / "pkg" / "lazy.py", a) != key


def test_relative_imports_packages_above_and_re_exports_are_dependencies(tmp_path):
    """`from .x import y`, `from .. import z`, the `__init__.py` of every package an import
    runs (`import pkg.sub.impl` binds `pkg`: a kernel can read pkg.X) and a package's
    re-export of a submodule's function."""
    a = checkout(tmp_path / "a")
    write(a, {"pkg/sub/__init__.py": "from .impl import f2\n",
              "pkg/sub/impl.py": "from .. import consts\n\n\ndef f2(x):\n    return x\n",
              "pkg/rel.py": "from . import leaf\nfrom .consts import K\n",
              "pkg/reexport.py": "from pkg.sub import f2\n",
              "pkg/dotted.py": "import pkg.sub.impl as m\n"})
    assert {"pkg/consts.py", "pkg/leaf.py", "pkg/__init__.py"} <= deps(a, "pkg/rel.py")
    assert {"pkg/sub/__init__.py", "pkg/sub/impl.py", "pkg/consts.py"} <= deps(a, "pkg/reexport.py")
    assert {"pkg/__init__.py", "pkg/sub/__init__.py", "pkg/sub/impl.py"} <= deps(a, "pkg/dotted.py")
    assert "pkg/__init__.py" in deps(a, "pkg/leaf.py")  # the package above the kernel's own file
    key = kernel_cache.source_key(a / "pkg" / "dotted.py", a)
    (a / "pkg" / "__init__.py").write_text("X = 2.0\n")
    assert kernel_cache.source_key(a / "pkg" / "dotted.py", a) != key


def test_a_rewrite_within_one_tick_of_the_clock_changes_the_key(tmp_path):
    """A same-size rewrite that keeps the file's mtime (two writes in one tick of the file
    system's clock, simulated by restoring the mtime) is still read afresh."""
    a = checkout(tmp_path / "a")
    consts = a / "pkg" / "consts.py"
    key = kernel_cache.source_key(a / "pkg" / "caller.py", a)
    before = consts.stat()
    consts.write_text("K = 2.0\n")  # same size
    os.utime(consts, ns=(before.st_atime_ns, before.st_mtime_ns))
    assert (consts.stat().st_mtime_ns, consts.stat().st_size) == (before.st_mtime_ns, before.st_size)
    assert kernel_cache.source_key(a / "pkg" / "caller.py", a) != key
    assert kernel_cache.parse(consts).body[0].value.value == 2.0


def test_symlinks_spaces_and_other_encodings_key_as_their_content(tmp_path):
    """The checkout reached through a symlink, under a folder with a space in its name; a
    dependency in Latin-1 with its coding declaration; a dependency that is a symlink to a
    file outside the checkout (keyed by its content, under its name in the checkout)."""
    a = checkout(tmp_path / "real dir" / "a")
    link = tmp_path / "link to a"
    link.symlink_to(a)
    key = kernel_cache.source_key(a / "pkg" / "caller.py", a)
    assert kernel_cache.source_key(link / "pkg" / "caller.py", link) == key
    assert kernel_cache.module_name(link / "pkg" / "caller.py", link) == "pkg.caller"
    (a / "pkg" / "consts.py").write_bytes(b"# -*- coding: latin-1 -*-\n# \xe9\nK = 1.0\n")
    assert kernel_cache.source_key(a / "pkg" / "caller.py", a) != key
    outside = tmp_path / "outside.py"
    outside.write_text("K = 3.0\n")
    (a / "pkg" / "consts.py").unlink()
    (a / "pkg" / "consts.py").symlink_to(outside)
    linked = kernel_cache.source_key(a / "pkg" / "caller.py", a)
    assert "pkg/consts.py" in deps(a, "pkg/caller.py")
    outside.write_text("K = 4.0\n")
    assert kernel_cache.source_key(a / "pkg" / "caller.py", a) != linked


def _locator(monkeypatch, **env):
    for variable in ("ROADSIDE_KERNEL_CACHE", "NUMBA_CACHE_DIR", "XDG_CACHE_HOME"):
        monkeypatch.delenv(variable, raising=False)
    for variable, value in env.items():
        monkeypatch.setenv(variable, value)
    kernel = ROOT / "criteria" / "biquad.py"  # any engine kernel module: only its key is read
    return kernel_cache.ContentLocator.from_function(test_the_root_follows_the_environment,
                                                     str(kernel))


def test_the_root_follows_the_environment(tmp_path, monkeypatch):
    """$ROADSIDE_KERNEL_CACHE, then $NUMBA_CACHE_DIR, then $XDG_CACHE_HOME: the key folders
    are made there (a relative folder: under the current directory)."""
    for env, root in (({"ROADSIDE_KERNEL_CACHE": str(tmp_path / "r k"),
                        "NUMBA_CACHE_DIR": str(tmp_path / "n")}, tmp_path / "r k"),
                      ({"NUMBA_CACHE_DIR": str(tmp_path / "n")}, tmp_path / "n"),
                      ({"XDG_CACHE_HOME": str(tmp_path / "x")}, tmp_path / "x" / "roadside-kernels")):
        locator = _locator(monkeypatch, **env)
        assert Path(locator.get_cache_path()).parent == root / "criteria.biquad"
        assert Path(locator.get_cache_path()).is_dir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("ROADSIDE_KERNEL_CACHE", "relative")
    assert kernel_cache.cache_root() == tmp_path / "relative"  # fixed at the cwd of its reading


def test_a_cache_root_that_cannot_be_made_leaves_the_kernel_to_numba_s_locators(tmp_path,
                                                                             monkeypatch):
    """A root under a file (as a read-only or missing home gives: the folder cannot be made;
    the tests run as root, for whom permission bits do not stop a write) and a home directory
    that cannot be determined: the locator declines, numba's next locator caches the kernel."""
    (tmp_path / "a file").write_text("")
    assert _locator(monkeypatch, ROADSIDE_KERNEL_CACHE=str(tmp_path / "a file" / "cache")) is None

    def no_home():
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(Path, "home", staticmethod(no_home))
    assert _locator(monkeypatch) is None


# What a module can read at import time that is no Python import: a file (a TOML or JSON
# table turned into a constant) or the environment. Numba freezes such a global into the
# machine code, and the key (the sources' bytes) does not see it change.
IMPORT_TIME_READS = {"open", "read_text", "read_bytes", "load", "loads", "loadtxt",
                     "genfromtxt", "fromfile", "getenv", "environ", "urlopen", "glob", "iterdir"}


def _outside_functions(node: ast.AST):
    """The node and its descendants, but for the bodies of functions and lambdas."""
    yield node
    for child in ast.iter_child_nodes(node):
        if not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            yield from _outside_functions(child)


def import_time_reads(path: Path, root: Path) -> list[str]:
    """"file:line name" of each read (IMPORT_TIME_READS) in the statements a module runs at
    import: its module-level code and class bodies, and the bodies of its own functions that
    code calls."""
    tree = kernel_cache.parse(path)
    local = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    todo = [s for s in kernel_cache.module_level(tree.body)
            if not isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef))]
    found, followed = [], set()
    while todo:
        node = todo.pop()
        for sub in _outside_functions(node) if node not in local.values() else ast.walk(node):
            name = sub.attr if isinstance(sub, ast.Attribute) else getattr(sub, "id", None)
            if name in IMPORT_TIME_READS:
                found.append(f"{path.relative_to(root).as_posix()}:{sub.lineno} {name}")
            if isinstance(sub, ast.Name) and sub.id in local and sub.id not in followed:
                followed.add(sub.id)
                todo.append(local[sub.id])
    return found


def kernel_files(root: Path) -> list[Path]:
    """The kernel modules under root (those declaring kernels with this njit) and every file
    their keys cover."""
    modules = [p for package in ("criteria", "vehicle", "occupant", "pipeline", "plumbing", "pkg")
               if (root / package).is_dir() for p in sorted((root / package).rglob("*.py"))
               if "from plumbing.kernel_cache import njit" in p.read_text(encoding="utf-8")]
    return sorted({f for m in modules for f in [m, *kernel_cache.dependencies(m, root)]})


def test_no_engine_module_extends_numba():
    """An `@overload`, `@intrinsic` or `register_jitable` registered by a module a kernel's
    file does not import changes its machine code outside its key: the engine has none."""
    offenders = [str(p.relative_to(ROOT)) for package in ("criteria", "vehicle", "occupant",
                                                          "pipeline", "plumbing")
                 for p in sorted((ROOT / package).rglob("*.py"))
                 if any(word in p.read_text(encoding="utf-8")
                        for word in ("numba.extending", "numba.core.extending", "register_jitable",
                                     "generated_jit"))]
    assert offenders == []


def test_no_kernel_reads_a_file_or_the_environment_at_import(tmp_path):
    """The key does not cover a constant read at import from a data file or the environment:
    no engine kernel module, nor any file its key covers, reads one (a planted one is found)."""
    a = checkout(tmp_path / "a")
    write(a, {"pkg/consts.py": "import json\nfrom pathlib import Path\n\n\ndef _table():\n"
                               "    return json.loads(Path('k.json').read_text())\n\n\n"
                               "K = _table()['k']\n"})
    assert sorted(r.split(" ")[1] for r in import_time_reads(a / "pkg" / "consts.py", a)) == [
        "loads", "read_text"]
    assert a / "pkg" / "consts.py" in kernel_files(a)
    assert [r for f in kernel_files(ROOT) for r in import_time_reads(f, ROOT)] == []


@pytest.mark.slow
def test_concurrent_compiles_and_vanished_cache_files_recompile_instead_of_failing(tmp_path):
    """Fresh interpreters on a checkout under a folder with a space, reached through a symlink:
    two compiling the same kernels into one cold cache at once both finish and leave loadable
    code; an index naming data files that are gone (a prune or a hand between reading the
    index and the data) makes the next run compile again, with the right result."""
    real = checkout(tmp_path / "with space" / "a")
    link = tmp_path / "link"
    link.symlink_to(real)
    cache = tmp_path / "cache dir"
    both = [subprocess.Popen([sys.executable, "-c", RUN], cwd=link, env=_env(link, cache),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for _ in range(2)]
    for proc in both:
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err[-2000:]
        assert json.loads(out.splitlines()[-1])["value"] == 3.0
    warm = run(link, cache)
    assert (warm["value"], warm["f_hits"], warm["g_hits"]) == (3.0, 1, 1)
    assert Path(warm["g_dir"]).parent == cache / "pkg.caller"
    data = sorted(cache.rglob("*.nbc"))
    assert len(data) == 2 and len(sorted(cache.rglob("*.nbi"))) == 2  # f's and g's
    for p in data:
        p.unlink()  # the indexes still name them
    again = run(link, cache)
    assert (again["value"], again["f_hits"], again["g_hits"]) == (3.0, 0, 0)
    assert len(sorted(cache.rglob("*.nbc"))) == 2


def test_prune_spares_a_key_in_use_and_the_locator_marks_its_key_in_use(tmp_path, monkeypatch):
    """A key folder touched within the grace period (a process imported its kernels and may
    be compiling into it) outlives the keep count."""
    now = time.time_ns()
    for i, mtime_ns in enumerate((0, 10**9, now - 20 * 10**9, now - 10 * 10**9)):
        (tmp_path / f"k{i}").mkdir()
        os.utime(tmp_path / f"k{i}", ns=(mtime_ns, mtime_ns))
    assert sorted(p.name for p in kernel_cache.prune(tmp_path, keep=1)) == ["k0", "k1"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k2", "k3"]
    locator = _locator(monkeypatch, ROADSIDE_KERNEL_CACHE=str(tmp_path / "cache"))
    key_dir = Path(locator.get_cache_path())
    os.utime(key_dir, ns=(0, 0))
    _locator(monkeypatch, ROADSIDE_KERNEL_CACHE=str(tmp_path / "cache"))
    assert key_dir.stat().st_mtime > 10**9


def test_saves_into_a_key_folder_wait_for_its_lock(tmp_path, monkeypatch):
    """numba's save of a signature into one of this module's key folders (index read, index
    written, data written) runs under the index's lock, so two processes saving signatures
    of one kernel cannot interleave; a save elsewhere takes no lock."""
    import fcntl
    import threading

    from numba.core import caching

    locator = _locator(monkeypatch, ROADSIDE_KERNEL_CACHE=str(tmp_path / "cache"))
    cache_file = caching.IndexDataCacheFile(locator.get_cache_path(), "k.f-1.py311", "stamp")
    done = threading.Event()
    with open(cache_file._index_path + ".lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process saving
        saver = threading.Thread(target=lambda: (cache_file.save("sig", b"code"), done.set()))
        saver.start()
        assert not done.wait(0.3)
    assert done.wait(10)
    saver.join()
    assert cache_file.load("sig") == b"code"
    elsewhere = caching.IndexDataCacheFile(str(tmp_path), "k.f-1.py311", "stamp")
    elsewhere.save("sig", b"code")
    assert not Path(elsewhere._index_path + ".lock").exists()


def test_an_unreadable_index_or_data_file_counts_as_missing(tmp_path, monkeypatch):
    """A truncated index or data file in a key folder (a disk or a hand; numba's writes go
    through a rename) reads as absent, and the next save writes it afresh."""
    from numba.core import caching

    locator = _locator(monkeypatch, ROADSIDE_KERNEL_CACHE=str(tmp_path / "cache"))
    cache_file = caching.IndexDataCacheFile(locator.get_cache_path(), "k.f-1.py311", "stamp")
    cache_file.save("sig", b"code")
    data = Path(cache_file._data_path(cache_file._load_index()["sig"]))
    data.write_bytes(data.read_bytes()[:3])
    assert cache_file.load("sig") is None
    Path(cache_file._index_path).write_bytes(b"\x80\x05")
    assert cache_file.load("sig") is None
    cache_file.save("sig", b"again")
    assert cache_file.load("sig") == b"again"


def test_a_module_added_later_in_the_process_is_a_dependency_once_imported(tmp_path):
    """The module-file lookups are remembered per folder state: a module created after the
    first key, then imported by the kernel's file, enters the key."""
    a = checkout(tmp_path / "a")
    caller = a / "pkg" / "caller.py"
    first = kernel_cache.source_key(caller, a)
    (a / "pkg" / "late.py").write_text("L = 3.0\n")
    caller.write_text("from pkg.late import L\n" + caller.read_text())
    assert "late.py" in {p.name for p in kernel_cache.dependencies(caller, a)}
    assert kernel_cache.source_key(caller, a) != first

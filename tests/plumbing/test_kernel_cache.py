"""plumbing/kernel_cache.py: the engine's numba kernels cached by the content of their sources,
so that two checkouts of the same sources share machine code and a changed callee or constant
recompiles its callers (and only them)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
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


def test_the_key_follows_the_content_of_the_file_and_its_imports_not_its_place(tmp_path):
    a, b = checkout(tmp_path / "a"), checkout(tmp_path / "b")
    key = kernel_cache.source_key(a / "pkg" / "caller.py", a)
    assert key == kernel_cache.source_key(b / "pkg" / "caller.py", b)  # another checkout
    assert {p.name for p in kernel_cache.dependencies(a / "pkg" / "caller.py", a)} == {
        "consts.py", "leaf.py"}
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


def run(where: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env.update(ROADSIDE_KERNEL_CACHE=str(cache), PYTHONPATH=str(where))
    out = subprocess.run([sys.executable, "-c", RUN], cwd=where, env=env, capture_output=True,
                         text=True, timeout=120)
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

"""The occupant package's numba kernels: which modules hold them, and whether numba holds their
machine code for the current sources.

Where that machine code lives and how it is keyed (the content of each kernel module and of
every repository file it imports, so a changed callee or constant gives its callers a new key):
plumbing/kernel_cache.py.
"""

from __future__ import annotations

import ast
from pathlib import Path

from plumbing.kernel_cache import module_level, parse

_HERE = Path(__file__).resolve().parent


def _is_njit(decorator: ast.expr) -> bool:
    target = decorator.func if isinstance(decorator, ast.Call) else decorator
    name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
    return name in ("njit", "jit")


def kernel_modules(package: Path = _HERE) -> dict[str, Path]:
    """Module name -> file of every module of the package that defines a numba function."""
    found = {}
    for path in sorted(package.glob("*.py")):
        if "jit" in path.read_text(encoding="utf-8") and any(
                isinstance(node, ast.FunctionDef) and any(_is_njit(d) for d in node.decorator_list)
                for node in module_level(parse(path).body)):
            found[path.stem] = path
    return found


# the kernels an occupant run calls first (occupant.simulate): compiling them compiles the rest
ENTRY_KERNELS = ("integrate.integrate_dopri", "outputs.evaluate_outputs", "rhs.derivative")


def _kernels() -> dict[str, object]:
    """"module.function" -> numba dispatcher, for every `@njit(cache=True)` kernel of the
    package (the modules `kernel_modules` finds)."""
    import importlib

    from numba.core.registry import CPUDispatcher

    out = {}
    for stem in kernel_modules():
        module = importlib.import_module(f"occupant.{stem}")
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.__module__ == module.__name__:
                if getattr(getattr(value, "_cache", None), "_cache_file", None) is not None:  # cache=True
                    out[f"{stem}.{name}"] = value
    return out


def is_cached(dispatcher: object) -> bool:
    """Whether numba holds compiled code for the kernel's current source: its index file exists
    and was written for this source (numba's own stamp check; an unreadable one counts as not)."""
    cache_file = dispatcher._cache._cache_file  # type: ignore[attr-defined]
    if not Path(cache_file._index_path).is_file():
        return False
    try:
        return bool(cache_file._load_index())
    except Exception:  # noqa: BLE001  (a format numba no longer reads: it will recompile)
        return False


def cache_state() -> tuple[int, int]:
    """(kernels compiled and cached for their current source, cached kernels in all). A run
    compiles the kernels its integrator reaches, not every one (the RK4 path, the inverse
    dynamics of the tests), so a warm cache need not reach the total."""
    kernels = _kernels()
    return sum(is_cached(k) for k in kernels.values()), len(kernels)


def run_kernels_cached() -> bool:
    """Whether an occupant run would start without compiling: its entry kernels are cached."""
    kernels = _kernels()
    return all(name in kernels and is_cached(kernels[name]) for name in ENTRY_KERNELS)

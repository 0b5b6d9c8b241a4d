"""occupant/jit_cache.py: the occupant package's kernel modules found, and the files each one's
machine code depends on (plumbing/kernel_cache.py keys the cache on them)."""

from __future__ import annotations

from pathlib import Path

from occupant import jit_cache
from plumbing.kernel_cache import ROOT, dependencies

OCCUPANT = Path(jit_cache.__file__).resolve().parent


def test_every_kernel_module_is_found_and_its_imports_followed():
    kernels = jit_cache.kernel_modules()
    for name in ("spatial", "kinematics", "joint_forces", "aba", "rnea", "crba", "rhs",
                 "integrate", "outputs", "contact", "belts", "hysteresis", "base_motion"):
        assert name in kernels
    for name in ("body", "kernel_data", "simulate", "jit_cache", "urdf"):
        assert name not in kernels
    deps = {p.name for p in dependencies(kernels["rhs"])}
    # direct imports, the constants module, and what they import in turn (spatial via aba)
    assert {"aba.py", "kinematics.py", "joint_forces.py", "contact.py", "belts.py",
            "kernel_data.py", "spatial.py", "hysteresis.py"} <= deps
    assert "rhs.py" not in deps and "simulate.py" not in deps
    # kernel_data imports contact / belts for annotations only: not a dependency of spatial;
    # kernel_options holds the numba flags of its callee-only kernels (plumbing/kernel_cache.py,
    # where its njit comes from, compiles nothing into it)
    # (and the packages' __init__.py above each file)
    assert {p.relative_to(ROOT).as_posix() for p in dependencies(kernels["spatial"])} == {
        "occupant/__init__.py", "occupant/kernel_data.py", "occupant/kernel_options.py",
        "plumbing/__init__.py"}

"""The ground floor every package stands on: errors, progress throttling, JSON conversion, atomic
writes, physical constants and where numba keeps the engine's machine code (kernel_cache).
Standard library and numpy only, but for kernel_cache, which imports numba and is imported only
by the modules that hold numba kernels; nothing here imports criteria, vehicle, occupant or
pipeline."""

"""The package's one way to compile a function with numba: `@jit` (nopython, cached on disk).

Compiled code is cached next to the sources; where that location is read-only (a system install),
numba falls back to its per-user cache directory, and NUMBA_CACHE_DIR overrides both. Modules
that use `@jit` compile every signature they need at construction (see their `warm_up`), never
inside a real-time tick.
"""
import numba

jit = numba.njit(cache=True, nogil=True, error_model="numpy")

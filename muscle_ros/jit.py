"""The package's ways to compile a function with numba: `@jit` (nopython, cached on disk) and
`@jit_noalloc`, the same for code that allocates no arrays.

Compiled code is cached next to the sources; where that location is read-only (a system install),
numba falls back to its per-user cache directory, and NUMBA_CACHE_DIR overrides both. Modules
that use `@jit` compile every signature they need at construction (see their `warm_up`), never
inside a real-time tick.

`@jit_noalloc` compiles without numba's runtime (NRT): array arguments and views then carry no
reference counts, which otherwise cost an atomic increment and decrement per view and per call
(measured: 40 % of the model kernel's time per muscle). A function that would allocate an array
fails to compile with it ("NRT required but not enabled").

`@jit_inline` is `@jit_noalloc` for a small helper that numba inlines into each compiled caller
(inline="always"): a call between two compiled functions is a real call (numba compiles and
optimises each on its own), passing every array as its pointer, shape and strides.
"""

import numba

jit = numba.njit(cache=True, nogil=True, error_model="numpy")
jit_noalloc = numba.njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
jit_inline = numba.njit(cache=True, nogil=True, error_model="numpy", _nrt=False, inline="always")

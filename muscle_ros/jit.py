"""The package's ways to compile a function with numba: `@jit` (nopython, cached on disk) and
`@jit_noalloc`, the same for code that allocates no arrays.

Compiled code is cached next to the sources; where that location is read-only (a system install),
numba falls back to its per-user cache directory, and NUMBA_CACHE_DIR overrides both. Modules
that use `@jit` compile every signature they need at construction (see their `warm_up`), never
inside a real-time tick.

numba keeps a cached function while its own source file is unchanged, but the machine code it
caches also holds the functions it calls and inlines from other modules, and the constants it
reads from them. So every function compiled here is cached under a digest of the whole package's
sources as well: after any change of the package (an upgrade, a `git pull` in a source checkout),
its functions are compiled anew, never loaded with another version's code inside.

`@jit_noalloc` compiles without numba's runtime (NRT): array arguments and views then carry no
reference counts, which otherwise cost an atomic increment and decrement per view and per call
(measured: 40 % of the model kernel's time per muscle). A function that would allocate an array
fails to compile with it ("NRT required but not enabled").

`@jit_inline` is `@jit_noalloc` for a small helper that numba inlines into each compiled caller
(inline="always"): a call between two compiled functions is a real call (numba compiles and
optimises each on its own), passing every array as its pointer, shape and strides.
"""

import functools
import hashlib
from pathlib import Path

import numba

PACKAGE = Path(__file__).resolve().parent


@functools.cache
def sources_digest() -> str:
    """sha256 of the package's Python sources (each file's path in the package and its bytes)."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def _compiler(**options):
    """numba.njit with the package's options, its cache keyed by sources_digest() too."""
    njit = numba.njit(cache=True, nogil=True, error_model="numpy", **options)

    def compile_cached(func):
        dispatcher = njit(func)
        index = dispatcher._cache._cache_file  # numba's per-function cache index (numba.core.caching)
        index._source_stamp = (index._source_stamp, sources_digest())
        return dispatcher

    return compile_cached


jit = _compiler()
jit_noalloc = _compiler(_nrt=False)
jit_inline = _compiler(_nrt=False, inline="always")

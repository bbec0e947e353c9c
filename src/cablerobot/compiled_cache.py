"""numba's on-disk cache of the compiled core: recognising a corrupt one and clearing it.

numba keeps each compiled function in ``__pycache__`` beside its module (or below
``NUMBA_CACHE_DIR``). A file truncated by a crash or a full disk makes every later call of that
function fail while unpickling, until the file is deleted. :func:`recovering` turns that into
one notice, a cleared cache and a recompilation.
"""

import functools
import sys

from .core.cache_stamp import CORE_DIR, cache_dirs, remove_files


def cache_files(root=CORE_DIR):
    """The cache files (``*.nbi`` index, ``*.nbc`` code) of the compiled functions defined in
    ``root`` (default: the core), in every directory where numba keeps them
    (:func:`cablerobot.core.cache_stamp.cache_dirs`)."""
    files = []
    for d in cache_dirs(root):
        if d.is_dir():
            files += sorted(d.glob("*.nb[ic]"))
    return files


def clear_cache():
    """Delete every cache file of the compiled core; the next call recompiles (30–120 s).

    Returns
    -------
    int
        The number of files removed.
    """
    return remove_files(cache_files())


def is_cache_error(exc):
    """True when ``exc`` was raised while numba loaded a cached function from disk."""
    tb = exc.__traceback__
    while tb is not None:
        name = tb.tb_frame.f_code.co_filename.replace("\\", "/")
        if name.endswith("numba/core/caching.py"):
            return True
        tb = tb.tb_next
    return False


def clear_after(exc):
    """Clear the cache after ``exc`` (a cache error) and say so on standard error."""
    n = clear_cache()
    print(f"cablerobot: numba's cache of the compiled core was unreadable "
          f"({type(exc).__name__}: {exc}); removed its {n} files; compiling again "
          "(30-120 s) ...", file=sys.stderr, flush=True)  # fmt: skip


def recovering(fn):
    """Decorate ``fn`` so that a corrupt cache is cleared, said, and the call made once more."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except Exception as exc:
            if not is_cache_error(exc):
                raise
            clear_after(exc)
            return fn(*args, **kwargs)

    return wrapper

"""numba's on-disk cache of the core, kept in step with the core's source.

numba invalidates a cached function only when the function's own file changes. A function
that calls or inlines one from another file of the core keeps its old machine code when only
that other file changed: after ``git pull`` into an editable install, or a local edit, the
compiled loop would silently run the old avoidance law. :func:`ensure_fresh` stores a digest
of every source file of the core beside the cache and clears the whole cache of the core when
the digest differs, so the next call recompiles everything once.
"""

import hashlib
import os
from pathlib import Path

#: the package whose compiled functions are cached (absolute, symbolic links kept: numba names
#: its cache folders after this path)
CORE_DIR = Path(os.path.abspath(os.path.dirname(__file__)))
#: file holding the digest of the sources the cache beside it was compiled from
STAMP_NAME = "cablerobot-core-sources.sha256"


def source_digest(root=CORE_DIR):
    """SHA-256 over the names and contents of the ``*.py`` files directly in ``root``.

    Parameters
    ----------
    root : path-like
        Directory of the sources.

    Returns
    -------
    str
        Hexadecimal digest.
    """
    h = hashlib.sha256()
    for p in sorted(Path(root).glob("*.py")):
        h.update(p.name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def cache_dirs(root=CORE_DIR):
    """Every directory where numba may keep the cache of the functions defined in ``root``.

    Beside the sources (``__pycache__``), below ``NUMBA_CACHE_DIR`` when it is set, and in
    the user-wide cache numba falls back to when the source tree is not writable; the last two
    as numba names them (``<dir name>_<SHA-1 of the directory's path>``).

    Returns
    -------
    list of Path
    """
    root = Path(os.path.abspath(root))
    sub = f"{root.name}_{hashlib.sha1(str(root).encode()).hexdigest()}"
    dirs = [root / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        dirs.append(Path(os.environ["NUMBA_CACHE_DIR"]) / sub)
    try:
        from numba.misc.appdirs import AppDirs

        dirs.append(Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / sub)
    except Exception:  # an internal of numba's that may move: then not searched
        pass
    return dirs


def remove_files(paths):
    """Delete ``paths``; returns how many were deleted (one already gone is skipped: another
    process may be clearing the same cache)."""
    n = 0
    for p in list(paths):
        try:
            Path(p).unlink()
            n += 1
        except FileNotFoundError:
            pass
    return n


def clear_stale(cache_dir, digest):
    """Delete the cache files in ``cache_dir`` unless its stamp equals ``digest``; stamp it.

    Parameters
    ----------
    cache_dir : Path
        One of :func:`cache_dirs`. Created where missing, so that the cache numba is about to
        write there carries the stamp of the sources it is compiled from.
    digest : str
        :func:`source_digest` of the sources.

    Returns
    -------
    int
        Number of cache files (``*.nbi``, ``*.nbc``) removed; 0 also where the directory
        cannot be read or written (nothing is changed there).
    """
    stamp = Path(cache_dir) / STAMP_NAME
    try:
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return 0
        n = remove_files(Path(cache_dir).glob("*.nb[ic]")) if Path(cache_dir).is_dir() else 0
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        tmp = stamp.with_name(f"{STAMP_NAME}.{os.getpid()}.tmp")
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
        return n
    except OSError:
        return 0


def ensure_fresh(root=CORE_DIR):
    """:func:`clear_stale` in each cache directory of ``root``: beside the sources and below
    ``NUMBA_CACHE_DIR`` (made where missing), in the user-wide one where it exists.

    Returns
    -------
    int
        Number of cache files removed.
    """
    digest = source_digest(root)
    dirs = cache_dirs(root)
    made = 2 if os.environ.get("NUMBA_CACHE_DIR") else 1
    return sum(clear_stale(d, digest) for i, d in enumerate(dirs) if i < made or d.is_dir())

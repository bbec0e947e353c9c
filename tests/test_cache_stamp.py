"""numba's cache kept in step with the sources (core.cache_stamp)."""

import os
import subprocess
import sys
import textwrap

from cablerobot.core import cache_stamp as cs


def _write(path, text):
    path.write_text(textwrap.dedent(text))


def test_digest_follows_every_source_file(tmp_path):
    _write(tmp_path / "a.py", "X = 1\n")
    _write(tmp_path / "b.py", "Y = 2\n")
    d0 = cs.source_digest(tmp_path)
    assert cs.source_digest(tmp_path) == d0
    _write(tmp_path / "b.py", "Y = 3\n")
    d1 = cs.source_digest(tmp_path)
    assert d1 != d0
    (tmp_path / "c.py").write_text("")
    d2 = cs.source_digest(tmp_path)
    assert d2 != d1  # a new file counts too
    (tmp_path / "notes.txt").write_text("not a source")
    assert cs.source_digest(tmp_path) == d2  # only the sources count


def test_a_stale_cache_is_cleared_once_and_a_fresh_one_kept(tmp_path):
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    for name in ("m.f-3.py311.nbi", "m.f-3.py311.1.nbc", "m.cpython-311.pyc"):
        (cache / name).write_bytes(b"x")
    assert cs.clear_stale(cache, "abc") == 2  # no stamp yet: the files may be from any source
    assert sorted(p.name for p in cache.iterdir()) == [cs.STAMP_NAME, "m.cpython-311.pyc"]
    (cache / "m.f-3.py311.nbi").write_bytes(b"x")  # numba writes its cache after the stamp
    assert cs.clear_stale(cache, "abc") == 0
    assert (cache / "m.f-3.py311.nbi").exists()
    assert cs.clear_stale(cache, "abd") == 1
    assert not (cache / "m.f-3.py311.nbi").exists()


def test_unwritable_or_missing_places_are_left_alone(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert cs.clear_stale(blocker / "__pycache__", "abc") == 0  # below a file: cannot exist


def test_a_caller_in_another_file_recompiles_after_its_callee_changes(tmp_path):
    """numba keys a cached function on its own file only: ``outer`` (in b.py) inlines ``inner``
    (in a.py); after a.py changes, ensure_fresh makes the next process see the change."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    inner = """
        from numba import njit

        @njit(cache=True, inline="always")
        def inner(x):
            return x + STEP
    """
    outer = """
        from numba import njit
        from .a import inner

        @njit(cache=True)
        def outer(x):
            return 2.0 * inner(x)
    """
    _write(pkg / "a.py", inner.replace("STEP", "1.0"))
    _write(pkg / "b.py", outer)
    probe = textwrap.dedent(f"""
        from cablerobot.core.cache_stamp import ensure_fresh
        ensure_fresh({str(pkg)!r})
        from pkg.b import outer
        print(outer(1.0))
    """)

    def run():
        r = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300)  # fmt: skip
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    assert run() == "4.0"
    assert any(list(d.glob("b.outer-*.nbi")) for d in cs.cache_dirs(pkg))  # it was cached
    _write(pkg / "a.py", inner.replace("STEP", "2.0"))
    assert run() == "6.0"


def test_the_cache_folders_are_where_numba_puts_them(tmp_path):
    # numba itself as the oracle: the folder its dispatcher caches into, beside the sources and
    # below NUMBA_CACHE_DIR (read in a fresh process: numba reads the variable at import)
    probe = (
        "from cablerobot.core import cache_stamp, integrator\n"
        "print(integrator.run_closed_loop_into._cache._cache_path)\n"
        "print(*cache_stamp.cache_dirs(), sep='\\n')\n"
    )

    def lines(env_extra):
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"} | env_extra
        r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           env=env, timeout=300)  # fmt: skip
        assert r.returncode == 0, r.stderr
        return r.stdout.split("\n")

    used, *dirs = lines({})
    assert used == dirs[0]
    used, *dirs = lines({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert used == dirs[1] and used.startswith(str(tmp_path))

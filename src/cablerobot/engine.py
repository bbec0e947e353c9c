"""Where bulk runs execute: this machine's processes, or a Dask cluster.

Every bulk study of the library (campaigns, DLCC searches and gain searches, workspace and DLCC
maps, sweeps) submits independent, picklable runs through one :class:`Engine`:

* :class:`LocalEngine` (default, no extra dependency): worker processes of this machine;
* :class:`DaskEngine` (optional extra ``dask``): an existing Dask cluster
  (``scheduler="tcp://HOST:PORT"``) or a ``LocalCluster`` it starts.

A run's result depends on its inputs only (seeds travel with them), so every engine returns the
same results, bit for bit; only their order of completion differs, and :meth:`Engine.map`
restores the input order.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed

from .errors import ConfigError

ENGINES = ("local", "dask")


def workers(requested: int | None = None) -> int:
    """Number of worker processes: ``requested``, else the usable cores."""
    if requested is not None:
        return max(1, int(requested))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _run_chunk(func, pairs):
    """Run ``func`` on each ``(index, item)``; returns ``[(index, result), …]`` (picklable)."""
    return [(i, func(x)) for i, x in pairs]


def _chunks(items, chunksize):
    pairs = list(enumerate(items))
    size = max(1, int(chunksize))
    return [pairs[k : k + size] for k in range(0, len(pairs), size)]


class Engine:
    """Interface of an engine: :meth:`imap_unordered` yields ``(index, result)`` as runs finish;
    :meth:`map` returns the results in input order. Use as a context manager (or call
    :meth:`close`) to release workers."""

    name = "engine"
    n_workers = 1

    def imap_unordered(
        self, func: Callable, items: Iterable, chunksize: int = 1
    ) -> Iterator[tuple[int, object]]:
        raise NotImplementedError

    def map(self, func: Callable, items: Iterable, chunksize: int = 1) -> list:
        """``[func(x) for x in items]``, computed by the engine's workers."""
        items = list(items)
        out = [None] * len(items)
        for i, r in self.imap_unordered(func, items, chunksize):
            out[i] = r
        return out

    def close(self) -> None:
        """Release the workers (an engine that owns none does nothing)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LocalEngine(Engine):
    """Worker processes of this machine (serial in this process for one worker).

    The pool starts at the first parallel call and serves every later call until
    :meth:`close` (its workers load the compiled core once).

    Parameters
    ----------
    n_workers : int, optional
        Worker processes; default the usable cores.
    """

    name = "local"

    def __init__(self, n_workers: int | None = None):
        self.n_workers = workers(n_workers)
        self._pool = None

    def imap_unordered(self, func, items, chunksize=1):
        chunks = _chunks(items, chunksize)
        if self.n_workers <= 1 or len(chunks) <= 1:
            for chunk in chunks:
                yield from _run_chunk(func, chunk)
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.n_workers)
        futures = [self._pool.submit(_run_chunk, func, c) for c in chunks]
        try:
            for f in as_completed(futures):
                yield from f.result()
        finally:
            for f in futures:
                f.cancel()

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def __repr__(self):
        return f"LocalEngine(n_workers={self.n_workers})"


class DaskEngine(Engine):
    """A Dask cluster: an existing one at ``scheduler``, or a ``LocalCluster`` started here.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler, e.g. ``"tcp://10.0.0.5:8786"``. Without it, a
        ``LocalCluster`` of ``n_workers`` single-threaded worker processes is started (and
        closed with the engine).
    n_workers : int, optional
        Workers of the local cluster (default the usable cores).
    timeout : float
        Seconds to wait for the scheduler before giving up [s].

    Raises
    ------
    ConfigError
        Without the optional ``dask`` extra, or when the scheduler cannot be reached (the
        message names its address).
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, n_workers: int | None = None,
                 timeout: float = 5.0):  # fmt: skip
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise ConfigError("--engine dask needs Dask: pip install 'cablerobot[dask]'") from exc
        self.scheduler = scheduler
        self._cluster = None
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ConfigError(
                    f"--scheduler: cannot reach the Dask scheduler at {scheduler} within "
                    f"{timeout:g} s ({type(exc).__name__}: {exc})"
                ) from None
            self.n_workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        else:
            self._cluster = LocalCluster(n_workers=workers(n_workers), threads_per_worker=1,
                                         processes=True, dashboard_address=None)  # fmt: skip
            self.client = Client(self._cluster)
            self.n_workers = workers(n_workers)

    def imap_unordered(self, func, items, chunksize=1):
        from distributed import as_completed as dask_completed

        chunks = _chunks(items, chunksize)
        if not chunks:
            return
        futures = self.client.map(_run_chunk, [func] * len(chunks), chunks, pure=False)
        try:
            for f in dask_completed(futures):
                yield from f.result()
        finally:
            self.client.cancel(futures)

    def close(self):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __repr__(self):
        where = self.scheduler or "LocalCluster"
        return f"DaskEngine({where}, n_workers={self.n_workers})"


def get_engine(engine: str = "local", scheduler: str | None = None,
               n_workers: int | None = None) -> Engine:  # fmt: skip
    """The engine a command line or a caller names: ``scheduler`` implies Dask.

    Parameters
    ----------
    engine : {"local", "dask"}
    scheduler : str, optional
        A Dask scheduler's address (connects to that cluster).
    n_workers : int, optional
        Local worker processes (local engine, or the Dask ``LocalCluster``).
    """
    if engine not in ENGINES:
        raise ConfigError(f"--engine: one of {', '.join(ENGINES)}, got {engine!r}")
    if scheduler or engine == "dask":
        return DaskEngine(scheduler, n_workers)
    return LocalEngine(n_workers)

"""Compiling kernels into the disk cache in a forked process, on the second core, while this
process compiles others (:func:`compile_aside`; the scheme is in :mod:`snakepath._jit`)."""

from __future__ import annotations

import os
import select
import signal
import time
import warnings

from ._jit import _WAITING, Kernel, _numba
from ._workers import processors

__all__ = ["ASIDE_TIMEOUT", "Aside", "compile_aside"]

#: seconds the main process waits for :func:`compile_aside`'s process before compiling itself
ASIDE_TIMEOUT = 60.0


def _cached(k: Kernel) -> bool:
    """``k`` has an entry in the disk cache (its index file exists): a cheap test, no loading."""
    try:
        return os.path.exists(k.dispatcher._cache._cache_file._index_path)
    except AttributeError:  # another Numba: count it as cached (nothing is compiled aside)
        return True


class Aside:
    """The process :func:`compile_aside` forked, compiling ``kernels`` in that order: it writes
    one byte to a pipe after each. :meth:`wait_for` one of them, :meth:`wait` for all."""

    def __init__(self, pid: int, fd: int, kernels: list):
        self.pid = pid
        self.fd = fd
        self.kernels = kernels
        self.done = 0  # kernels compiled (bytes read)
        self.ok: bool | None = None
        self.deadline = time.monotonic() + ASIDE_TIMEOUT

    def wait_for(self, k: Kernel) -> None:
        """Return once the process compiled ``k`` into the cache, or ended, or is killed at
        the deadline (``ASIDE_TIMEOUT`` seconds after it started).

        Parameters
        ----------
        k : Kernel
            One of its kernels (any other: return at once).
        """
        if k not in self.kernels:
            return
        index = self.kernels.index(k)
        while self.done <= index and self.ok is None:
            ready, _, _ = select.select([self.fd], [], [], max(0.0, self.deadline - time.monotonic()))
            got = os.read(self.fd, 64) if ready else b""
            self.done += len(got)
            if not got:  # ended (EOF) or too late
                self.wait()

    def wait(self) -> bool:
        """Wait for the process to exit (killed at the deadline); once, idempotent.

        Returns
        -------
        bool
            It compiled all its kernels into the disk cache.
        """
        while self.ok is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.ok = os.waitstatus_to_exitcode(status) == 0
            elif time.monotonic() > self.deadline:
                os.kill(self.pid, signal.SIGKILL)
                os.waitpid(self.pid, 0)
                self.ok = False
            else:
                time.sleep(0.005)
        for k in self.kernels:
            _WAITING.pop(id(k), None)
        os.close(self.fd)
        self.fd = -1
        return self.ok


def compile_aside(jobs) -> Aside | None:
    """Compile kernels into the disk cache in a forked process, on another core, while this
    process compiles others; this process then loads them from the cache.

    A kernel of ``jobs`` that this process is about to compile (called from Python, or
    reached while compiling another kernel) waits until the process aside has compiled it;
    wait for the returned :class:`Aside` before the process ends. Nothing is done (None) when
    every kernel of ``jobs`` is in the disk cache already, when ``SNAKEPATH_COMPILE_ASIDE=0``,
    in a worker process (of a sweep: the other workers use the cores), with one usable core,
    or without ``os.fork``. Each kernel of ``jobs`` has one writer: the process aside, or this
    one if that failed or was too slow (Numba replaces a cache file by renaming a complete one).

    Parameters
    ----------
    jobs : iterable of (Kernel, tuple)
        Each kernel with example arguments of its call (only their Numba types matter; a Numba
        type stands for itself, e.g. ``numba.types.literal(0)``), in the order to compile them.

    Returns
    -------
    Aside or None
    """
    import multiprocessing

    if os.environ.get("SNAKEPATH_COMPILE_ASIDE", "1") == "0" or not hasattr(os, "fork"):
        return None
    if multiprocessing.parent_process() is not None or processors() < 2:
        return None
    numba = _numba()
    todo = [(k, tuple(a if isinstance(a, numba.types.Type) else numba.typeof(a) for a in args))
            for k, args in jobs if id(k) not in _WAITING and not _cached(k)]  # fmt: skip
    if not todo:
        return None
    r, w = os.pipe()
    with warnings.catch_warnings():  # the child compiles only; it runs no thread of this process
        warnings.filterwarnings("ignore", message=".*multi-threaded.*fork", category=DeprecationWarning)
        pid = os.fork()
    if pid == 0:  # pragma: no cover - the child; coverage does not follow it
        code = 1
        try:
            os.close(r)
            for k, argtypes in todo:
                k.dispatcher.compile(argtypes)
                os.write(w, b"+")
            code = 0
        finally:
            os._exit(code)
    os.close(w)
    aside = Aside(pid, r, [k for k, _ in todo])
    for k in aside.kernels:
        _WAITING[id(k)] = aside
    return aside

"""The local worker processes of :func:`snakepath.sweep.simulate_many`: started, kept between
calls (:func:`reuse_workers`), and tied to their parent.

A worker serves tasks from its pipe with a task function given when it starts (the sweep's, a
module-level function, so that it pickles where the workers are spawned) until it gets None or
its parent dies (``PR_SET_PDEATHSIG`` on Linux, a 0.5 s parent check everywhere). This module
imports nothing of the package, so every layer may use it.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import signal
import sys
import threading
import time

__all__ = ["Worker", "exit_reason", "kept_workers", "processors", "retire", "reuse_workers"]

_PARENT_POLL_S = 0.5

#: the idle worker processes kept by :func:`reuse_workers` (None outside it)
_KEPT: contextvars.ContextVar[list | None] = contextvars.ContextVar("snakepath_kept_workers", default=None)


def processors() -> int:
    """Processors this process may run on (its CPU affinity where the platform has one).

    Returns
    -------
    int
    """
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


@contextlib.contextmanager
def reuse_workers():
    """Keep the local worker processes of :func:`snakepath.sweep.simulate_many` between its
    calls in the block.

    A call takes the kept workers that are still alive (starting more if it needs more), and
    hands them back idle when it ends; leaving the block stops them. The runs and their
    results are those of separate calls: only the processes' start-up (importing Numba,
    loading the compiled kernels) is paid once instead of once per call. A worker keeps the
    state of this process as it was when the worker started (the workers are forked where the
    platform does so).

    Yields
    ------
    None
    """
    if _KEPT.get() is not None:  # nested: the outer block keeps them
        yield
        return
    kept: list = []
    token = _KEPT.set(kept)
    try:
        yield
    finally:
        _KEPT.reset(token)
        for worker in kept:
            retire(worker)


def kept_workers() -> list | None:
    """The idle workers kept by the enclosing :func:`reuse_workers` (None outside one).

    Returns
    -------
    list of Worker or None
    """
    return _KEPT.get()


class Worker:
    """A worker process and the parent's end of its pipe; ``task`` is what it is computing.

    Parameters
    ----------
    ctx : multiprocessing context
        Starts the process.
    run : callable
        ``run(task) -> reply``, called in the worker for each task received.
    unpicklable : callable
        ``unpicklable(task, reply, exc) -> reply``: what to send instead of a reply that does
        not pickle.
    """

    def __init__(self, ctx, run, unpicklable):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(
            target=_worker_main, args=(child, os.getpid(), run, unpicklable), daemon=True
        )
        self.process.start()
        child.close()
        self.task: int | None = None


def retire(worker: Worker) -> None:
    """Ask an idle worker to exit (it may be dead already) and close its end of the pipe.

    Parameters
    ----------
    worker : Worker
    """
    try:
        worker.conn.send(None)
    except OSError:
        pass
    worker.conn.close()


def exit_reason(code) -> str:
    """``"signal SIGKILL"`` or ``"exit code 1"``: a dead process's exit code in words.

    Parameters
    ----------
    code : int or None
        ``Process.exitcode``.

    Returns
    -------
    str
    """
    if code is not None and code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


def _worker_main(conn, parent_pid: int, run, unpicklable) -> None:
    _die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C hits the process group: the parent decides
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        reply = run(task)
        try:
            conn.send(reply)
        except (OSError, EOFError):
            return
        except Exception as exc:  # a reply that does not pickle: report it, keep serving
            conn.send(unpicklable(task, reply, exc))


def _die_with_parent(parent_pid: int) -> None:
    """Make sure this worker dies with ``parent_pid`` however the parent dies."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the poll below remains
            pass
    if os.getppid() != parent_pid:  # the parent died before the line above took effect
        os._exit(1)

    def watch():
        while True:
            time.sleep(_PARENT_POLL_S)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="snakepath-parent-watch", daemon=True).start()

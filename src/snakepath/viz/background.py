"""Figures drawn by worker processes while the caller simulates.

:func:`start` forks one or two worker processes (Linux ``fork``; on two processors or more)
before the caller's simulation. The first imports Matplotlib and the figure code meanwhile, on
the other processor, then forks the second from itself (the import is not paid twice); both
wait. :meth:`Workers.submit` hands each worker its share of the figures, one picklable call
each (the run they draw is pickled once per worker), and returns at once: the caller writes
its other files while the workers draw; :meth:`Pending.wait` returns what each call returned,
in the order given.

The files are the ones the caller would have drawn itself: the same functions run on the same
arguments. A worker runs the kernels it calls (a path's points, say) as plain Python
(:func:`snakepath._jit.interpreted`), so it neither imports Numba nor loads its cache. Any
call a worker did not finish (no ``fork``, a single processor, a worker that failed or an
exception in the call) is run in the calling process instead, where its exception, if any,
is raised as it would have been without workers.

Workers ignore SIGINT (an interrupted run keeps its samples and still draws them) and end
when the caller's end of their pipe closes, whatever ends the caller.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import warnings

from .._workers import processors

#: what a worker imports while the caller simulates
PRELOAD = "snakepath.viz.figures"


def _fork() -> int:
    """``os.fork()`` with stdio flushed first (a child would otherwise repeat unflushed output)
    and without Python's warning about the threads of NumPy's BLAS (the child runs no BLAS
    call that needs them; OpenBLAS resets its pool at fork)."""
    sys.stdout.flush()
    sys.stderr.flush()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*multi-threaded.*fork", category=DeprecationWarning)
        return os.fork()


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _serve(jobs_fd: int, answers_fd: int) -> None:
    """A worker: read its calls (one pickle, until EOF), run them, write back what each
    returned (one pickle: ``("ok", value)`` or ``("error", text)``, stopping at the first
    error)."""
    from .._jit import interpreted

    data = _read_all(jobs_fd)
    os.close(jobs_fd)
    if not data:  # the caller ended or drew nothing here
        return
    calls = pickle.loads(data)
    answers = []
    with interpreted():
        for call in calls:
            try:
                answers.append(("ok", call()))
            except BaseException as exc:  # the caller runs it again and raises it there
                answers.append(("error", f"{type(exc).__name__}: {exc}"))
                break
    _write_all(answers_fd, pickle.dumps(answers, protocol=pickle.HIGHEST_PROTOCOL))


def _die_with_parent(parent: int) -> None:
    """On Linux, have the kernel kill this process when its parent ends (a caller killed with
    SIGKILL leaves no worker writing into its folder); elsewhere the closed pipe ends it."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the parent ended before the request took effect
        os._exit(1)


def _child(body, parent: int) -> None:
    """Run ``body()`` in a child forked from ``parent`` and end it there (``os._exit``: no
    atexit handlers, no second flush of the caller's buffers)."""
    code = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        _die_with_parent(parent)
        body()
    except BaseException:
        code = 1
    finally:
        os._exit(code)


class Call:
    """``function(*args, **kwargs)`` of ``module``, the module imported when called: a call the
    caller can pickle for a worker without importing the module (Matplotlib) itself.

    Parameters
    ----------
    module : str
        Module name, e.g. ``"snakepath.viz.figures"``.
    function : str
        Name of the function in it.
    *args, **kwargs
        Its arguments.
    """

    def __init__(self, module: str, function: str, *args, **kwargs):
        self.module, self.function, self.args, self.kwargs = module, function, args, kwargs

    def __call__(self):
        import importlib

        return getattr(importlib.import_module(self.module), self.function)(*self.args, **self.kwargs)


class Pending:
    """The calls handed to the workers; :meth:`wait` collects what they returned.

    Parameters
    ----------
    workers : Workers
        The workers the calls went to.
    shares : list of list of callable
        The calls, one list per worker.
    sent : list of bool
        Whether each share reached its worker.
    """

    def __init__(self, workers: Workers, shares: list[list], sent: list[bool]):
        self._workers = workers
        self._shares = shares
        self._sent = sent

    def wait(self) -> list:
        """What each call returned, in the order of ``shares`` flattened; the calls no worker
        finished are run here (their exceptions raised here).

        Returns
        -------
        list
        """
        out = []
        for k, share in enumerate(self._shares):
            answers = self._workers._answers(k) if self._sent[k] else []
            for j, call in enumerate(share):
                if j < len(answers) and answers[j][0] == "ok":
                    out.append(answers[j][1])
                else:
                    out.append(call())
        self._workers.close()
        return out


class Workers:
    """Worker processes started by :func:`start` (none where they cannot run or would not help).

    Parameters
    ----------
    count : int
        Workers wanted (1 or 2); 0 starts none, and every call runs in the caller.
    """

    def __init__(self, count: int):
        self._pipes: list[tuple[int, int]] = []  # the caller's ends: (jobs to write, answers to read)
        self._pid: int | None = None
        if count > 0:
            self._start(min(count, 2))

    def _start(self, count: int) -> None:
        pipes = [(os.pipe(), os.pipe()) for _ in range(count)]  # (jobs r, w), (answers r, w)
        caller = os.getpid()
        try:
            pid = _fork()
        except OSError:
            for (jr, jw), (ar, aw) in pipes:
                for fd in (jr, jw, ar, aw):
                    os.close(fd)
            return
        if pid == 0:
            _child(lambda: self._first(pipes), caller)
        self._pid = pid
        for (jr, _), (_, aw) in pipes:
            os.close(jr)
            os.close(aw)
        self._pipes = [(jw, ar) for (_, jw), (ar, _) in pipes]

    @staticmethod
    def _first(pipes) -> None:
        """The first worker: the import, the second worker forked from it, then its own share."""
        for (_, jw), (ar, _) in pipes:  # the caller's ends
            os.close(jw)
            os.close(ar)
        __import__(PRELOAD)
        second = None
        if len(pipes) > 1:
            (jr, _), (_, aw) = pipes[1]
            first = os.getpid()
            second = _fork()
            if second == 0:
                (jr0, _), (_, aw0) = pipes[0]
                os.close(jr0)
                os.close(aw0)
                _child(lambda: _serve(jr, aw), first)
            os.close(jr)
            os.close(aw)
        (jr, _), (_, aw) = pipes[0]
        _serve(jr, aw)
        os.close(aw)
        if second is not None:
            os.waitpid(second, 0)

    @property
    def count(self) -> int:
        """Workers running (0: every call runs in the caller).

        Returns
        -------
        int
        """
        return len(self._pipes)

    def submit(self, shares: list[list]) -> Pending:
        """Hand worker ``k`` the calls ``shares[k]`` (each a picklable callable taking no
        arguments); the shares beyond the workers run in the caller, at :meth:`Pending.wait`.

        Parameters
        ----------
        shares : list of list of callable
            One list per worker.

        Returns
        -------
        Pending
        """
        sent = []
        for k, share in enumerate(shares):
            ok = False
            if k < len(self._pipes) and share:
                jobs_fd = self._pipes[k][0]
                try:
                    _write_all(jobs_fd, pickle.dumps(list(share), protocol=pickle.HIGHEST_PROTOCOL))
                    ok = True
                except (OSError, pickle.PicklingError, TypeError, AttributeError):
                    pass
            sent.append(ok)
        for k in range(len(self._pipes)):  # EOF: each worker starts (or ends, given nothing)
            self._close_jobs(k)
        return Pending(self, shares, sent)

    def _close_jobs(self, k: int) -> None:
        jobs_fd, answers_fd = self._pipes[k]
        if jobs_fd >= 0:
            os.close(jobs_fd)
            self._pipes[k] = (-1, answers_fd)

    def _answers(self, k: int) -> list:
        try:
            data = _read_all(self._pipes[k][1])
            return pickle.loads(data) if data else []
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            return []

    def close(self) -> None:
        """Close the pipes and reap the first worker (which reaps the second). Idempotent."""
        for k, (jobs_fd, answers_fd) in enumerate(self._pipes):
            for fd in (jobs_fd, answers_fd):
                if fd >= 0:
                    os.close(fd)
            self._pipes[k] = (-1, -1)
        self._pipes = []
        if self._pid is not None:
            try:
                os.waitpid(self._pid, 0)
            except ChildProcessError:
                pass
            self._pid = None

    def __enter__(self) -> Workers:
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


def start(count: int = 2) -> Workers:
    """Start ``count`` figure workers now, before the simulation whose figures they will draw;
    none but on Linux (``fork``) with two processors or more (``SNAKEPATH_FIGURE_WORKERS=0``
    turns them off).

    Parameters
    ----------
    count : int
        Workers wanted, at most 2 and at most the processors.

    Returns
    -------
    Workers
    """
    wanted = os.environ.get("SNAKEPATH_FIGURE_WORKERS")
    if wanted is not None and wanted.strip().isdigit():
        count = int(wanted)
    if not sys.platform.startswith("linux") or processors() < 2:  # fork is unsafe on macOS
        count = 0
    return Workers(min(count, processors()))

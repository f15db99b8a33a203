"""Pieces every subcommand shares: the one-line user error, the parser class, scenario and
output-folder handling.

Output folders (docs/reliability.md): a subcommand that writes a folder of files uses
:class:`OutputFolder`, which

* refuses, before any work, a folder that holds files snakepath did not write, or the output
  of another subcommand (``--force`` writes beside them instead, never deleting them);
* writes every file into a temporary sibling folder ``.NAME.snakepath-partial-PID`` and, once
  all are written, puts it in place of the old folder in one step (an atomic exchange of the
  two folders on Linux), with ``snakepath-manifest.json`` listing what the folder holds.

Sub-folders that are snakepath output folders themselves (``out/sweep`` inside ``out``) are
not foreign and are carried over into the new folder. So a folder is either the old complete
output or the new complete output, never a mix of two runs; a run killed while writing leaves
the old folder untouched and, at worst, a hidden ``...snakepath-partial-PID`` folder beside it
(removed by the next run into the same folder).
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import sys
import tempfile
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

from .. import scenario as _scenario
from .. import scenarios as _scenarios
from .. import sim as _sim
from .._version import __version__

if TYPE_CHECKING:
    from ..scenario import Scenario

#: written last into every output folder; lists the folder's files
MANIFEST = "snakepath-manifest.json"
PARTIAL = ".snakepath-partial-"
OLD = ".snakepath-old-"


class UserError(Exception):
    """Something the user can fix; printed as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def load_scenario(spec) -> Scenario:
    """The paper's scenario for None, else a TOML file path or a shipped name (``circle``)."""

    scenario = _scenario.Scenario.paper() if spec is None else _scenarios.resolve(spec)
    from .._hints import unit_warnings

    for warning in unit_warnings(scenario):  # allowed, but probably typed in another unit
        print(f"snakepath: warning: {warning}", file=sys.stderr)
    return scenario


def progress_wanted(quiet: bool) -> bool:
    """A progress bar only when not ``--quiet`` and stderr is a terminal (a redirected log gets
    no carriage-return updates)."""

    return not quiet and sys.stderr.isatty()


def load_result(path):
    """A saved ``result.npz``, or a one-line :class:`UserError`."""

    path = FilePath(path)
    if not path.is_file():
        raise UserError(f"no result file at {path}")
    try:
        return _sim.Result.load(path)
    except (OSError, ValueError, KeyError) as exc:
        raise UserError(f"{path}: not a snakepath result file ({exc})") from None


def check_out(path, option: str = "--out") -> FilePath:
    """``path`` as an absolute output path, or a :class:`UserError` naming ``option``."""
    text = os.fspath(path) if path is not None else ""
    if not text.strip():
        raise UserError(f"{option}: give a folder name (got {text!r})")
    if "\0" in text:
        raise UserError(f"{option}: the name contains a NUL character")
    out = FilePath(os.path.realpath(os.path.expanduser(text)))
    if out.parent == out:
        raise UserError(f"{option} {text}: the file system root cannot be an output folder; name one in it")
    if out.exists() and not out.is_dir():
        raise UserError(f"{option} {text}: exists and is not a folder; choose a folder name")
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UserError(f"{option} {text}: {ancestor} is a file, so no folder can be made below it")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise UserError(f"{option} {text}: cannot create a folder in {ancestor} (permission denied)")
    return out


def out_dir(path, option: str = "--out") -> FilePath:
    """Create (if needed) and return a folder that files are added to one by one."""
    out = check_out(path, option)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{option}: cannot create output folder {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UserError(f"{option}: cannot write in {out}: permission denied")
    return out


def read_manifest(folder: FilePath) -> dict | None:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("files"), list) else None


def foreign_entries(folder: FilePath, own: set[str] = frozenset()) -> list[str]:
    """Entries of ``folder`` that neither its manifest nor ``own`` lists."""
    manifest = read_manifest(folder)
    listed = set(manifest["files"]) if manifest else set()
    listed |= set(own) | {MANIFEST}
    return sorted(e.name for e in folder.iterdir() if e.name not in listed)


#: subcommands whose folders replace each other (one simulation's files)
_FAMILIES = {"reproduce": "run"}


def ownership_problem(folder: FilePath, command: str, own: set[str] = frozenset()) -> str | None:
    """Why ``command`` must not replace ``folder`` (None: it may): the folder holds files
    snakepath did not write, or the output of another subcommand."""
    if not folder.is_dir():
        return None
    try:
        foreign = foreign_entries(folder, own)
    except OSError as exc:
        return f"cannot read the folder ({exc.strerror})"
    foreign = [name for name in foreign if name not in nested_outputs(folder)]
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        return f"the folder holds files snakepath did not write ({shown})"
    manifest = read_manifest(folder)
    other = manifest.get("command") if manifest else None
    if other and _FAMILIES.get(other, other) != _FAMILIES.get(command, command):
        return f"the folder holds the output of `snakepath {other}`"
    return None


def refuse(out: FilePath, problem: str, option: str) -> None:
    raise UserError(
        f"{option} {out}: {problem}; choose a new or empty folder, or add --force to write beside them"
    )


def write_manifest(folder: FilePath, command: str, files, status: str = "complete") -> None:
    data = {"snakepath": __version__, "command": command, "status": status, "files": sorted(files)}
    atomic_write_text(folder / MANIFEST, json.dumps(data, indent=2) + "\n")


def atomic_write_text(path: FilePath, text: str) -> None:
    """Write ``path`` through a temporary file in the same folder and ``os.replace``: a reader
    (or a kill) sees the old file or the new one, never half of one."""
    path = FilePath(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # the umask applies, as for open()
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        FilePath(tmp).unlink(missing_ok=True)
        raise


class OutputFolder:
    """An output folder written all-or-nothing (module docstring).

    ``with OutputFolder(args.out, command="run", force=args.force) as out:`` checks the folder
    when constructed (before any simulation), yields the temporary folder to write into, and
    puts it in place when the block ends without an exception (else removes it and leaves the
    old folder as it was). ``update=True`` (``plot`` into the folder it reads from) replaces
    only the files written, each atomically, and keeps the rest.
    """

    def __init__(self, path, *, command: str, force: bool = False, update: bool = False, option="--out"):
        self.target = check_out(path, option)
        self.command = command
        self.option = option
        self.tmp: FilePath | None = None
        self.mode = "replace"
        self.update = update
        if update:
            self.mode = "merge"
        else:
            problem = ownership_problem(self.target, command)
            if problem:
                if not force:
                    refuse(self.target, problem, option)
                self.mode = "merge"
        self._remove_stale_partials()
        self._found = _identity(self.target)  # another writer's commit in between changes it

    def __enter__(self) -> FilePath:
        parent = self.target.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            prefix = f".{self.target.name}{PARTIAL}{os.getpid()}-"
            self.tmp = FilePath(tempfile.mkdtemp(dir=parent, prefix=prefix))
            os.chmod(self.tmp, 0o777 & ~_umask())  # mkdtemp makes it private; a folder is not
        except OSError as exc:
            raise UserError(f"{self.option}: cannot write in {parent} ({exc.strerror})") from None
        return self.tmp

    def __exit__(self, kind, exc, tb):
        if kind is None:
            try:
                self._commit()
            except BaseException as err:
                shutil.rmtree(self.tmp, ignore_errors=True)
                if isinstance(err, OSError):
                    raise self._cannot_write(err) from None
                raise
            return False
        shutil.rmtree(self.tmp, ignore_errors=True)
        if isinstance(exc, OSError):  # a file that could not be written: the old folder is untouched
            raise self._cannot_write(exc) from None
        return False

    def _cannot_write(self, exc: OSError) -> UserError:
        return UserError(f"{self.option} {self.target}: cannot write the output ({_reason(exc)})")

    def _commit(self) -> None:
        files = sorted(p.name for p in self.tmp.iterdir())
        if self.mode == "merge":
            self._merge(files)
            return
        write_manifest(self.tmp, self.command, files)
        with _folder_lock(self.target.parent):  # one commit into a parent at a time
            if _identity(self.target) != self._found:
                raise UserError(
                    f"{self.option} {self.target}: another snakepath process wrote this folder while this "
                    "one was computing; this run lost the race and wrote nothing (the other's output is "
                    "kept): run it again, or give each run its own --out"
                )
            self._replace(files)

    def _replace(self, files: list[str]) -> None:
        if not self.target.exists():
            os.rename(self.tmp, self.target)
            return
        nested = [n for n in nested_outputs(self.target) if n not in files]
        if _exchange(self.tmp, self.target):  # the old folder is now at self.tmp
            old = self.tmp
        else:
            old = self.target.with_name(f".{self.target.name}{OLD}{os.getpid()}")
            os.rename(self.target, old)
            os.rename(self.tmp, self.target)
        _rescue(old, self.target, nested)
        shutil.rmtree(old, ignore_errors=True)

    def _merge(self, files: list[str]) -> None:
        """Write beside files that stay (``--force``, or ``plot`` into its run's folder): mark
        the folder partial, move each new file in with ``os.replace``, mark it complete. Nothing
        but the files written is replaced or removed."""
        for name in files:
            if (self.target / name).is_dir():
                raise UserError(
                    f"{self.option} {self.target}: {name} is a folder where snakepath writes a file; "
                    "remove it or choose another folder"
                )
        previous = read_manifest(self.target)
        listed = set(previous["files"]) - {MANIFEST} if previous else set()
        command = previous.get("command", self.command) if self.update and previous else self.command
        self.target.mkdir(parents=True, exist_ok=True)
        write_manifest(self.target, command, listed | set(files), status="partial")
        for name in files:
            os.replace(self.tmp / name, self.target / name)
        write_manifest(self.target, command, listed | set(files))
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _remove_stale_partials(self) -> None:
        """Partial and old folders of earlier runs into the same target whose process is gone
        (an old folder is put back if the target is missing; nested outputs are kept)."""
        for marker in (PARTIAL, OLD):
            prefix = f".{self.target.name}{marker}"
            try:
                entries = sorted(self.target.parent.glob(f"{prefix}*"))
            except OSError:
                return
            for entry in entries:
                pid = entry.name[len(prefix) :].split("-")[0]
                if not pid.isdigit() or _alive(int(pid)):
                    continue
                if marker == OLD and not self.target.exists():
                    os.rename(entry, self.target)  # killed between the two renames: undo
                    continue
                if self.target.is_dir():
                    _rescue(entry, self.target, nested_outputs(entry))
                shutil.rmtree(entry, ignore_errors=True)


def _identity(folder: FilePath):
    """``(device, inode)`` of ``folder``, None when it does not exist."""
    try:
        st = os.stat(folder)
    except OSError:
        return None
    return (st.st_dev, st.st_ino)


class _folder_lock:
    """An exclusive ``flock`` on a folder (POSIX; elsewhere nothing), for one block."""

    def __init__(self, folder: FilePath):
        self.folder = folder
        self.fd = None

    def __enter__(self):
        try:
            import fcntl

            self.fd = os.open(self.folder, os.O_RDONLY)
            fcntl.flock(self.fd, fcntl.LOCK_EX)
        except (ImportError, OSError):  # pragma: no cover - not POSIX, or not lockable: unlocked
            if self.fd is not None:
                os.close(self.fd)
            self.fd = None
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            os.close(self.fd)  # releases the lock
        return False


def nested_outputs(folder: FilePath) -> list[str]:
    """Sub-folders of ``folder`` that are snakepath output folders themselves (``--out
    out/sweep`` inside ``--out out``): kept when ``folder`` is replaced."""
    try:
        return sorted(e.name for e in folder.iterdir() if e.is_dir() and read_manifest(e) is not None)
    except OSError:
        return []


def _rescue(source: FilePath, target: FilePath, names) -> None:
    for name in names:
        if not (target / name).exists():
            os.rename(source / name, target / name)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exchange(a: FilePath, b: FilePath) -> bool:
    """Swap two paths in one step (Linux ``renameat2(RENAME_EXCHANGE)``); False if unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE)
    return rc == 0


def _reason(exc: OSError) -> str:
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or exc}{where}"


#: seconds ``--dask`` waits for its scheduler by default
DEFAULT_DASK_TIMEOUT_S = 10.0


def add_parallel_options(p) -> None:
    """``--workers``, ``--dask`` and ``--dask-timeout``: where a subcommand's runs go."""
    p.add_argument("--workers", type=int, default=None, help="local processes (default: usable cores)")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="run on this Dask scheduler instead")
    p.add_argument(
        "--dask-timeout", type=float, default=DEFAULT_DASK_TIMEOUT_S, metavar="S",
        help=f"give up connecting to --dask after S seconds (default: {DEFAULT_DASK_TIMEOUT_S:g})",
    )  # fmt: skip


def check_workers(args) -> None:
    """A one-line :class:`UserError` for ``--workers`` below 1."""
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be >= 1 (got {args.workers})")


def connect_dask(address: str, timeout: float):
    """A Dask client for ``address``, or a one-line :class:`UserError` after ``timeout`` s."""
    if not timeout > 0 or timeout == float("inf"):
        raise UserError(f"--dask-timeout must be a finite number of seconds > 0 (got {timeout})")
    try:
        from dask.distributed import Client
    except ImportError:
        from .._extras import needs_extra

        raise UserError(needs_extra("--dask", "dask", "Dask")) from None
    try:
        return Client(address, timeout=timeout)
    except Exception as exc:  # OSError, TimeoutError, ValueError (bad address): all a user's to fix
        reason = " ".join(str(exc).split()) or type(exc).__name__
        if len(reason) > 160:
            reason = reason[:157] + "..."
        raise UserError(
            f"--dask {address}: cannot reach the Dask scheduler within {timeout:g} s ({reason}); "
            "check the address, or raise --dask-timeout"
        ) from None


def dask_client(args):
    """The client of ``--dask`` (None without it); see :func:`connect_dask`."""
    return connect_dask(args.dask, args.dask_timeout) if args.dask else None


def add_output_options(p, default: str, holds: str = "runs.jsonl") -> None:
    """``--out`` (a resumable output folder, ``default``) and ``--force``."""
    p.add_argument(
        "--out", default=default,
        help=f"output folder; holds {holds}, so the same command resumes (default: {default})",
    )  # fmt: skip
    p.add_argument(
        "--force", action="store_true", help="use a folder that holds files snakepath did not write"
    )


def open_output(args, command: str, own):
    """``--out`` and ``--dask`` of a subcommand that resumes from its folder, before any run:
    a :class:`UserError` when the folder holds files snakepath did not write or another
    subcommand's output (unless ``--force``), then the Dask client (None without ``--dask``),
    then the folder, made only once the scheduler answered.

    Returns ``(folder, client)``; the caller closes the client."""
    target = check_out(args.out)
    problem = ownership_problem(target, command, own=set(own))
    if problem and not args.force:
        refuse(target, problem, "--out")
    client = dask_client(args)
    try:
        return out_dir(args.out), client
    except BaseException:
        if client is not None:
            client.close()
        raise


def base_scenario(args) -> Scenario:
    """The scenario of ``args.scenario`` (:func:`load_scenario`) with ``--t-final`` applied."""
    return with_t_final(load_scenario(args.scenario), args.t_final)


def with_t_final(scenario: Scenario, t_final):
    if t_final is None:
        return scenario
    if not t_final > 0 or t_final == float("inf"):
        raise UserError(f"--t-final must be a finite number > 0 (got {t_final})")
    sim = scenario.simulation.model_copy(update={"t_final": float(t_final)})
    return _scenario.Scenario.from_dict(
        {**scenario.to_dict(), "simulation": sim.model_dump()}, source="--t-final"
    )


def format_value(value) -> str:
    """A metric for people: 6 significant digits, an em dash for None, lists as ``[a, b]``."""
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def format_metrics(metrics: dict) -> str:
    width = max(len(k) for k in metrics)
    return "\n".join(f"{key:<{width}}  {format_value(value)}" for key, value in metrics.items())

"""The one decorator for compiled kernels, wherever they live (model, paths, control, fast).

**Compiled on first use.** :func:`kernel` returns a :class:`Kernel`: the plain Python function
and its Numba options, nothing compiled and Numba not imported. The first call of a kernel
(from Python, or from compiled code being compiled) imports Numba and creates its dispatcher;
Numba then compiles it, or loads it from the disk cache, for the argument types of that call.
So importing a module of kernels costs what its Python does, a scenario is validated without
Numba, and a run compiles only the kernels its path, plant, controller and loop call. Inside
compiled code a :class:`Kernel` is typed as its dispatcher, so kernels call each other and
``inline="always"`` works as with ``numba.njit``.

**The cache.** Numba checks a cached kernel against its *own* source file only, so a kernel
that inlines code from another file (the fused closed loop compiles the path, control and
plant kernels into itself) could load a stale cache after that other file changed. Every
kernel of this package is therefore cached in one folder named after a digest of every source
file of the package and the Numba version: any change to any source starts a fresh cache.
The folder (:func:`cache_dir`), first that applies:

1. ``$SNAKEPATH_CACHE_DIR/numba-<digest>``;
2. ``$NUMBA_CACHE_DIR`` as Numba itself uses it (no digest folder);
3. ``<user cache>/snakepath/numba-<digest>``, ``<user cache>`` being ``$XDG_CACHE_HOME`` or
   ``~/.cache``: outside the installed package, so a read-only install (a system
   site-packages, a container image) caches too.

``snakepath warmup`` fills it ahead of the first run.

**Division by zero.** Kernels compile with Numba's ``error_model="numpy"`` unless they say
otherwise: a float division by zero gives ``inf`` or NaN, as in NumPy, instead of raising
``ZeroDivisionError``; the closed loops report such a state through their finiteness guard.
Every division then compiles without its exception branch (a first ``snakepath reproduce``
from an empty cache takes about 2 % less CPU), and every result stays bit for bit the same.

**Specialized.** :func:`specialize` copies a kernel with some of the kernels it calls by global
name replaced, in it and in every kernel it reaches that calls them: a closed loop that calls
the path projection of one path kind only (:func:`snakepath.paths.kernels.for_kind`), so a run
compiles the kernels of its own path kind and no other.

**Called by address.** A kernel that calls another compiled kernel contains a copy of its
whole call tree: Numba links the callee's code into the caller's and optimises and emits it
again, so a right-hand side called from a stepper and from an outputs kernel is compiled three
times. :func:`call_native` calls compiled code through its address instead
(:func:`native_address`, taken at run time and passed as an integer argument): the caller
compiles without the callee and stays disk-cacheable (the address is no constant of it), and
the callee is compiled once. The call is the one Numba makes between its functions (the same
calling convention and exception passing), minus inlining. The compiled loop uses it twice:
the stepper and the outputs kernel call the right-hand side by address, and the right-hand
side (:func:`snakepath.fast.loop.native_rhs`) calls the partial linearization, the control law,
the linearizing torques and the plant through addresses the loop keeps in its diagnostics
array, so none of the four is compiled into it again and they compile independently of each
other. :class:`Direct` is the other binding of the same call sites, ``call(address, *args)``
calling one kernel itself with the address unused: :func:`snakepath.fast.loop.closed_loop_rhs`,
the same body, links the four into itself for the sampled and stepped loops. Either way the
numbers are the same to the bit.

**No loop vectorizer.** Kernels compile with LLVM's loop vectorizer off (Numba's
``LOOP_VECTORIZE``, set back after each compile, so other Numba code is not affected): their loops
run over a few links, where vector code gains nothing measurable, and optimising it took about
a tenth of the LLVM time of a first run. Floating-point results do not change (without
fast-math LLVM vectorizes no floating-point sum).

**Compiled aside.** :func:`~snakepath._aside.compile_aside` compiles kernels into the disk
cache in a forked process, on the second core, while this process compiles others; this process
waits for it
before it calls one of them (from Python, from a compile, or through :func:`compiled` and
:func:`native_address`) and then loads it from the cache (Numba looks there before compiling).
A compiled loop made from an empty cache starts one (:meth:`snakepath.fast.driver.LoopDriver.aside_jobs`):
for the ground loop the partial linearization, the linearizing torques and the plant its
right-hand side calls by address, then its outputs kernel, are compiled aside while the run
compiles the path kernels and the control law (the controller's initial state needs them
first), the right-hand side and the stepper. It does nothing when the kernels are cached
already (their cache index file exists), in a worker process, on one core, or with
``SNAKEPATH_COMPILE_ASIDE=0``; each kernel has one writer, and a helper that fails or hangs
(killed after ``ASIDE_TIMEOUT`` seconds) only means that this process compiles the kernel itself.

**Interpreted.** Inside ``with interpreted():`` every kernel runs its plain Python function
(NumPy and ``math``), kernels it calls included: nothing is compiled and Numba is not imported.
Validation uses it for its few evaluations (the start point's projection onto the path, the
controller's initial state), so that checking a scenario answers at once; the numbers are the
compiled kernels' to round-off (tests/test_startup.py compares them).

This module imports nothing else of the package (the compile aside lives in
:mod:`snakepath._aside`, which imports this one), so every layer may use it.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import hashlib
import os
import types
from pathlib import Path

__all__ = [
    "Direct",
    "Kernel",
    "cache_dir",
    "call_native",
    "compiled",
    "copy_function",
    "interpreted",
    "kernel",
    "native_address",
    "registered",
    "specialize",
]

_PACKAGE = Path(__file__).resolve().parent

#: every kernel decorated so far, in order (``snakepath warmup --all`` compiles them)
_KERNELS: list[Kernel] = []

#: true inside :func:`interpreted` (per thread and per asyncio task)
_INTERPRETED = contextvars.ContextVar("snakepath_interpreted", default=False)


@contextlib.contextmanager
def interpreted():
    """Run every kernel called inside the block as plain Python: no compiling, no Numba.

    For a few evaluations (validation); a simulation inside the block would run, slowly.

    Yields
    ------
    None
    """
    token = _INTERPRETED.set(True)
    try:
        yield
    finally:
        _INTERPRETED.reset(token)


@functools.cache
def _source_digest() -> str:
    import numba

    h = hashlib.sha256(numba.__version__.encode())
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(path.relative_to(_PACKAGE)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str | None:
    if os.environ.get("SNAKEPATH_CACHE_DIR"):
        return str(Path(os.environ["SNAKEPATH_CACHE_DIR"]) / f"numba-{_source_digest()}")
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(base / "snakepath" / f"numba-{_source_digest()}")


@functools.cache
def cache_dir() -> str | None:
    """The folder of the compiled kernels' disk cache (see the module docstring), fixed at the
    first call in a process.

    Returns
    -------
    str or None
        None when ``NUMBA_CACHE_DIR`` decides (Numba's own rule).
    """
    return _cache_dir()


def __getattr__(name: str):
    if name == "CACHE_DIR":  # the folder, read once Numba is wanted (it is part of the digest)
        return cache_dir()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@functools.cache
def _numba():
    """Import Numba once and teach it to type a :class:`Kernel` as its dispatcher and a
    :class:`Direct` as its intrinsic."""
    import numba
    from numba.core.registry import cpu_target
    from numba.extending import typeof_impl

    @typeof_impl.register(Kernel)
    def _typeof_kernel(value, context):
        if _WAITING:  # compiled aside: load it from the cache once it is there
            _wait_aside(value)
        return typeof_impl(value.dispatcher, context)

    @typeof_impl.register(Direct)
    def _typeof_direct(value, context):
        if value._type is None:
            call = _direct_call(value.kernel)
            cpu_target.typing_context.refresh()  # registers the new intrinsic
            value._type = cpu_target.typing_context.resolve_value_type(call)
        return value._type

    return numba


def _without_loop_vectorizer(compile_):
    """``compile_`` (a dispatcher's ``compile``) with LLVM's loop vectorizer off meanwhile."""

    @functools.wraps(compile_)
    def compile(sig):
        config = _numba().config
        previous = config.LOOP_VECTORIZE
        config.LOOP_VECTORIZE = 0
        try:
            return compile_(sig)
        finally:
            config.LOOP_VECTORIZE = previous

    return compile


class Kernel:
    """A compiled kernel, created on first use:
    ``numba.njit(cache=True, error_model="numpy", **options)(py_func)``.

    Calling it calls the dispatcher; every other attribute (``signatures``, ``targetoptions``,
    ...) is the dispatcher's. ``py_func`` is the plain Python function.

    Parameters
    ----------
    py_func : callable
        The function to compile.
    options : dict
        Keyword arguments of ``numba.njit`` (``cache=True`` is added).
    """

    def __init__(self, py_func, options: dict):
        self.py_func = py_func
        self.options = options
        self._dispatcher = None
        functools.update_wrapper(self, py_func)

    @property
    def dispatcher(self):
        """The Numba dispatcher (created, not compiled, on first access)."""
        if self._dispatcher is None:
            numba = _numba()
            folder = cache_dir()
            previous = numba.config.CACHE_DIR
            if folder is not None:  # read by numba when the dispatcher is created
                numba.config.CACHE_DIR = folder
            try:
                options = {"error_model": "numpy", **self.options}
                dispatcher = numba.njit(cache=True, **options)(self.py_func)
            finally:
                numba.config.CACHE_DIR = previous
            dispatcher.compile = _without_loop_vectorizer(dispatcher.compile)
            self._dispatcher = dispatcher
        return self._dispatcher

    def __call__(self, *args, **kwargs):
        if _INTERPRETED.get():
            return self.py_func(*args, **kwargs)
        if _WAITING:  # compiled aside: load it once it is there
            _wait_aside(self)
        return (self._dispatcher or self.dispatcher)(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__") or name in ("_dispatcher", "py_func", "options"):
            raise AttributeError(name)
        return getattr(self.dispatcher, name)

    def __repr__(self) -> str:
        state = "created" if self._dispatcher is not None else "not yet created"
        return f"<kernel {self.py_func.__module__}.{self.py_func.__qualname__} ({state})>"


class Direct:
    """``call(address, *args)``: the kernel ``k`` called with ``args``, the address unused.

    A call site written for :func:`call_native` (``call(address, *args)``) calls ``k`` itself
    when ``Direct(k)`` stands where the intrinsic would: code written once compiles either way,
    linked to ``k`` (this) or calling the compiled code at an address (:func:`call_native`).
    In compiled code the call is a plain call of ``k``, no Numba-IR inlining.

    Parameters
    ----------
    k : Kernel
        The kernel to call.
    """

    def __init__(self, k: Kernel):
        self.kernel = k
        self._type = None

    def __call__(self, address, *args):
        return self.kernel(*args)

    def __repr__(self) -> str:
        return f"Direct({self.kernel!r})"


def _direct_call(k: Kernel):
    """The intrinsic of :class:`Direct` ``(k)``: ``call(address, *args) -> k(*args)``."""
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def call(typingctx, address, *args):
        fnty = typingctx.resolve_value_type(k)
        sig = typingctx.resolve_function_type(fnty, tuple(args), {})
        if sig is None:
            return None

        def codegen(context, builder, signature, llargs):
            values = cgutils.unpack_tuple(builder, llargs[1], len(args))
            return context.get_function(fnty, sig)(builder, values)

        return sig.return_type(address, types.StarArgTuple(args)), codegen

    return call


def kernel(func=None, **options):
    """Decorate a compiled kernel: ``numba.njit(cache=True, error_model="numpy", **options)``,
    created on first use.

    Parameters
    ----------
    func : callable, optional
        The function (``@kernel``); without it, ``@kernel(**options)``.
    **options
        Keyword arguments of ``numba.njit`` (``inline="always"``, ...).

    Returns
    -------
    Kernel or callable
        The kernel, or the decorator when ``func`` is None.
    """

    def wrap(f):
        k = Kernel(f, options)
        _KERNELS.append(k)
        return k

    return wrap if func is None else wrap(func)


def registered() -> tuple[Kernel, ...]:
    """Every kernel of the modules imported so far, in the order they were decorated, and the
    copies :func:`specialize` has made so far.

    Returns
    -------
    tuple of Kernel
    """
    return tuple(_KERNELS)


def _global_names(code) -> set[str]:
    """The names a code object (and the code nested in it) may read as globals."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _global_names(const)
    return names


def _callees(k: Kernel) -> dict[str, object]:
    """``name -> value`` of the globals ``k``'s function reads."""
    g = k.py_func.__globals__
    return {name: g[name] for name in _global_names(k.py_func.__code__) if name in g}


#: (kernel, suffix) -> its specialized copy (or the kernel itself when nothing changes)
_SPECIALIZED: dict = {}


def _reaches(k: Kernel, names, seen: set) -> bool:
    if id(k) in seen:
        return False
    seen.add(id(k))
    callees = _callees(k)
    return any(n in callees for n in names) or any(
        isinstance(v, (Kernel, Direct)) and _reaches(v.kernel if isinstance(v, Direct) else v, names, seen)
        for v in callees.values()
    )


def copy_function(f, glob: dict, name: str, qualname: str | None = None):
    """``f`` with the globals ``glob``, named ``name``: the same code, defaults, closure,
    module and docstring (a kernel made from it is cached under its own name).

    Parameters
    ----------
    f : function
        The function to copy.
    glob : dict
        The copy's globals.
    name : str
        Its name.
    qualname : str, optional
        Its qualified name (default: ``name``).

    Returns
    -------
    function
    """
    copy = types.FunctionType(f.__code__, glob, name, f.__defaults__, f.__closure__)
    copy.__qualname__ = qualname or name
    copy.__module__ = f.__module__
    copy.__doc__ = f.__doc__
    return copy


def specialize(k: Kernel, replace: dict[str, Kernel], suffix: str) -> Kernel:
    """``k`` with the kernels named in ``replace`` (global names) swapped, down the calls.

    Every kernel ``k`` reaches through the globals of its module (not through a module
    attribute such as ``K.control_law``) and that reaches a replaced name is copied too, with
    the same replacements; the replacements themselves are specialized the same way. The copy
    of a function ``f`` is named ``f__<suffix>`` (its own disk cache entry) and made once.

    Parameters
    ----------
    k : Kernel
        The kernel to copy.
    replace : dict of str to Kernel
        Global name -> the kernel to call instead.
    suffix : str
        Names the specialization (one per ``replace``: the same suffix must always mean the
        same replacements).

    Returns
    -------
    Kernel
        The copy, or ``k`` itself when it reaches none of the names.
    """
    key = (k, suffix)
    if key in _SPECIALIZED:
        return _SPECIALIZED[key]
    if not _reaches(k, replace, set()):
        _SPECIALIZED[key] = k
        return k
    swapped = {}
    for name, value in _callees(k).items():
        if name in replace:
            swapped[name] = specialize(replace[name], replace, suffix)
        elif isinstance(value, Kernel):
            swapped[name] = specialize(value, replace, suffix)
        elif isinstance(value, Direct):
            copy = specialize(value.kernel, replace, suffix)
            swapped[name] = value if copy is value.kernel else Direct(copy)
    f = k.py_func
    glob = {**f.__globals__, **{n: v for n, v in swapped.items() if v is not f.__globals__.get(n)}}
    copy = copy_function(f, glob, f"{f.__name__}__{suffix}", f"{f.__qualname__}__{suffix}")
    _SPECIALIZED[key] = Kernel(copy, k.options)
    _KERNELS.append(_SPECIALIZED[key])
    return _SPECIALIZED[key]


def _numba_type(spec: str):
    """The Numba type named by ``spec`` (``"int64"``, ``"none"``, ``"UniTuple(float64, 3)"``)."""
    numba = _numba()
    return eval(spec, {"__builtins__": {}}, vars(numba.types))  # noqa: S307 - type names only


@functools.cache
def call_native(restype: str = "int64"):
    """The intrinsic ``call(address, *args) -> restype``: a call of the compiled function at
    ``address`` (:func:`native_address`) with Numba's own calling convention, from compiled code.

    A kernel that calls another through an address taken at run time does not link the
    callee's code into its own: it compiles (and is cached on disk) without it, and the callee
    is compiled once however many kernels call it. The callee must have been compiled for
    exactly the types of ``args`` and return ``restype`` (:func:`native_address` checks the
    latter); an exception it raises passes to the caller as from a direct call.

    Parameters
    ----------
    restype : str
        The callee's return type, a Numba type spelled as in ``numba.types``: ``"int64"``,
        ``"none"``, ``"UniTuple(float64, 3)"``.

    Returns
    -------
    numba.extending.intrinsic
    """
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    result = _numba_type(restype)

    @intrinsic
    def call(typingctx, address, *args):
        if not isinstance(address, types.Integer):
            return None
        sig = result(address, types.StarArgTuple(args))

        def codegen(context, builder, signature, llargs):
            argtypes = tuple(signature.args[1])
            fnty = context.call_conv.get_function_type(result, argtypes)
            fn = builder.inttoptr(llargs[0], fnty.as_pointer())
            values = cgutils.unpack_tuple(builder, llargs[1], len(argtypes))
            status, res = context.call_conv.call_function(builder, fn, result, argtypes, values)
            with cgutils.if_unlikely(builder, status.is_error):
                context.call_conv.return_status_propagate(builder, status)
            return res

        return sig, codegen

    return call


#: (kernel, argument types) -> the address of its compiled code
_ADDRESSES: dict = {}


def compiled(k: Kernel, *args):
    """``k`` compiled (or loaded from the disk cache) for the types of ``args``, now; after the
    process aside when that one compiles it (:func:`snakepath._aside.compile_aside`).

    Parameters
    ----------
    k : Kernel
        The kernel.
    *args
        Example arguments (only their Numba types matter; a Numba type stands for itself,
        e.g. ``numba.types.literal(0)``).

    Returns
    -------
    numba.core.compiler.CompileResult
    """
    numba = _numba()
    argtypes = tuple(a if isinstance(a, numba.types.Type) else numba.typeof(a) for a in args)
    if _WAITING:
        _wait_aside(k)
    dispatcher = k.dispatcher
    dispatcher.compile(argtypes)
    return dispatcher.overloads[argtypes]


def native_address(k: Kernel, *args, restype: str = "int64") -> int:
    """The address of ``k`` compiled (or loaded from the disk cache) for the types of
    ``args``, for :func:`call_native`.

    Parameters
    ----------
    k : Kernel
        A kernel returning ``restype``.
    *args
        Example arguments (only their Numba types matter; a Numba type stands for itself,
        e.g. ``numba.types.literal(0)``).
    restype : str
        Its return type (as :func:`call_native`'s).

    Returns
    -------
    int
        The address of the compiled function (Numba's calling convention).
    """
    numba = _numba()
    argtypes = tuple(a if isinstance(a, numba.types.Type) else numba.typeof(a) for a in args)
    key = (id(k), argtypes)
    if key not in _ADDRESSES:
        cres = compiled(k, *argtypes)
        if cres.signature.return_type != _numba_type(restype):
            raise TypeError(f"{k!r} returns {cres.signature.return_type}, not {restype}")
        _ADDRESSES[key] = (k, cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name))
    return _ADDRESSES[key][1]


#: id(kernel) -> the Aside compiling it (a compile of it here waits for that one;
#: :func:`snakepath._aside.compile_aside`)
_WAITING: dict = {}


def _wait_aside(k) -> None:
    """Return once the process aside compiling ``k`` (if one is) has it in the disk cache."""
    aside = _WAITING.get(id(k))
    if aside is not None:
        aside.wait_for(k)

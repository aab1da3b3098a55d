"""Compile the ROS-free cores with numba: one source, run as Python or as machine code.

The models (plant, paths, guidance, laws, metrics, the closed loop) are plain scalar Python
that imports no compiler. The nodes call them as Python; :func:`compiled` hands a function
to numba together with every core function it calls (their clones, with the callees bound
to compiled ones), so the closed loop of ``auv-offline`` and ``auv-campaign`` runs the very
same source as machine code. numba is imported only here, on first use.

Compiled code is cached on disk (docs/engine.md): in ``$AUV_CACHE_DIR``, else
``$XDG_CACHE_HOME/auv_suite`` or ``~/.cache/auv_suite``, in a folder named by a hash of
every compiled source file and the numba version, so editing any core compiles afresh and a
read-only install still works (nothing is written next to the sources).
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import tempfile
import time
import types
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

ENV_CACHE = "AUV_CACHE_DIR"
ENV_ENGINE = "AUV_ENGINE"  # "compiled" (default) or "python": run the closed loop interpreted
STALE_DAYS = 30.0  # cache folders of other sources unused this long are removed


class CompileError(RuntimeError):
    """numba is missing or failed on a core."""


def engine_mode(environ: Mapping[str, str] = os.environ) -> str:
    """``compiled`` or ``python`` from ``AUV_ENGINE``; anything else is an error naming it."""
    mode = environ.get(ENV_ENGINE, "compiled")
    if mode not in ("compiled", "python"):
        raise CompileError(f"{ENV_ENGINE}={mode!r}: expected 'compiled' or 'python'")
    return mode


def _callees(fn: types.FunctionType) -> dict[str, types.FunctionType]:
    """The plain Python functions ``fn`` names as globals (the cores it calls)."""
    g = fn.__globals__
    return {name: g[name] for name in fn.__code__.co_names
            if isinstance(g.get(name), types.FunctionType)}


def _key(f: types.FunctionType) -> str:
    code = f.__code__
    return f"{code.co_filename}:{code.co_firstlineno}:{code.co_name}"


def call_graph(fn: types.FunctionType, bindings: Mapping[str, Any] | None = None
               ) -> tuple[list[str], list[str]]:
    """(source files, call edges) of ``fn`` with ``bindings`` and every function it reaches;
    an edge is 'caller name -> callee', each function named by file, line and name."""
    root = bind(fn, dict(bindings or {}))
    seen: set[types.FunctionType] = set()
    edges: set[str] = set()
    todo = [root]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        for name, callee in _callees(f).items():
            edges.add(f"{_key(f)} {name} -> {_key(callee)}")
            todo.append(callee)
    return sorted({f.__code__.co_filename for f in seen}), sorted(edges)


def source_files(fn: types.FunctionType, bindings: Mapping[str, Any] | None = None
                 ) -> list[str]:
    """Every source file of ``fn`` and of the functions it reaches (bindings included)."""
    return call_graph(fn, bindings)[0]


def cache_dir(files: list[str], version: str, environ: Mapping[str, str] = os.environ,
              graph: Sequence[str] = ()) -> Path:
    """The cache folder for these sources: named by a hash of their contents, the call graph
    (which function each name is bound to: the disk cache tells compiled code apart by
    function and argument types only) and ``version``."""
    h = hashlib.sha256(f"{version} {sys.version}".encode())
    for name in (*files, __file__):  # this file too: it sets the compile options
        h.update(name.encode())
        h.update(Path(name).read_bytes())
    for edge in graph:
        h.update(edge.encode())
    root = environ.get(ENV_CACHE)
    if not root:
        base = environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "auv_suite")
    folder = Path(root) / f"numba-{h.hexdigest()[:16]}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError:  # an unwritable home: a per-user folder in the temporary directory
        folder = Path(tempfile.gettempdir()) / f"auv_suite-{os.getuid()}" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    _prune(folder)
    return folder


def _prune(keep: Path) -> None:
    """Remove the cache folders of other sources unused for STALE_DAYS."""
    now = time.time()
    for other in keep.parent.glob("numba-*"):
        try:
            if other != keep and now - other.stat().st_mtime > STALE_DAYS * 86400:
                for f in sorted(other.rglob("*"), reverse=True):
                    f.rmdir() if f.is_dir() else f.unlink()
                other.rmdir()
        except OSError:
            pass
    os.utime(keep)


def bind(fn: types.FunctionType, bindings: Mapping[str, Any]) -> types.FunctionType:
    """A copy of ``fn`` whose global names in ``bindings`` refer to the given objects."""
    g = dict(fn.__globals__)
    g.update(bindings)
    out = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
    out.__qualname__, out.__module__, out.__doc__ = fn.__qualname__, fn.__module__, fn.__doc__
    return out


@functools.cache
def _numba() -> Any:
    try:
        import numba
    except ImportError:
        raise CompileError("the compiled closed loop needs numba (pip install numba); "
                           f"{ENV_ENGINE}=python runs it interpreted, ~100x slower") from None
    return numba


def inlined(fn: types.FunctionType) -> bool:
    """Whether a callee is inlined into its caller (the default) or compiled as a function of
    its own: a core sets ``fn.compile_inline = False`` where inlining every call site costs
    more compile time than the calls cost at run time (docs/engine.md)."""
    return bool(getattr(fn, "compile_inline", True))


@functools.cache
def _jit(fn: types.FunctionType, bindings: tuple[tuple[str, Any], ...], folder: str,
         inline: bool = False) -> Any:
    numba = _numba()
    numba.core.config.CACHE_DIR = folder
    clone = bind(fn, dict(bindings))
    for name, callee in _callees(clone).items():
        clone.__globals__[name] = _jit(callee, (), folder, inlined(callee))
    return numba.njit(cache=True, error_model="numpy",
                      inline="always" if inline else "never")(clone)


def numba_version() -> str:
    """The installed numba's version, read without importing it ('' if it is missing)."""
    from importlib import metadata

    try:
        return metadata.version("numba")
    except metadata.PackageNotFoundError:
        return ""


def is_cached(fn: types.FunctionType, bindings: Mapping[str, Any] | None = None) -> bool:
    """Whether the disk cache already holds compiled code of ``fn`` with ``bindings`` (it may
    still lack a signature never called)."""
    version = numba_version()
    if not version:
        return False
    files, graph = call_graph(fn, bindings)
    folder = cache_dir(files, version, graph=graph)
    return any(folder.rglob(f"*{fn.__name__}*.nbi"))


def compiled(fn: Callable[..., Any], bindings: Mapping[str, Any] | None = None) -> Any:
    """numba's compiled ``fn`` (a dispatcher: call it like ``fn``), every core it calls
    compiled with it; ``bindings`` rebind global names of ``fn`` (e.g. the law it runs).

    Specialisations that share a source must differ in their argument types (each law has
    its own parameter type), since the disk cache tells them apart by their signature.
    """
    if not isinstance(fn, types.FunctionType):
        raise TypeError(f"compiled() takes a plain function, got {fn!r}")
    bindings = dict(bindings or {})
    _numba()  # a clear error first when numba is missing
    files, graph = call_graph(fn, bindings)
    folder = cache_dir(files, numba_version(), graph=graph)
    return _jit(fn, tuple(sorted(bindings.items())), str(folder))

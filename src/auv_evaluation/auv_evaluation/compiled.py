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
from typing import Any, Callable, Mapping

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


def source_files(fn: types.FunctionType, bindings: Mapping[str, Any] = {}) -> list[str]:
    """Every source file of ``fn`` and of the functions it reaches (bindings included)."""
    seen: set[types.FunctionType] = set()
    todo = [fn, *(v for v in bindings.values() if isinstance(v, types.FunctionType))]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo.extend(_callees(f).values())
    return sorted({f.__code__.co_filename for f in seen})


def cache_dir(files: list[str], version: str, environ: Mapping[str, str] = os.environ) -> Path:
    """The cache folder for these sources: named by their content hash and ``version``."""
    h = hashlib.sha256(f"{version} {sys.version}".encode())
    for name in files:
        h.update(name.encode())
        h.update(Path(name).read_bytes())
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


@functools.cache
def _jit(fn: types.FunctionType, bindings: tuple[tuple[str, Any], ...], folder: str) -> Any:
    numba = _numba()
    numba.core.config.CACHE_DIR = folder
    clone = bind(fn, dict(bindings))
    for name, callee in _callees(clone).items():
        clone.__globals__[name] = _jit(callee, (), folder)
    return numba.njit(cache=True, error_model="numpy")(clone)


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
    folder = cache_dir(source_files(fn, dict(bindings or {})), version)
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
    folder = cache_dir(source_files(fn, bindings), numba_version())
    return _jit(fn, tuple(sorted(bindings.items())), str(folder))

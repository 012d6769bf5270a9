"""numba's on-disk cache kept in step with every source a kernel's machine code is built from.

``@njit(cache=True)`` checks only the file that defines a function: a kernel compiled with helpers inlined from
another module (``groups.kernels``), or with constants frozen from one (the series coefficients of
``groups.se3``), would keep its old machine code after an edit there. ``guard(__name__)``, called at the end of
every module that defines kernels, prevents that: it fingerprints the module's sources (``fingerprint``) and, when
the fingerprint stored next to the module's cache files differs, deletes those cache files before numba reads
them (numba loads a cache entry on a function's first call, never at import), then stores the new fingerprint.

The fingerprint is derived, never listed: starting from the guarded module it follows every numba function in a
module's globals to the module defining it, and every module of the same package imported as a name that
defines numba functions, and hashes each module's source together with the value of each of its numeric
globals (numbers, arrays, tuples and lists of them: what numba freezes into machine code).
"""

from __future__ import annotations

import hashlib
import inspect
import sys
from pathlib import Path
from types import ModuleType

import numpy as np

_SUFFIX = ".sources"  # <module stem>.sources, next to <module stem>.<function>-<line>.pyXY.nbi / .nbc


def _dispatchers(module: ModuleType) -> list:
    """The numba functions defined in ``module`` (not those it imports)."""
    from numba.core.dispatcher import Dispatcher

    return [v for v in vars(module).values() if isinstance(v, Dispatcher) and v.py_func.__module__ == module.__name__]


def _constant(value: object) -> bytes | None:
    if isinstance(value, bool | int | float | complex):
        return repr(value).encode()
    if isinstance(value, np.ndarray) and value.dtype != object:
        return repr((value.dtype.str, value.shape)).encode() + np.ascontiguousarray(value).tobytes()
    if isinstance(value, tuple | list) and all(isinstance(x, bool | int | float | complex) for x in value):
        return repr(value).encode()
    return None


def dependencies(module: ModuleType) -> list[ModuleType]:
    """The guarded module and every module its numba functions and frozen constants come from, sorted by name."""
    from numba.core.dispatcher import Dispatcher

    package = module.__name__.split(".")[0]
    found: dict[str, ModuleType] = {}
    stack = [module]
    while stack:
        mod = stack.pop()
        if mod.__name__ in found:
            continue
        found[mod.__name__] = mod
        for value in vars(mod).values():
            if isinstance(value, Dispatcher):
                owner = sys.modules.get(value.py_func.__module__)
                if owner is not None:
                    stack.append(owner)
            elif isinstance(value, ModuleType) and value.__name__.split(".")[0] == package and _dispatchers(value):
                stack.append(value)
    return [found[name] for name in sorted(found)]


def fingerprint(module: ModuleType) -> str:
    """sha256 of the sources and numeric globals of ``dependencies(module)``."""
    h = hashlib.sha256()
    for mod in dependencies(module):
        h.update(mod.__name__.encode() + b"\0" + inspect.getsource(mod).encode() + b"\0")
        for name in sorted(vars(mod)):
            data = _constant(vars(mod)[name])
            if data is not None and not name.startswith("__"):
                h.update(name.encode() + b"=" + data + b"\0")
    return h.hexdigest()


def cache_dir(module: ModuleType) -> Path | None:
    """Where numba keeps the module's cache files (its own locator's choice), or None without cached functions."""
    for d in _dispatchers(module):
        cache = getattr(d, "_cache", None)
        path = getattr(cache, "cache_path", None)
        if path:
            return Path(path)
    return None


def guard(name: str) -> bool:
    """Delete the cache files of module ``name`` if they were built from other sources; True when it did."""
    module = sys.modules[name]
    where = cache_dir(module)
    if where is None:
        return False
    stem = Path(str(module.__file__)).stem
    stamp = where / (stem + _SUFFIX)
    current = fingerprint(module)
    try:
        if stamp.read_text() == current:
            return False
    except OSError:
        pass
    try:
        for pattern in (f"{stem}.*.nbi", f"{stem}.*.nbc"):
            for f in where.glob(pattern):
                f.unlink(missing_ok=True)
        where.mkdir(parents=True, exist_ok=True)
        stamp.write_text(current)
    except OSError:  # a read-only install: numba cannot write its cache there either
        pass
    return True

"""numba's disk cache for compiled closures, keyed the same way in every process.

granlib builds most of its compiled code in factories (a step function around a right-hand
side, a chain's kernels for ``n`` links), so the compiled function is a closure.  numba keys a
cached closure on the pickle of its cell contents (``numba.core.caching._CacheImpl``'s
``_index_key``), and that pickle is not a property of the values: a numba dispatcher in a cell
pickles with a random id of its process, and a Python function in a cell pickles with its code
object's constants, whose sharing (and so the pickle's memo references) differs between a module
compiled from source and one loaded from its ``.pyc``.  Measured on numba 0.68: the tableau run
of :mod:`granlib.studies.interpretations` was compiled afresh in every process (6.7 s of CPU each, a
new entry in its cache index each time), and each chain kernel of 2 to 6 links twice, once per
kind of import (``make book`` right after a clone compiles from source).

:func:`jit` is ``numba.njit(cache=True)`` with the cache's index key built from a fingerprint of
the cell contents instead (:func:`fingerprint`: numbers, strings, arrays and tuples by value;
functions and dispatchers by their module, name, bytecode, constants and own cells), the rest
of the key as numba makes it (signature, target machine, bytecode).  A change of a function that
a closure calls through a cell changes its bytecode or constants, hence the key; a change of a
module's source changes the cache folder (``granlib.numba_cache_key``).
"""

from __future__ import annotations

import hashlib
import types

import numba
import numpy as np
from numba.core.caching import FunctionCache
from numba.core.serialize import dumps

__all__ = ["jit", "fingerprint"]


def fingerprint(value) -> bytes:
    """A digest of ``value`` that is the same in every process for the same value: what a
    compiled closure's cell holds (see the module's notes)."""
    digest = hashlib.sha256()
    _feed(digest, value, set())
    return digest.digest()


def _feed(digest, value, seen):
    update = digest.update
    if value is None or isinstance(value, (bool, int, float, complex, str, bytes)):
        update(repr((type(value).__name__, value)).encode())
    elif isinstance(value, (tuple, list)):
        update(f"{type(value).__name__}[{len(value)}](".encode())
        for item in value:
            _feed(digest, item, seen)
        update(b")")
    elif isinstance(value, dict):
        update(f"dict[{len(value)}](".encode())
        for key in sorted(value, key=repr):
            _feed(digest, key, seen)
            _feed(digest, value[key], seen)
        update(b")")
    elif isinstance(value, (np.ndarray, np.generic)):
        array = np.asarray(value)
        update(f"ndarray {array.dtype.str} {array.shape}".encode())
        update(np.ascontiguousarray(array).tobytes())
    elif isinstance(value, types.ModuleType):
        update(f"module {value.__name__}".encode())
    elif id(value) in seen:  # a function that reaches itself through its cells
        update(f"again {getattr(value, '__qualname__', '')}".encode())
    elif hasattr(value, "py_func") and isinstance(value.py_func, types.FunctionType):
        seen.add(id(value))  # a numba dispatcher: the function it compiles, and how
        update(b"dispatcher ")
        _feed(digest, repr(sorted(getattr(value, "targetoptions", {}).items())), seen)
        _feed(digest, value.py_func, seen)
    elif isinstance(value, types.FunctionType):
        seen.add(id(value))
        update(f"function {value.__module__}.{value.__qualname__}".encode())
        _feed_code(digest, value.__code__, seen)
        _feed(digest, value.__defaults__, seen)
        cells = value.__closure__ or ()
        _feed(digest, tuple(c.cell_contents for c in cells), seen)
    else:  # anything else as numba keys it (no such value is in granlib's cells today)
        update(f"pickle {type(value).__qualname__} ".encode())
        update(dumps(value))


def _feed_code(digest, code, seen):
    digest.update(code.co_code)
    digest.update(repr((code.co_names, code.co_varnames, code.co_freevars)).encode())
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            _feed_code(digest, const, seen)
        else:
            _feed(digest, const, seen)


class _StableCache(FunctionCache):
    """numba's cache of a compiled function, its index key built from :func:`fingerprint`."""

    def _index_key(self, sig, codegen):
        func = self._py_func
        cells = b"" if func.__closure__ is None else fingerprint(
            tuple(c.cell_contents for c in func.__closure__))
        return (sig, codegen.magic_tuple(), (hashlib.sha256(func.__code__.co_code).hexdigest(),
                                             cells.hex()))


def jit(func):
    """Compile ``func`` with numba in nopython mode, cached on disk under a key that is the
    same in every process (see the module's notes)."""
    dispatcher = numba.njit(cache=True)(func)
    dispatcher._cache = _StableCache(dispatcher.py_func)
    return dispatcher

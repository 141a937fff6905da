"""numba's on-disk cache, keyed on everything a compiled function compiles in.

numba keys a cached function on the content of the one file that defines it. A compiled function
carries the machine code of every function it calls, so an edit to a helper in another file
(``common/traces.py``, say) would leave the step functions that call it running their old code
from the cache. Two rules close that gap:

- every function defined in this package, and every loop compiled by
  :func:`sb3_traces.compiled.binding.bind` (wherever its source lives), is stamped with a hash of
  *all* the package's sources: any edit recompiles everything that depends on the package;
- a bound loop's entry is also keyed on :func:`content_key` of the loop and of every value bound
  into it: for a function defined outside the package (a learner written in a test, a benchmark,
  a user's own file) that is its code, the code of every function it calls (recursively, through
  globals, closures and module attributes) and the constants it reads. What cannot be keyed that
  way (an object of unknown kind) makes the key ``None``, and the loop is then compiled in memory
  only, never loaded from disk.

:func:`install` puts the locators in front of numba's own, and makes an index that no longer
unpickles (it names a type since removed) a cache miss; ``sb3_traces/__init__.py`` calls it before
any compiled function is defined (numba picks a function's locator when it is decorated).
"""

from __future__ import annotations

import enum
import hashlib
import pathlib
import pickle
import sys
import types
from typing import Any

import numpy as np
from numba.core import caching

PACKAGE_ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGE_NAME = PACKAGE_ROOT.name
#: attribute set on a function whose cache must follow the package's sources wherever it is defined
DEPENDS_ON_PACKAGE = "__sb3_traces_depends_on_package__"
_source_hash: str | None = None
_LIBRARY_ROOTS = tuple(str(pathlib.Path(p).resolve()) for p in {sys.prefix, sys.base_prefix, sys.exec_prefix})


def package_source_hash() -> str:
    """Short hash of every ``.py`` file of the package (relative names and contents)."""
    global _source_hash
    if _source_hash is None:
        digest = hashlib.sha1()
        for path in sorted(PACKAGE_ROOT.rglob("*.py")):
            digest.update(str(path.relative_to(PACKAGE_ROOT)).encode())
            digest.update(path.read_bytes())
        _source_hash = digest.hexdigest()[:16]
    return _source_hash


# ------------------------------------------------------------------ content keys
class _Unkeyable(Exception):
    """A value whose compiled-in content cannot be described (the entry is then not disk-cached)."""


def _in_package(module_name: str | None) -> bool:
    return bool(module_name) and (module_name == PACKAGE_NAME or module_name.startswith(PACKAGE_NAME + "."))


def _is_library(module: types.ModuleType) -> bool:
    """A module installed with the interpreter or in the environment (numpy, math, numba): its
    content changes only with its version."""
    path = getattr(module, "__file__", None)
    if path is None:
        return True  # built in
    resolved = str(pathlib.Path(path).resolve())
    return resolved.startswith(_LIBRARY_ROOTS) or "site-packages" in resolved


def _code_names(code: types.CodeType) -> set[str]:
    """Every global or attribute name the code (and the code nested in it) refers to."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _code_names(const)
    return names


def _code_key(code: types.CodeType) -> str:
    parts = [code.co_code.hex(), repr(code.co_names), repr(code.co_varnames)]
    for const in code.co_consts:
        parts.append(_code_key(const) if isinstance(const, types.CodeType) else f"{type(const).__name__}:{const!r}")
    return "|".join(parts)


def _closure_keys(func: types.FunctionType, seen: set[int]) -> list[str]:
    return [f"{name}={_key(cell.cell_contents, seen)}" for cell, name in zip(func.__closure__ or (), func.__code__.co_freevars)]


def _function_key(func: types.FunctionType, seen: set[int]) -> str:
    if _in_package(func.__module__):  # the package's sources stamp it; what is bound into it is keyed
        package = f"package:{func.__module__}.{func.__qualname__}@{package_source_hash()}"
        return "{" + ";".join([package, *_closure_keys(func, seen)]) + "}"
    if id(func) in seen:
        return f"again:{func.__module__}.{func.__qualname__}"
    seen.add(id(func))
    parts = [f"function:{func.__module__}.{func.__qualname__}", _code_key(func.__code__)]
    names = _code_names(func.__code__)
    modules = []
    for name in sorted(names):
        if name in func.__globals__:
            value = func.__globals__[name]
            parts.append(f"{name}={_key(value, seen)}")
            if isinstance(value, types.ModuleType) and not _is_library(value) and not _in_package(value.__name__):
                modules.append(value)
    for module in modules:  # attributes read through a user module (``helpers.reward(...)``)
        for name in sorted(names):
            if name in vars(module):
                parts.append(f"{module.__name__}.{name}={_key(vars(module)[name], seen)}")
    parts += _closure_keys(func, seen)
    for default in func.__defaults__ or ():
        parts.append(_key(default, seen))
    return "{" + ";".join(parts) + "}"


def _key(value: Any, seen: set[int]) -> str:
    py_func = getattr(value, "py_func", None)
    if isinstance(py_func, types.FunctionType):  # a numba dispatcher
        if not _in_package(py_func.__module__) and hasattr(value, "_cache"):
            _outside.setdefault(id(value), value)
        return "jit" + _function_key(py_func, seen)
    if isinstance(value, types.FunctionType):
        return _function_key(value, seen)
    if value is None or isinstance(value, (bool, int, float, complex, str, bytes, np.generic, enum.Enum)):
        return f"{type(value).__name__}:{value!r}"
    if isinstance(value, (tuple, list)):
        return f"{type(value).__name__}({','.join(_key(item, seen) for item in value)})"
    if isinstance(value, np.ndarray):
        return f"array:{value.dtype}{value.shape}:{hashlib.sha1(np.ascontiguousarray(value).tobytes()).hexdigest()}"
    if isinstance(value, types.ModuleType):
        if _in_package(value.__name__):
            return f"module:{value.__name__}@{package_source_hash()}"
        return f"module:{value.__name__}:{getattr(value, '__version__', '')}"
    if isinstance(value, type):
        if _in_package(value.__module__):
            return f"class:{value.__module__}.{value.__qualname__}@{package_source_hash()}"
        module = sys.modules.get(value.__module__)
        if module is not None and _is_library(module):  # numpy.float64, a namedtuple of the library
            return f"class:{value.__module__}.{value.__qualname__}:{getattr(module, '__version__', '')}"
    module = getattr(type(value), "__module__", "")
    if module.split(".")[0] == "numba":  # numba's types (``numba.float64``) and its built-in functions
        return f"numba:{value!r}"
    if isinstance(value, (types.BuiltinFunctionType, np.ufunc)):
        return f"builtin:{getattr(value, '__module__', '')}.{value.__name__}"
    raise _Unkeyable(f"{value!r} ({type(value).__qualname__})")


#: the dispatchers defined outside the package that the running ``content_key`` call reached
_outside: dict[int, Any] = {}


def content_key(*values: Any) -> str | None:
    """A hash of everything ``values`` compile in (see the module docstring), or None when some
    part of it cannot be described (the caller must not cache on disk what it keys)."""
    _outside.clear()
    try:
        text = "\n".join(_key(value, set()) for value in values)
    except _Unkeyable:
        return None
    return hashlib.sha256(text.encode()).hexdigest()


def key_outside_dispatchers(*values: Any) -> None:
    """Key the on-disk cache of every compiled function defined outside the package that
    ``values`` call (a user's learner, its helpers) on its content as well: numba's own cache of
    such a function follows only the file defining it, and would load old code after an edit to
    a helper in another file. A function already compiled in this process keeps what it has; one
    that cannot be keyed is no longer cached on disk."""
    content_key(*values)
    for dispatcher in list(_outside.values()):
        if dispatcher.overloads or isinstance(dispatcher._cache, BoundCache):
            continue
        if isinstance(dispatcher._cache, caching.FunctionCache):
            key = content_key(dispatcher)
            dispatcher._cache = caching.NullCache() if key is None else BoundCache(dispatcher.py_func, key)
    _outside.clear()


class BoundCache(caching.FunctionCache):
    """numba's cache of one bound loop, its index keyed on :func:`content_key` of the loop and the
    values bound into it. numba's own key pickles a closure's cells, and a pickled dispatcher holds
    a name drawn afresh in every process, so a bound loop would never be found again."""

    def __init__(self, py_func: types.FunctionType, key: str) -> None:
        self._content_key = key
        super().__init__(py_func)

    def _index_key(self, sig, codegen):
        return (sig, codegen.magic_tuple(), self._content_key)


# ------------------------------------------------------------------ locators
def _depends_on_package(py_func, py_file: str) -> bool:
    try:
        inside = pathlib.Path(py_file).resolve().is_relative_to(PACKAGE_ROOT)
    except OSError:
        inside = False
    return inside or getattr(py_func, DEPENDS_ON_PACKAGE, False)


class _PackageStamp:
    """Mixin: the source stamp is the function's own file hash plus the package's."""

    def get_source_stamp(self):
        return (super().get_source_stamp(), package_source_hash())

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _depends_on_package(py_func, py_file):
            return None
        return super().from_function(py_func, py_file)


class PackageUserProvidedCacheLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR`` when set."""


class PackageInTreeCacheLocator(_PackageStamp, caching.InTreeCacheLocator):
    """``__pycache__`` beside the source (a checkout, an editable install)."""


class PackageUserWideCacheLocator(_PackageStamp, caching.UserWideCacheLocator):
    """The user's cache directory (a read-only installation)."""


LOCATORS = (PackageUserProvidedCacheLocator, PackageInTreeCacheLocator, PackageUserWideCacheLocator)


class TolerantIndexDataCacheFile(caching.IndexDataCacheFile):
    """numba's index file, read as empty when it no longer unpickles: an index written before an
    edit can name a type the package no longer defines (numba unpickles it before it compares
    the source stamp, and would raise instead of recompiling)."""

    def _load_index(self):
        try:
            return super()._load_index()
        except (AttributeError, ImportError, EOFError, pickle.UnpicklingError):
            return {}


def install() -> None:
    """Put this package's locators first in numba's list (idempotent)."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # renamed in numba 0.6x
    classes = impl._locator_classes
    for locator in reversed(LOCATORS):
        if locator not in classes:
            classes.insert(0, locator)
    caching.IndexDataCacheFile = TolerantIndexDataCacheFile

"""numba's on-disk cache, invalidated by an edit anywhere in the package.

numba keys a cached function on the content of the one file that defines it. A compiled function
carries the machine code of every function it calls, so an edit to a helper in another file
(``common/traces.py``, say) would leave the step functions that call it running their old code
from the cache. Every function defined in this package, and every runner loop compiled by
``runner.specialise.bind_learner`` (wherever its source lives), is therefore stamped with a hash
of *all* the package's sources: any edit recompiles everything that depends on the package, and
nothing stale is ever loaded.

:func:`install` puts the locators in front of numba's own, and makes an index that no longer
unpickles (it names a type since removed) a cache miss; ``sb3_traces/__init__.py`` has it run
when numba is first imported (:mod:`sb3_traces.compile_cache_hook`), before any compiled function
is defined (numba picks a function's locator when it is decorated).
"""

from __future__ import annotations

import hashlib
import pathlib
import pickle

from numba.core import caching

PACKAGE_ROOT = pathlib.Path(__file__).resolve().parent
#: attribute set on a function whose cache must follow the package's sources wherever it is defined
DEPENDS_ON_PACKAGE = "__sb3_traces_depends_on_package__"
_source_hash: str | None = None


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

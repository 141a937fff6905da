"""Installs the package's compile cache (:mod:`sb3_traces.compiled.cache`) the moment numba is
imported, by this package or anyone, so that ``import sb3_traces`` need not import numba itself.

numba picks a compiled function's cache locator when the function is decorated, so the locators
must be in place before the first ``@numba.njit(cache=True)`` of the package runs; every module of
the package that defines one imports numba first, which is when this hook runs.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from types import ModuleType


class _NumbaImportHook(importlib.abc.MetaPathFinder):
    """Finds numba as the other finders would, and runs the install right after it has loaded."""

    def find_spec(self, fullname: str, path=None, target=None):  # noqa: ANN001 (importlib's signature)
        if fullname != "numba":
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or spec.loader is None:
            return spec
        exec_module = spec.loader.exec_module

        def exec_then_install(module: ModuleType) -> None:
            exec_module(module)
            from sb3_traces.compiled import cache  # numba is loaded now: the cache imports it

            cache.install()

        spec.loader.exec_module = exec_then_install
        return spec


def install() -> None:
    """Install the compile cache now if numba is loaded, else as soon as it is (idempotent)."""
    if "numba" in sys.modules:
        from sb3_traces.compiled import cache

        cache.install()
    elif not any(isinstance(finder, _NumbaImportHook) for finder in sys.meta_path):
        sys.meta_path.insert(0, _NumbaImportHook())

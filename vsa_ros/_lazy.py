"""Package exports loaded on first use (PEP 562): a package's `__init__` names what it
offers without importing it, so that importing one light module of the package (an error
type, a constant) does not load scipy with the rest. A client process starts in a third
of the time."""

from __future__ import annotations

from collections.abc import Callable, Mapping
import importlib
import sys

__all__ = ['lazy_exports']


def lazy_exports(package: str, modules: Mapping[str, str]
                 ) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """`__getattr__`, `__dir__` and `__all__` for `package` that import each name of
    `modules` (module under the package -> its names, space-separated) when it is first
    asked for."""
    exports = {name: module for module, names in modules.items() for name in names.split()}

    def __getattr__(name: str) -> object:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        value = getattr(importlib.import_module(f'{package}.{module}'), name)
        setattr(sys.modules[package], name, value)   # later lookups skip __getattr__
        return value

    def __dir__() -> list[str]:
        return sorted(exports)

    return __getattr__, __dir__, sorted(exports)

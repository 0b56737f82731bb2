"""The geometries, one module each: a parameter class (a subclass of one of the bases in
``granflow_wf.params``) that declares its template, initial configuration, species, time series,
restart files, analysis and the files that analysis writes.

Importing this package imports every module in it, and defining a geometry class registers it:
a module dropped into this folder is a geometry of the CLI, the engine, the renderer, the
config's schema and the workflow, with no other file to edit (docs/extending.md).
"""
from __future__ import annotations

import difflib
import importlib
import pkgutil

from ..params import REGISTRY, ParamError, Params

for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_module.name}")

#: every geometry, by name
GEOMETRIES: dict[str, type[Params]] = REGISTRY


def geometry_class(name: str) -> type[Params]:
    if name not in GEOMETRIES:
        near = difflib.get_close_matches(str(name), GEOMETRIES, n=1)
        hint = f" Did you mean {near[0]!r}?" if near else ""
        raise ParamError(f"unknown geometry {name!r}.{hint} Allowed: {', '.join(GEOMETRIES)}")
    return GEOMETRIES[name]


def __getattr__(name: str) -> type[Params]:
    """``geometries.Couette``: a registered geometry's class by its class name."""
    for cls in GEOMETRIES.values():
        if cls.__name__ == name:
            return cls
    raise AttributeError(f"no geometry class {name!r} in {__name__}")

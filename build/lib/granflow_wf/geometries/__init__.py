"""The geometries, one folder each: its parameter class (``params.py``, a subclass of one of the
bases in ``granflow_wf.params``), its deck template (``deck.lmp.j2``), its analysis, figures
and rows against the paper, and the workflow rules of its figures and tables (``rules.smk``).

Importing this package imports every folder in it, and defining a geometry class registers it:
a folder dropped in here is a geometry of the CLI, the engine, the renderer, the config's schema
and the workflow, with no other file to edit (docs/extending.md).
"""
from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from ..params import REGISTRY, Params, geometry_class

for _folder in pkgutil.iter_modules(__path__):
    if _folder.ispkg:
        importlib.import_module(f"{__name__}.{_folder.name}")

#: every geometry, by name
GEOMETRIES: dict[str, type[Params]] = REGISTRY

__all__ = ["GEOMETRIES", "geometry_class", "rule_files"]


def rule_files() -> list[Path]:
    """The workflow rules of every geometry that brings figures or tables of its own: the
    ``rules.smk`` of its folder, which the Snakefile includes."""
    return sorted(Path(__file__).parent.glob("*/rules.smk"))


def __getattr__(name: str) -> type[Params]:
    """``geometries.Couette``: a registered geometry's class by its class name."""
    for cls in GEOMETRIES.values():
        if cls.__name__ == name:
            return cls
    raise AttributeError(f"no geometry class {name!r} in {__name__}")

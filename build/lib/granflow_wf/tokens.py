"""What may be written into a deck besides numbers: strings that granflow vouches for.

Only typed numbers and these can reach a deck: the renderer's ``finalize`` refuses anything
else, so no config or command-line string is ever pasted into LAMMPS input (which has a
``shell`` command and expands ``${...}`` and ``$(...)``). Here, below the geometries and the
renderer, so that a geometry can hand its template a token without importing the renderer.
"""
from __future__ import annotations

import re


class RenderError(RuntimeError):
    """A template asked for a value that may not be written into a deck."""


class Token(str):
    """A string that may be written into a deck: a choice from a fixed set, or a name that
    granflow itself wrote. Nothing else is a Token, and even a Token cannot carry a newline,
    a quote, ``$``, ``&`` or ``#``: the characters with which LAMMPS input could be extended."""

    _SAFE = re.compile(r"^[A-Za-z0-9_ ./:=+*-]*$")

    def __new__(cls, value: str):
        if not cls._SAFE.match(value):
            raise RenderError(f"refusing to write {value!r} into a deck")
        return super().__new__(cls, value)


class Trusted(str):
    """Deck text that a dialect macro wrote: every value in it has already passed the renderer's
    ``finalize``."""

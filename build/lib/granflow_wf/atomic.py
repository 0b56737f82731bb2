"""Outputs written atomically: to a temporary file beside the target, then renamed over it.

A rename within a directory is atomic on POSIX, so a crash (or a full disk) never leaves a
file under its final name that looks complete but is not: the target is either the old file,
absent, or the whole new one.
"""
from __future__ import annotations

import json
import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replacing(path: Path):
    """Yield a temporary path with the same suffix (so that writers that go by the suffix,
    such as matplotlib, choose the same format); rename it to ``path`` if the block succeeds."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path: Path, text: str) -> None:
    with replacing(path) as tmp:
        tmp.write_text(text)


def write_json(path: Path, data) -> None:
    write_text(path, json.dumps(data, indent=2) + "\n")


def to_csv(frame, path: Path) -> None:
    with replacing(path) as tmp:
        frame.to_csv(tmp, index=False)


def savefig(fig, path: Path, **kwargs) -> None:
    with replacing(path) as tmp:
        fig.savefig(tmp, **kwargs)

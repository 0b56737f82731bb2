"""Outputs written atomically: to a temporary file beside the target, then renamed over it.

A rename within a directory is atomic on POSIX, so a crash (or a full disk) never leaves a
file under its final name that looks complete but is not: the target is either the old file,
absent, or the whole new one. The temporary file is created by ``tempfile.mkstemp`` (a random
name, opened exclusively), so nothing planted beside the target (a link under a name one could
guess from the PID) is ever written through; the rename replaces a link or a hard link under
the target's own name instead of writing into the file it leads to.
"""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

# mkstemp creates its file readable by its owner only; the outputs keep the permissions a plain
# open() would give them (read once: os.umask can only be read by setting it)
_UMASK = os.umask(0)
os.umask(_UMASK)


@contextmanager
def replacing(path: Path):
    """Yield a temporary path with the same suffix (so that writers that go by the suffix,
    such as matplotlib, choose the same format); rename it to ``path`` if the block succeeds."""
    path = Path(path)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.partial-", suffix=path.suffix)
    tmp = Path(name)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
        os.close(fd)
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

"""The checksums of restart files: written once a file is whole, checked before it is used."""
from __future__ import annotations

import threading
from pathlib import Path

from .. import atomic
from ..rundir import (
    CHECKSUM,
    PACKING_STATE,
    PARAMS_FILE,
    RESTARTS,
    SHA256,
    RunDir,
    RunDirError,
    read_bytes,
    sha256_file,
)


def _owner(run_dir: Path) -> str:
    """The run a restart file belongs to: its params.json's own hash (the parameters, seed
    included, as render recorded them)."""
    return RunDir(run_dir).record[SHA256][PARAMS_FILE]


def write_checksum(path: Path) -> None:
    """The file's sha256 and the run it belongs to, beside it."""
    atomic.write_text(path.with_name(path.name + CHECKSUM), f"{sha256_file(path)} {_owner(path.parent)}\n")


def checksum_holds(path: Path) -> bool:
    """A restart file is used only when its checksum, written once it was whole, still holds,
    and it was written for this run: LAMMPS's restarts carry none, a damaged one often reads
    back as valid, and another run's restart (the same deck, another seed) would resume as if
    it were this one's."""
    sums = path.with_name(path.name + CHECKSUM)
    try:
        return read_bytes(sums).decode(errors="replace").split() == [sha256_file(path), _owner(path.parent)]
    except (FileNotFoundError, RunDirError, KeyError):  # none, a link, or a run without its record
        return False


class RestartChecksums:
    """While an engine runs: a thread that writes the checksum of each restart file once it is
    whole. The engine writes restart.a and restart.b in turn, so one is whole once the other
    has been written after it; at the end of the run, every restart is."""

    def __init__(self, run_dir: Path, every: float = 0.1):
        self.paths = [run_dir / name for name in RESTARTS]
        self.every = every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, exc_type, *exc):
        self._stop.set()
        self._thread.join()
        if exc_type is None:  # the engine finished: what it wrote last is whole too
            for path in [*self.paths, self.paths[0].with_name(PACKING_STATE)]:
                if path.exists():
                    write_checksum(path)
        else:  # stopped (Ctrl-C) or failed: a restart written before the other is whole all the same
            self._sweep()

    def _sweep(self) -> None:
        times = {p: p.stat().st_mtime_ns for p in self.paths if p.exists()}
        for p, t in times.items():
            newer = [q for q, u in times.items() if q != p and u > t]
            sums = p.with_name(p.name + CHECKSUM)
            if newer and (not sums.exists() or sums.stat().st_mtime_ns < t):
                write_checksum(p)

    def _watch(self) -> None:
        while not self._stop.wait(self.every):
            try:
                self._sweep()
            except OSError:  # a file being replaced under us: the next sweep sees it
                continue


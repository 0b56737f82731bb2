"""Where a run starts from: the newer of its own readable, whole restart files (a resume), or
a shared settled packing's final restart; and its outputs cut back to that restart's step."""
from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from ..rundir import DECK_HASH, DUMPS, PACKING_STATE, RESTARTS, RESUME_DECK, RunDir, RunDirError, read_bytes
from .checksums import checksum_holds, write_checksum
from .errors import RunError
from .probe import restart_step


@dataclass(frozen=True)
class Restart:
    """A restart file of a run directory (its name there, one of ``RESTARTS``, never user
    text) and the step it holds."""

    file: str
    step: int


def resume_point(run: RunDir | Path) -> Restart | None:
    """The newer readable restart file of a run and its step, if the deck can resume and the
    restart files are its own."""
    run = RunDir.of(run)
    run_dir = run.dir
    if not (run_dir / RESUME_DECK).exists():
        return None
    recorded = run_dir / DECK_HASH
    if not recorded.exists() or read_bytes(recorded).decode(errors="replace").strip() != run.deck_hash():
        return None
    found = [(step, name) for name in RESTARTS if (run_dir / name).exists() and checksum_holds(run_dir / name)
             and (step := restart_step(run_dir / name, run.dialect)) is not None]
    if not found:
        return None
    step, name = max(found)
    return Restart(name, step)


def _start_from_packing(run: RunDir, packing: Path) -> Restart:
    """Begin a run where its shared settled packing ended: its final restart and its series
    become the run's, as if the run had settled itself and been resumed after the settling."""
    packing, finished = check_packing(run, packing)
    shutil.copyfile(packing / PACKING_STATE, run / RESTARTS[0])
    write_checksum(run / RESTARTS[0])
    for name in run.geometry.SERIES:
        if (packing / name).exists():
            shutil.copyfile(packing / name, run / name)
    # the deck writes its final restart as its last command, at the step its record gives: read
    # there rather than by a probe's child process (about 1.5 s a run); the checksum above says
    # that the file is the one that run wrote
    return Restart(RESTARTS[0], int(finished["steps"]))


def check_packing(run: RunDir, packing: Path) -> tuple[RunDir, dict]:
    """The packing a run would start from, refused unless it is this run's, finished, and whole:
    the packing and its run.json."""
    record = run.record
    if not Path(packing).is_dir():
        raise RunError(run.dir, f"--packing {packing} is not a run directory: give the directory of a finished "
                                "settle-only run", record["params"])
    packing = RunDir(Path(packing).resolve())
    if not packing.is_done():
        raise RunError(run.dir, f"the packing {packing.dir} has not finished: run it first "
                                f"(granflow run {packing.dir})", record["params"])
    try:
        # its render files and outputs as its run left them (a hand-edited params.json is refused)
        finished = packing.verify()
    except RunDirError as err:
        raise RunError(run.dir, f"the packing {packing.dir} cannot be used: {err}", record["params"]) from None
    theirs = packing.record
    mine = json.loads(json.dumps(run.params.packing().as_dict()))
    if theirs["geometry"] != record["geometry"] or theirs["params"] != mine:
        differ = sorted(k for k in mine if theirs["params"].get(k) != mine[k])
        raise RunError(run.dir, f"{packing.dir} is not this run's packing: {', '.join(differ) or 'geometry'} differ",
                       record["params"])
    if not checksum_holds(packing / PACKING_STATE):
        raise RunError(run.dir, f"{packing / PACKING_STATE} does not match the checksum written when it was whole: "
                                f"run the packing again (granflow run {packing.dir} --overwrite)", record["params"])
    return packing, finished


def _series_step(line: bytes, f) -> int | None:
    """A time-series line starts with its step; comment lines (headers) have none."""
    fields = line.split()
    return int(fields[0]) if fields and not line.startswith(b"#") else None


def _frame_step(line: bytes, f) -> int | None:
    """A dump frame starts with ITEM: TIMESTEP and its step on the next line."""
    return int(f.readline()) if line == b"ITEM: TIMESTEP\n" else None


def _offset_after(path: Path, step: int, record_step) -> int:
    """Byte offset of the first record written after ``step``, or the file's end."""
    with open(path, "rb") as f:
        while True:
            at = f.tell()
            line = f.readline()
            if not line:
                return at
            s = record_step(line, f)
            if s is not None and s > step:
                return at


def _rewind_outputs(run: RunDir, step: int) -> None:
    """Cut every output back to the restart's step; the resumed run writes the rest again."""
    for names, record_step in ((run.geometry.SERIES, _series_step), (DUMPS, _frame_step)):
        for name in names:
            path = run.dir / name
            if path.exists():
                os.truncate(path, _offset_after(path, step, record_step))



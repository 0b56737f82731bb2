"""The runner: one run directory on the engine its deck is written for, or on the reference
DEM, under the directory's lock; ``run.json`` once its outputs are whole."""
from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path

from .. import atomic, reference, stopping
from ..rundir import CHECKSUM, DECK, DECK_HASH, DONE, LOG, RESTARTS, RESUME_DECK, RunDir, RunDirError
from .checksums import RestartChecksums
from .errors import RunError
from .lammps import _execute
from .liggghts import _execute_liggghts
from .mpi import _execute_mpi, mpi_launcher
from .progress import Progress
from .restarts import _rewind_outputs, _start_from_packing, check_packing, resume_point

#: what runs a run directory: the engine its deck is written for, or the reference DEM
ENGINES = ("lammps", "liggghts", "reference")


def run(run_dir: Path, screen: bool = True, engine: str | None = None, packing: Path | None = None,
        ranks: int = 1, mpi: str = "mpiexec", progress: bool = False, overwrite: bool = False) -> dict:
    """Run ``run_dir/in.lammps`` with the engine it is written for (LAMMPS, or LIGGGHTS), or the
    same run directory on the reference DEM (``engine="reference"``); write ``run.json``
    (timings) when it finishes. A run that was interrupted continues from its last restart
    file; a fresh one starts from ``packing``, a finished settle-only run of the same fields, if
    one is given. ``ranks`` > 1 runs LAMMPS under ``mpi -n ranks``.

    A run directory whose files are not what render wrote together is refused (RunDirError).
    A finished run is not run again: its run.json is returned once it is verified (see
    :func:`finished`); ``overwrite`` clears its outputs and runs it from the start."""
    if engine is not None and engine not in ENGINES:
        raise RunError(run_dir, f"unknown engine {engine!r}: choose one of {', '.join(ENGINES)}")
    if not isinstance(ranks, int) or ranks < 1:
        raise RunError(run_dir, f"ranks = {ranks!r} is not allowed: ranks must be a whole number ≥ 1")
    run_dir = Path(run_dir).resolve()
    if not run_dir.is_dir():
        raise RunError(run_dir, "no such run directory: render the run first (granflow render ...)")
    run = RunDir(run_dir)
    with run.locked():
        return _run(run, screen=screen, engine=engine, packing=packing, ranks=ranks, mpi=mpi, progress=progress,
                    overwrite=overwrite)


def finished(run: RunDir, engine: str | None = None) -> dict:
    """The run.json of a finished run, once verified, if it ran on ``engine`` (default: the
    engine its deck is written for): running it again would re-simulate its tail and leave its
    analysis behind. A run of another engine is refused: only ``overwrite`` replaces it."""
    if engine != "reference":
        _refuse_engine(run, engine, 1, "")  # another MD engine's deck: --overwrite would not help
    result = run.verify()
    wanted = engine or run.dialect
    if result["engine"] != wanted:
        raise RunDirError(f"{run.dir} holds a finished {result['engine']} run ({DONE}): run it with --engine "
                          f"{wanted} --overwrite to replace it by a {wanted} run")
    return result


def _run(run: RunDir, *, screen: bool, engine: str | None, packing: Path | None, ranks: int, mpi: str,
         progress: bool, overwrite: bool) -> dict:
    run_dir = run.dir
    record = run.record
    run.params  # noqa: B018 -- a hand-edited params.json must still be a valid parameter set
    run.check_rendered()
    if not overwrite and run.is_done():
        return finished(run, engine)
    dialect = run.dialect
    if engine != "reference":
        _refuse_engine(run, engine, ranks, mpi)
    if overwrite:
        # only once nothing can refuse the run any more: a refusal after this would leave it wiped
        if packing is not None:
            check_packing(run, packing)
        run.clear_outputs()
    run.check_outputs()
    if engine == "reference":
        try:
            if not progress:
                return _finish(run, reference.run(run))
            with Progress(run / reference.LOG, run.params, 0):
                return _finish(run, reference.run(run))
        except (OSError, ValueError, KeyError, NotImplementedError) as err:
            raise RunError(run_dir, f"reference engine: {err}", run.record.get("params"),
                           log=reference.LOG) from err
    resume = resume_point(run)
    started_from = None
    if resume is None:
        # a fresh start: restart files from here on belong to this deck
        for name in RESTARTS:
            (run_dir / name).unlink(missing_ok=True)
            (run_dir / (name + CHECKSUM)).unlink(missing_ok=True)
        if packing is not None:
            started_from = resume = _start_from_packing(run, packing)
        atomic.write_text(run_dir / DECK_HASH, run.deck_hash() + "\n")
    screen_args = [] if screen else ["-screen", "none"]
    if resume is None:
        args, deck, said = ["-log", str(run_dir / LOG), "-nocite"] + screen_args, DECK, []
    else:
        # the restart file's name is one of ours, never user text
        _rewind_outputs(run, resume.step)
        args, deck = ["-log", "none", "-nocite", "-var", "restart", resume.file] + screen_args, RESUME_DECK
        how = "starting from the settled packing" if started_from else "resuming from"
        said = [f'print "granflow: {how} {resume.file} at step {resume.step}"']
        if progress or screen:
            print(f"granflow: {how} {resume.file} at step {resume.step}", flush=True)
    before = ([f"log {LOG} append"] if resume else []) + said
    first = resume.step if resume else 0
    start = time.perf_counter()
    watch = Progress(run / LOG, run.params, first) if progress else contextlib.nullcontext()
    try:
        with watch, RestartChecksums(run_dir):
            if dialect == "liggghts":
                steps = _execute_liggghts(run_dir, resume.file if resume else None, said, deck, screen)
            elif ranks == 1:
                steps = _execute(run_dir, args, before, deck)
            else:
                steps = _execute_mpi(run_dir, args, before, deck, ranks, mpi)
    except Exception as err:  # the engine's own message: the lammps module's exception, LIGGGHTS's ERROR line
        raise RunError(run_dir, str(err).strip(), record.get("params")) from err
    wall = time.perf_counter() - start
    result = dict(engine=dialect, ranks=ranks, steps=int(steps), wall_seconds=wall,
                  steps_per_second=(steps - first) / wall,
                  resumed_from=dict(file=resume.file, step=resume.step) if resume and not started_from else None,
                  packing=dict(dir=str(Path(packing).resolve()), step=started_from.step) if started_from else None)
    if stopping.checks(run.params):
        # the verdict at the last step, from the series as the run left them: the same on every rank
        result["stopping"] = stopping.verdict(run.series(), run.params, result["steps"])
    return _finish(run, result)


def _refuse_engine(run: RunDir, engine: str | None, ranks: int, mpi: str) -> None:
    """Refuse a run its deck's engine cannot make: another engine's deck, LIGGGHTS on ranks, or
    ranks without their launcher."""
    dialect, params = run.dialect, run.record.get("params")
    if engine not in (None, dialect):
        raise RunError(run.dir, f"this deck is written for {dialect}, not {engine}: render it with "
                                f"engine={engine} (granflow render --dialect {engine}), or run it with {dialect}",
                       params)
    if dialect == "liggghts" and ranks > 1:
        raise RunError(run.dir, f"ranks = {ranks} is not allowed for a LIGGGHTS deck: granflow runs LIGGGHTS "
                                "on one rank (docs/model.md, the LIGGGHTS dialect)", params)
    if dialect == "lammps" and ranks > 1:
        try:
            mpi_launcher(ranks, mpi)
        except RuntimeError as err:
            raise RunError(run.dir, str(err), params) from None


def _finish(run: RunDir, result: dict) -> dict:
    """Mark a run finished, if its outputs are whole: run.json, with their fingerprint."""
    expected = run.params.total_steps()
    rule = result.get("stopping")
    if rule and rule["reached"] and stopping.is_check(run.params, result["steps"]):
        expected = result["steps"]  # the stopping rule ended the shear at a check, before its cap
    try:
        if result["steps"] != expected:
            raise RunDirError(f"the engine stopped at step {result['steps']}, not at the deck's last, {expected}")
        if run.geometry.RESTARTABLE:
            run.check_complete(expected)
        result["fingerprint"] = run.fingerprint()
    except RunDirError as err:
        raise RunError(run.dir, f"its outputs are incomplete: {err}", run.record["params"]) from None
    result["scheduler"] = _scheduler()
    atomic.write_json(run / DONE, result)
    return result


def _scheduler() -> dict | None:
    """The batch job a run ran in, so that a cluster's accounting (sacct) can be matched to the
    run; None outside one."""
    job = os.environ.get("SLURM_JOB_ID")
    return dict(system="slurm", job_id=job, node=os.environ.get("SLURMD_NODENAME")) if job else None

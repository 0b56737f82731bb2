"""Run a rendered deck: in-process through the ``lammps`` Python module, or with the
``liggghts`` executable for a deck in the LIGGGHTS dialect (LIGGGHTS has no Python module).

The PyPI wheel's ``liblammps.so`` needs ``libmpi.so.12``, which the ``mpich`` wheel installs
in ``<venv>/lib``, outside the loader's search path. :func:`lammps_module` preloads it with
``RTLD_GLOBAL`` before importing ``lammps``, so neither a user nor Snakemake has to set
``LD_LIBRARY_PATH``.

A run is finished when ``run.json`` exists beside the deck; files that LAMMPS writes while it
runs are partial until then and never count as a result. A run that was killed resumes: the
runner finds the newer restart file that LAMMPS can read, cuts the time series and dumps back
to its step, and runs ``resume.lammps``, which appends to them. Only restart files that this
deck wrote are used: a fresh start records the deck's hash in ``deck.sha256``, and a resume
needs the same hash (Snakemake deletes a deck before it renders it again, so the renderer
alone cannot tell that old restart files belong to another deck).
"""
from __future__ import annotations

import contextlib
import ctypes
import fcntl
import hashlib
import json
import math
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from . import atomic, stopping
from .rundir import (CHECKSUM, DECK, DECK_HASH, DONE, DUMPS, LAUNCH_DECK, LOCK, LOG, PACKING_STATE, RESTART_PROBE, RESTARTS,
                     RESUME_DECK, RunDir, RunDirError)

_MPI_LIBRARY = "libmpi.so.12"


class RunError(RuntimeError):
    """A run that failed: carries LAMMPS's own message, the run directory and the parameters."""

    def __init__(self, run_dir: Path, message: str, params: dict | None = None, log: str = LOG):
        self.run_dir, self.lammps_message, self.params = Path(run_dir), message, params or {}
        shown = ", ".join(f"{k}={v}" for k, v in self.params.items())
        super().__init__(f"run {self.run_dir} failed: {message}\n  parameters: {shown}\n  see {self.run_dir / log}")
        self._log = log

    def __reduce__(self):  # crosses process pools whole
        return RunError, (self.run_dir, self.lammps_message, self.params, self._log)


def _mpi_library() -> Path | None:
    """Where the mpich wheel put libmpi.so.12, if it is installed."""
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == _MPI_LIBRARY:
            return Path(f.locate()).resolve()
    return None


_loaded = None


def lammps_module():
    """The ``lammps`` module, with the wheel's MPI library preloaded."""
    global _loaded
    if _loaded is None:
        lib = _mpi_library()
        if lib is not None and lib.exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        import lammps

        _loaded = lammps
    return _loaded


#: the file in the environment's site-packages that preloads the MPI library at start-up
PRELOAD = "granflow-libmpi.pth"


def install_preload() -> Path | None:
    """Make a plain ``import lammps`` work in this environment, as LAMMPS's Python docs show it:
    a .pth file in site-packages (Python runs its import line at every start-up) that preloads
    the mpich wheel's libmpi.so.12, which liblammps.so needs and the loader cannot find. Returns
    the file, or None where the mpich wheel is not installed."""
    import sysconfig

    lib = _mpi_library()
    if lib is None or not lib.exists():
        return None
    path = Path(sysconfig.get_paths()["purelib"]) / PRELOAD
    atomic.write_text(path, f"import os, ctypes; os.path.exists({str(lib)!r}) and ctypes.CDLL({str(lib)!r}, "
                            "mode=ctypes.RTLD_GLOBAL)\n")
    return path


def lammps_version() -> int:
    lmp = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        return lmp.version()
    finally:
        lmp.close()


@contextmanager
def _inside(run_dir: Path):
    """LAMMPS resolves the deck's file names against the working directory."""
    here = os.getcwd()
    os.chdir(run_dir)
    try:
        yield
    finally:
        os.chdir(here)


_PROBE_LINE = "granflow-step "


def restart_step(path: Path, dialect: str = "lammps") -> int | None:
    """The step a restart file holds, or None if the engine cannot read it (a file cut short by
    a kill while it was written, or damaged). It is read in a child process: a restart with a
    damaged header makes LAMMPS abort the whole process, which must not be the runner."""
    if dialect == "liggghts":
        return _liggghts_restart_step(path)
    try:
        out = subprocess.run([sys.executable, "-m", "granflow_wf.engine", "--probe", path.name], cwd=path.parent,
                             capture_output=True, text=True, errors="replace", timeout=120)
    except subprocess.TimeoutExpired:
        return None
    steps = [int(line[len(_PROBE_LINE):]) for line in out.stdout.splitlines() if line.startswith(_PROBE_LINE)]
    return steps[0] if out.returncode == 0 and steps else None


def _probe_main(name: str) -> int:
    """The child of :func:`restart_step`: read the restart file, print its step."""
    lmp = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        lmp.command(f"read_restart {name}")
        print(f"{_PROBE_LINE}{int(lmp.extract_global('ntimestep'))}", flush=True)
        return 0
    except Exception:
        return 1
    finally:
        lmp.close()


def resume_point(run: RunDir | Path) -> tuple[str, int] | None:
    """The newer readable restart file of a run and its step, if the deck can resume and the
    restart files are its own."""
    run = RunDir.of(run)
    run_dir = run.dir
    if not (run_dir / RESUME_DECK).exists():
        return None
    recorded = run_dir / DECK_HASH
    if not recorded.exists() or recorded.read_text().strip() != run.deck_hash():
        return None
    found = [(step, name) for name in RESTARTS if (run_dir / name).exists() and checksum_holds(run_dir / name)
             and (step := restart_step(run_dir / name, run.dialect)) is not None]
    if not found:
        return None
    step, name = max(found)
    return name, step


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_checksum(path: Path) -> None:
    atomic.write_text(path.with_name(path.name + CHECKSUM), _sha256_file(path) + "\n")


def checksum_holds(path: Path) -> bool:
    """A restart file is used only when its checksum, written once it was whole, still holds:
    LAMMPS's restarts carry none, and a damaged one often reads back as valid."""
    sums = path.with_name(path.name + CHECKSUM)
    return sums.exists() and not sums.is_symlink() and sums.read_text().strip() == _sha256_file(path)


class RestartChecksums:
    """While an engine runs: a thread that writes the checksum of each restart file once it is
    whole. The engine writes restart.a and restart.b in turn, so one is whole once the other
    has been written after it; at the end of the run, every restart is."""

    def __init__(self, run_dir: Path, every: float = 0.1):
        import threading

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


#: what runs a run directory: the engine its deck is written for, or the reference DEM
ENGINES = ("lammps", "liggghts", "reference")


def _start_from_packing(run: RunDir, packing: Path) -> tuple[str, int]:
    """Begin a run where its shared settled packing ended: its final restart and its series
    become the run's, as if the run had settled itself and been resumed after the settling."""
    record = run.record
    packing = RunDir(Path(packing).resolve())
    if not packing.is_done():
        raise RunError(run.dir, f"the packing {packing.dir} has not finished: run it first "
                                f"(granflow run {packing.dir})", record["params"])
    theirs = packing.record
    mine = json.loads(json.dumps(run.params.packing().as_dict()))
    if theirs["geometry"] != record["geometry"] or theirs["params"] != mine:
        differ = sorted(k for k in mine if theirs["params"].get(k) != mine[k])
        raise RunError(run.dir, f"{packing.dir} is not this run's packing: {', '.join(differ) or 'geometry'} differ",
                       record["params"])
    if not checksum_holds(packing / PACKING_STATE):
        raise RunError(run.dir, f"{packing / PACKING_STATE} does not match the checksum written when it was whole: "
                                f"run the packing again (granflow run {packing.dir})", record["params"])
    shutil.copyfile(packing / PACKING_STATE, run / RESTARTS[0])
    write_checksum(run / RESTARTS[0])
    for name in run.geometry.SERIES:
        if (packing / name).exists():
            shutil.copyfile(packing / name, run / name)
    step = restart_step(run / RESTARTS[0], run.dialect)
    if step is None:
        raise RunError(run.dir, f"LAMMPS cannot read {packing / PACKING_STATE}", record["params"])
    return RESTARTS[0], step


@contextmanager
def _locked(run_dir: Path):
    """Hold the run directory's lock (flock) while the block runs: a second runner on the same
    directory is refused at once, and the lock goes with the process, however it ends."""
    try:
        fd = os.open(run_dir / LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    except OSError as err:
        raise RunError(run_dir, f"cannot open its lock {LOCK} ({err.strerror}): it must be a plain file") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise RunError(run_dir, f"another granflow run is running this directory (it holds {LOCK}); "
                                "let it finish, or stop it first") from None
    try:
        yield
    finally:
        os.close(fd)


def _refuse_links(run: RunDir) -> None:
    """An engine opens its outputs by name and would write through a link: refuse any output
    that is a link, or anything but a plain file."""
    for name in run.outputs():
        path = run / name
        if path.is_symlink() or (path.exists() and not path.is_file()):
            raise RunError(run.dir, f"{name} is {'a link' if path.is_symlink() else 'not a plain file'}; an engine "
                                    "would write through it: remove it and run again")


class Progress:
    """One line of progress for the whole run, from the engine's log as it grows: simulated time
    out of the total, the share done, steps/s and the time left. On a terminal the line is
    rewritten in place; elsewhere (a Snakemake log) a line is printed every ``every`` seconds."""

    def __init__(self, log: Path, p, first: int, every: float = 10.0):
        import threading

        self.log, self.dt, self.total, self.first = log, p.dt, p.total_steps(), first
        self.tty, self.every = sys.stdout.isatty(), every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)

    def __enter__(self):
        self._start = time.perf_counter()
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        if self.tty:
            print(flush=True)

    def _last_step(self, offset: int) -> tuple[int | None, int]:
        """The newest step in the log's new lines (a thermo line starts with its step)."""
        try:
            with open(self.log, "rb") as f:
                f.seek(offset)
                chunk = f.read()
        except OSError:
            return None, offset
        step = None
        for line in chunk.splitlines():
            fields = line.split()
            if len(fields) >= 2 and fields[0].isdigit():
                try:
                    float(fields[1])
                except ValueError:
                    continue
                step = int(fields[0])
        return step, offset + len(chunk)

    def _watch(self) -> None:
        offset, step, shown = 0, self.first, time.perf_counter()
        while not self._stop.wait(0.5 if self.tty else 1.0):
            found, offset = self._last_step(offset)
            step = found if found is not None else step
            now = time.perf_counter()
            if self.tty or now - shown >= self.every:
                print(self.line(step, now - self._start), end="\r" if self.tty else "\n", flush=True)
                shown = now

    def line(self, step: int, elapsed: float) -> str:
        rate = (step - self.first) / elapsed if elapsed > 0 else 0.0
        left = (self.total - step) / rate if rate > 0 else math.inf
        eta = "?" if not math.isfinite(left) else time.strftime("%H:%M:%S", time.gmtime(left))
        return (f"t = {step * self.dt:.1f} of {self.total * self.dt:.1f} (d/g)^1/2 ({step / self.total:.0%}), "
                f"{rate:,.0f} steps/s, {eta} left")


def run(run_dir: Path, screen: bool = True, engine: str | None = None, packing: Path | None = None,
        ranks: int = 1, mpi: str = "mpiexec", progress: bool = False) -> dict:
    """Run ``run_dir/in.lammps`` with the engine it is written for (LAMMPS, or LIGGGHTS), or the
    same run directory on the reference DEM (``engine="reference"``); write ``run.json``
    (timings) when it finishes. A run that was interrupted continues from its last restart
    file; a fresh one starts from ``packing``, a finished settle-only run of the same fields, if
    one is given. ``ranks`` > 1 runs LAMMPS under ``mpi -n ranks``."""
    if engine is not None and engine not in ENGINES:
        raise RunError(run_dir, f"unknown engine {engine!r}: choose one of {', '.join(ENGINES)}")
    if not isinstance(ranks, int) or ranks < 1:
        raise RunError(run_dir, f"ranks = {ranks!r} is not allowed: ranks must be a whole number ≥ 1")
    run_dir = Path(run_dir).resolve()
    if not run_dir.is_dir():
        raise RunError(run_dir, "no such run directory: render the run first (granflow render ...)")
    with _locked(run_dir):
        return _run(run_dir, screen, engine, packing, ranks, mpi, progress)


def _run(run_dir: Path, screen: bool, engine: str | None, packing: Path | None, ranks: int, mpi: str,
         progress: bool) -> dict:
    run = RunDir(run_dir)
    try:
        record = run.record
        run.params  # noqa: B018 -- a hand-edited params.json must still be a valid parameter set
    except RunDirError as err:
        raise RunError(run_dir, str(err)) from None
    _refuse_links(run)
    if engine == "reference":
        from . import reference

        try:
            if not progress:
                return _finish(run, reference.run(run))
            with Progress(run / reference.LOG, run.params, 0):
                return _finish(run, reference.run(run))
        except (OSError, ValueError, KeyError, NotImplementedError) as err:
            raise RunError(run_dir, f"reference engine: {err}", run.record.get("params"),
                           log=reference.LOG) from err
    if not (run_dir / DECK).exists():
        raise RunError(run_dir, f"no {DECK} here: render the run first (granflow render ...)")
    dialect = run.dialect
    if engine not in (None, dialect):
        raise RunError(run_dir, f"this deck is written for {dialect}, not {engine}: render it with "
                                f"engine={engine} (granflow render --dialect {engine}), or run it with {dialect}",
                       record.get("params"))
    if dialect == "liggghts" and ranks > 1:
        raise RunError(run_dir, f"ranks = {ranks} is not allowed for a LIGGGHTS deck: granflow runs LIGGGHTS "
                                "on one rank (docs/model.md, the LIGGGHTS dialect)", record.get("params"))
    (run_dir / DONE).unlink(missing_ok=True)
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
        _rewind_outputs(run, resume[1])
        args, deck = ["-log", "none", "-nocite", "-var", "restart", resume[0]] + screen_args, RESUME_DECK
        how = "starting from the settled packing" if started_from else "resuming from"
        said = [f'print "granflow: {how} {resume[0]} at step {resume[1]}"']
        if progress or screen:
            print(f"granflow: {how} {resume[0]} at step {resume[1]}", flush=True)
    before = ([f"log {LOG} append"] if resume else []) + said
    start = time.perf_counter()
    watch = Progress(run / LOG, run.params, resume[1] if resume else 0) if progress else contextlib.nullcontext()
    try:
        with watch, RestartChecksums(run_dir):
            if dialect == "liggghts":
                steps = _execute_liggghts(run_dir, resume, said, deck, screen)
            elif ranks == 1:
                steps = _execute(run_dir, args, before, deck)
            else:
                steps = _execute_mpi(run_dir, args, before, deck, ranks, mpi)
    except Exception as err:  # the engine's own message: the lammps module's exception, LIGGGHTS's ERROR line
        raise RunError(run_dir, str(err).strip(), record.get("params")) from err
    wall = time.perf_counter() - start
    first = resume[1] if resume else 0
    result = dict(engine=dialect, ranks=ranks, steps=int(steps), wall_seconds=wall,
                  steps_per_second=(steps - first) / wall,
                  resumed_from=dict(file=resume[0], step=resume[1]) if resume and not started_from else None,
                  packing=dict(dir=str(Path(packing).resolve()), step=started_from[1]) if started_from else None)
    if stopping.checks(run.params):
        # the verdict at the last step, from the series as the run left them: the same on every rank
        result["stopping"] = stopping.verdict(run.series(), run.params, result["steps"])
    return _finish(run, result)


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


def _execute(run_dir: Path, args: list[str], before: list[str], deck: str) -> int:
    """Run the deck in this process (on every rank, under MPI); the last step."""
    lmp = lammps_module().lammps(cmdargs=args)
    try:
        with _inside(run_dir):
            lmp.commands_list(before)
            lmp.file(deck)
            run = RunDir(run_dir)
            if stopping.checks(run.params):  # the deck stopped at the rule's first check
                return stopping.shear_until_precise(lmp, run.params, run.series)
            return int(lmp.extract_global("ntimestep"))
    finally:
        lmp.close()


#: LIGGGHTS runs as a subprocess of a small deck (LAUNCH_DECK) that opens the log, says where it
#: starts, includes the run's deck and reports the last step
_LIGGGHTS_STEPS = "granflow-liggghts: last step "


def liggghts_executable() -> str:
    found = shutil.which("liggghts")
    if not found:
        raise RuntimeError("a LIGGGHTS deck needs the liggghts executable, which is not on PATH "
                           "(Debian and Ubuntu: apt-get install liggghts; docs/model.md, the LIGGGHTS dialect)")
    return found


def _die_with_parent() -> None:
    """In the child, before exec: a runner killed with SIGKILL must not leave LIGGGHTS writing
    into the run directory that the next attempt resumes (Linux prctl PR_SET_PDEATHSIG)."""
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)


def _one_rank_environment() -> dict[str, str]:
    """The environment of a LIGGGHTS process, which runs on one rank: without the batch
    system's variables. Debian's LIGGGHTS is built on Open MPI, which reads SLURM_* inside a
    SLURM job step as a direct launch by srun, and with no PMI support it aborts in MPI_Init."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "PMI_", "PMIX_"))}
    return {**env, "OMP_NUM_THREADS": "1"}


def _liggghts(run_dir: Path, deck: str, variables: dict[str, str], screen: bool) -> tuple[int, list[str]]:
    """Run ``liggghts -in deck`` in ``run_dir``; its return code and its screen lines. Unbuffered
    (stdbuf), because LIGGGHTS's MPI_Abort on an ERROR throws away buffered output."""
    cmd = [liggghts_executable(), "-in", deck, "-log", "none", "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, v]
    if shutil.which("stdbuf"):
        cmd = ["stdbuf", "-o0", "-e0", *cmd]
    lines = []
    # LIGGGHTS echoes what it reads, a damaged restart's bytes too: undecodable bytes are replaced
    with subprocess.Popen(cmd, cwd=run_dir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace",
                          env=_one_rank_environment(), preexec_fn=_die_with_parent) as proc:
        for line in proc.stdout:
            lines.append(line)
            if screen:
                print(line, end="", flush=True)
    return proc.returncode, lines


def _execute_liggghts(run_dir: Path, resume: tuple[str, int] | None, before: list[str], deck: str,
                      screen: bool) -> int:
    """Run the deck with the liggghts executable; the last step. LIGGGHTS's own ERROR line
    becomes the error."""
    launch = ["log             " + LOG + (" append" if resume else ""), *before, f"include         {deck}",
              f'print           "{_LIGGGHTS_STEPS}$(step)"']
    atomic.write_text(run_dir / LAUNCH_DECK, "\n".join(launch) + "\n")
    code, lines = _liggghts(run_dir, LAUNCH_DECK, {"restart": resume[0]} if resume else {}, screen)
    errors = [l.strip() for l in lines if l.startswith("ERROR")]
    steps = [int(l[len(_LIGGGHTS_STEPS):]) for l in lines if l.startswith(_LIGGGHTS_STEPS)]
    if code != 0 or errors or not steps:
        raise RuntimeError(errors[0] if errors else f"liggghts exited with status {code} before its last step")
    return steps[-1]


def _liggghts_restart_step(path: Path) -> int | None:
    """The step of a LIGGGHTS restart file: a tiny deck reads it and prints its step."""
    probe = path.parent / RESTART_PROBE
    atomic.write_text(probe, f'atom_modify map array\nread_restart ${{file}}\nprint "{_PROBE_LINE}$(step)"\n')
    try:
        code, lines = _liggghts(path.parent, probe.name, {"file": path.name}, screen=False)
    finally:
        probe.unlink(missing_ok=True)
    steps = [int(l[len(_PROBE_LINE):]) for l in lines if l.startswith(_PROBE_LINE)]
    return steps[0] if code == 0 and steps else None


_STEPS_LINE = "granflow-mpi: last step "
_ERROR_LINE = "granflow-mpi: error: "


def _execute_mpi(run_dir: Path, args: list[str], before: list[str], deck: str, ranks: int, mpi: str) -> int:
    """Run the deck under ``mpi -n ranks`` with this module's ``__main__`` on every rank. The
    LAMMPS output passes through to ours; the last step and any error come back as tagged lines."""
    launcher = shlex.split(mpi)
    # the launcher beside this interpreter first: the mpich wheel's mpiexec, which matches the
    # wheel's libmpi (a system mpiexec, e.g. OpenMPI's, cannot start it)
    found = launcher and (shutil.which(launcher[0], path=str(Path(sys.executable).parent)) or shutil.which(launcher[0]))
    if not found:
        raise RuntimeError(f"ranks = {ranks} needs the MPI launcher {mpi!r}, which is not on PATH "
                           "(the mpich wheel of the lammps[mpi] extra installs mpiexec)")
    launcher[0] = found
    # the ranks watch this runner: when it is gone, however it ended, they stop (_watch_runner)
    job = json.dumps(dict(run_dir=str(run_dir), args=args, before=before, deck=deck, runner=os.getpid(),
                          ranks=ranks, mpi=mpi))
    cmd = [*launcher, "-n", str(ranks), sys.executable, "-m", "granflow_wf.engine", job]
    steps, error = None, None
    # one core a rank: Snakemake sets OMP_NUM_THREADS to the job's threads (= ranks)
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # the launcher in a process group of its own, which dies with this runner: by SIGKILL from
    # the kernel if the runner is killed (PDEATHSIG), by the group's SIGTERM if it stops otherwise
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                          start_new_session=True, preexec_fn=_die_with_parent) as proc:
        try:
            for line in proc.stdout:
                if line.startswith(_STEPS_LINE):
                    steps = int(line[len(_STEPS_LINE):])
                elif line.startswith(_ERROR_LINE):
                    error = line[len(_ERROR_LINE):].strip()
                else:
                    print(line, end="", flush=True)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait()
    if proc.returncode != 0 or steps is None:
        raise RuntimeError(error or f"{' '.join(cmd[:3])} exited with status {proc.returncode}")
    return steps


def _watch_runner(pid: int, every: float = 0.5) -> None:
    """In each MPI rank: a thread that ends the rank once the runner that launched it is gone,
    so that no rank of a killed run goes on writing into the run directory that a rerun
    resumes. The lammps module calls LAMMPS through ctypes, which releases the GIL, so the
    thread runs while LAMMPS does."""
    import threading

    def watch():
        while True:
            time.sleep(every)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _mpi_rank_main(job: str) -> int:
    """One MPI rank of :func:`_execute_mpi`: LAMMPS splits the work over MPI_COMM_WORLD."""
    job = json.loads(job)
    _watch_runner(job["runner"])
    probe = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    rank, size = probe.extract_setting("world_rank"), probe.extract_setting("world_size")
    probe.close()
    if size != job["ranks"]:
        # copies that each think they are the whole job would all write the same run directory
        print(f"{_ERROR_LINE}{job['mpi']!r} started {job['ranks']} separate copies of a {size}-rank job instead of "
              f"one {job['ranks']}-rank job: the launcher gave the ranks no process-management interface that "
              "the mpich wheel speaks. On SLURM, launch with 'srun --mpi=pmi2' (srun --mpi=list shows what "
              "the cluster offers)", flush=True)
        return 1
    try:
        steps = _execute(Path(job["run_dir"]), job["args"], job["before"], job["deck"])
    except Exception as err:
        if rank == 0:
            print(f"{_ERROR_LINE}{str(err).strip()}", flush=True)
        return 1
    if rank == 0:
        print(f"{_STEPS_LINE}{steps}", flush=True)
    return 0


if __name__ == "__main__":  # an MPI rank (_execute_mpi), or a restart file's probe (restart_step)
    sys.exit(_probe_main(sys.argv[2]) if sys.argv[1] == "--probe" else _mpi_rank_main(sys.argv[1]))

"""The run directory: the one module that knows its files and reads them back, typed.

A run directory holds what ``render`` writes (the deck, its resume deck, the data file and
params.json), what an engine writes while it runs (the log, the geometry's time series, the
dumps, the restart files) and, once it has finished, ``run.json``; then what ``granflow
analyze`` writes (the geometry's ``OUTPUTS``). Until ``run.json`` exists every engine output is
partial and never counts as a result. A run directory is one run: params.json records the sha256
of what render wrote together (``RunDir.check_rendered``), run.json the fingerprint of what the
run left (``RunDir.verify``), and every file is read only as a plain file (``open_plain``).

Usage::

    from granflow_wf.rundir import RunDir
    run = RunDir("results/runs/quick")
    run.params          # the typed parameter set (its geometry's class), validated again
    run.series()        # the geometry's time series as a DataFrame, columns from its header
    u = run.universe()  # the grain dump as an MDAnalysis Universe (see RunDir.universe)
"""
from __future__ import annotations

import errno
import fcntl
import hashlib
import io
import json
import os
import re
import stat
from contextlib import contextmanager
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from . import atomic
from .params import ParamError, Params, geometry_class

#: what render writes
DECK = "in.lammps"
#: the same deck, continuing from a restart file (geometries that write restarts)
RESUME_DECK = "resume.lammps"
DATA_FILE = "initial.data"
PARAMS_FILE = "params.json"
#: params.json's record of what render wrote together: the sha256 of the deck, the resume deck
#: and the data file, and of params.json's own record (all of it but this key; see ``identity``)
SHA256 = "sha256"
#: what an engine writes
LOG = "log.lammps"
DONE = "run.json"
#: the hash of the deck (and its data file) that the restart files in a run directory belong to
DECK_HASH = "deck.sha256"
#: restart files the decks write in turn; a resumed run starts from the newer complete one
RESTARTS = ("restart.a", "restart.b")
#: the state a run leaves: every run that shares a settle-only run's packing starts from it
PACKING_STATE = "final.restart"
#: the grains (every atom) and every contact, at the same steps
DUMP = "dump.lammpstrj"
CONTACTS = "contacts.dump"
DUMPS = (DUMP, CONTACTS)
#: the reference DEM's progress lines
REFERENCE_LOG = "reference.log"
#: the small deck that starts LIGGGHTS (it has no Python module), and its restart probe
LAUNCH_DECK = "launch.liggghts"
RESTART_PROBE = ".restart_probe.liggghts"
#: beside each restart file: its checksum, written once the file was whole
CHECKSUM = ".sha256"
#: held by the runner for the whole run (flock): one runner at a time
LOCK = ".granflow.lock"
#: what render writes; everything else in a run directory is an engine's or the analysis's
RENDERED = (DECK, RESUME_DECK, DATA_FILE, PARAMS_FILE)
#: the grain dump's per-atom columns beyond id, type, x, y, z, vx, vy, vz (the deck writes them)
EXTRA_COLUMNS = ("omegaz", "radius", "mass", "fx", "fy")
#: the names of the decks' series variables (the series header) in the analysis's words
SERIES_NAMES = {"TimeStep": "step", "v_t": "t", "v_Xw": "X_w", "v_Vw": "V_w"}


class RunDirError(ValueError):
    """A run directory whose files are missing, malformed or cut short."""


#: a time series that is missing, has no header or is cut short
SeriesError = RunDirError


class _Maybe:
    """In a shape (see ``_misfit``): a key that may be absent, and has ``shape`` if present."""

    def __init__(self, shape):
        self.shape = shape


#: a JSON number
NUMBER = (int, float)
#: what a shape's types are called in JSON's words
_JSON_NAMES = {dict: "an object", str: "a string", int: "a whole number", float: "a number", type(None): "null"}
#: the steps of a series or a dump (``_steps_print``)
_STEPS = {"n": int, "first": (int, type(None)), "last": (int, type(None)), "sha256": str}
#: what the readers of params.json use (the rest, such as the versions, is only recorded)
RECORD_SHAPE = {"geometry": str, "name": str, "params": dict, "derived": dict, "layout": dict, "species": {str: dict},
                SHA256: {str: str}}
#: what the readers of run.json use
RESULT_SHAPE = {"engine": str, "steps": int, "wall_seconds": NUMBER, "steps_per_second": NUMBER,
                "fingerprint": {"hashes": {str: str}, "series": {str: _STEPS}, "frames": _Maybe(_STEPS),
                                "outputs": {str: str}}}


class RunDir:
    """One run directory. Reading never writes; every reader names the file it could not use."""

    def __init__(self, path: Path | str):
        self.dir = Path(path)

    @classmethod
    def of(cls, run: RunDir | Path | str) -> RunDir:
        """``run`` itself if it is a RunDir, else the RunDir of that path."""
        return run if isinstance(run, RunDir) else cls(run)

    def __repr__(self) -> str:
        return f"RunDir({str(self.dir)!r})"

    def __truediv__(self, name: str) -> Path:
        return self.dir / name

    # ---- what render wrote --------------------------------------------------------------
    @cached_property
    def record(self) -> dict:
        """params.json: geometry, name, params, derived, layout, species, versions."""
        path = self.dir / PARAMS_FILE
        if not os.path.lexists(path):
            raise RunDirError(f"{path}: no params.json here; render the run first (granflow render ...)")
        return _read_json(path, RECORD_SHAPE, "render the run again (granflow render ... --overwrite)")

    @cached_property
    def geometry(self) -> type[Params]:
        return geometry_class(self.record["geometry"])

    @cached_property
    def params(self) -> Params:
        """The run's parameters, rebuilt through its geometry's class (and so checked again)."""
        try:
            return self.geometry(**self.record["params"])
        except TypeError as err:
            raise ParamError(f"{self.dir / PARAMS_FILE}: {err}") from None

    @property
    def derived(self) -> dict:
        return self.record["derived"]

    @property
    def layout(self) -> dict:
        return self.record["layout"]

    @property
    def origin(self) -> np.ndarray:
        """The box's lower corner (xlo, ylo): MDAnalysis's positions are relative to it."""
        return np.array([self.layout["xlo"], self.layout["ylo"]]) if "xlo" in self.layout else np.zeros(2)

    @property
    def dialect(self) -> str:
        """The engine the deck is written for."""
        return self.record["params"].get("engine", "lammps")

    def outputs(self) -> tuple[str, ...]:
        """Every file that an engine or the analysis may write here: none of them may be a link
        (an engine would write through it) or anything but a plain file."""
        g = self.geometry
        return (LOG, DONE, DECK_HASH, *RESTARTS, *(r + CHECKSUM for r in (*RESTARTS, PACKING_STATE)), PACKING_STATE,
                *DUMPS, REFERENCE_LOG, LAUNCH_DECK, RESTART_PROBE, *g.SERIES, *g.OUTPUTS.values(), *g.SOMETIMES)

    def check_outputs(self) -> None:
        """Before an engine starts: it opens its outputs by name (LAMMPS truncates some on a fresh
        start, a resume appends to them or cuts them back in place), so refuse any output that is
        a link, has other hard links (the other names would change with it) or is not a plain
        file (a FIFO would block the engine)."""
        for name in self.outputs():
            path = self / name
            try:
                why = _unsafe(os.lstat(path), written=True)
            except FileNotFoundError:
                continue
            if why:
                raise RunDirError(f"{path} {why}: an engine would write through it or block on it; remove it and "
                                  "run again")

    def clear_outputs(self) -> None:
        """Remove the old run's outputs and its analysis (``outputs``, of the geometry its
        params.json names), and the temporaries an interrupted write left:
        never what render wrote, the lock (a process that removed it would let a second one lock
        a new file beside it), or a file of anyone else's. A directory whose params.json cannot
        be read holds no run of ours, and nothing is removed from it."""
        try:
            names = set(self.outputs())
        except (RunDirError, ParamError, KeyError, OSError):
            return
        for old in self.dir.iterdir():
            ours = old.name in names or (old.name.startswith(".") and ".partial" in old.name)
            if ours and old.name not in (*RENDERED, LOCK) and (old.is_symlink() or not old.is_dir()):
                old.unlink()

    @contextmanager
    def locked(self):
        """Hold the run directory's lock (flock) while the block runs: the runner for the whole
        run, render while it writes. A second holder is refused at once, and the lock goes with
        the process, however it ends."""
        try:
            fd = os.open(self / LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as err:
            raise RunDirError(f"{self / LOCK}: cannot open the run directory's lock ({err.strerror}): it must be a "
                              "plain file; remove it and try again") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise RunDirError(f"{self.dir}: another granflow run or render is using this directory (it holds "
                              f"{LOCK}); let it finish, or stop it first") from None
        try:
            yield
        finally:
            os.close(fd)

    def check_rendered(self) -> None:
        """Refuse a run directory whose deck, resume deck, data file or params.json is not what
        render wrote together (``params.json``'s ``sha256``): the deck would run one set of
        parameters and the analysis read another."""
        recorded, now = self.record[SHA256], identity(self.dir, self.record)
        for name in (*RENDERED, *sorted(set(recorded) - set(RENDERED))):
            if recorded.get(name) != now.get(name):
                how = "is missing" if name not in now else ("was not rendered with the rest" if name not in recorded
                                                            else "changed since it was rendered")
                raise RunDirError(f"{self / name}: {how} (params.json records what render wrote), so the deck, its "
                                  "data and params.json are no longer one run; render it again (granflow render ... "
                                  f"--out {self.dir} --overwrite)")

    def fingerprint(self) -> dict:
        """What a finished run's results belong to and consist of, for run.json: the hashes of
        what render wrote, the steps of every time series and of the grain dump, and the hashes
        of every series and dump (a value edited in place changes no step). ``verify`` compares a
        run directory with the fingerprint its run recorded."""
        hashes = {name: sha256_file(self / name) for name in RENDERED if os.path.lexists(self / name)}
        series = {}
        for name in self.geometry.SERIES:
            if os.path.lexists(self / name):
                series[name] = _steps_print(self.series(name).step.to_numpy())
        out = dict(hashes=hashes, series=series)
        if os.path.lexists(self / DUMP):
            check_complete(self.dir / DUMP)
            out["frames"] = _steps_print(self.frame_steps())
        out["outputs"] = {name: sha256_file(self / name) for name in (*self.geometry.SERIES, *DUMPS)
                          if os.path.lexists(self / name)}
        return out

    def check_complete(self, last_step: int) -> None:
        """Refuse a run whose outputs are not whole: every series one line a window, in order,
        none twice, to the run's last step; the dumps' frames in order, none twice, the contact
        dump at the same steps."""
        window = self.derived["sample_steps"]
        # a series the deck does not write (a deck edited by hand, a benchmark's bare deck) is not
        # checked; one that the run wrote is recorded in its fingerprint, and verify misses it
        for name in (n for n in self.geometry.SERIES if (self.dir / n).exists()):
            steps = self.series(name).step.to_numpy()
            whole = np.array_equal(steps, np.arange(window, last_step + 1, window))
            if not whole:
                raise RunDirError(f"{self.dir / name}: its lines are not one a window of {window} steps up to step "
                                  f"{last_step} ({len(steps)} lines, steps {steps[:1]}..{steps[-1:]}); the series is "
                                  "incomplete")
        if (self.dir / DUMP).exists():
            check_complete(self.dir / DUMP)
            frames = self.frame_steps()
            if len(frames) and (np.diff(frames) <= 0).any():
                raise RunDirError(f"{self.dir / DUMP}: a frame is out of order or repeated")
            if (self.dir / CONTACTS).exists() and not np.array_equal(frame_steps(self.dir / CONTACTS), frames):
                raise RunDirError(f"{self.dir / CONTACTS}: its frames are not the grain dump's")

    def verify(self) -> dict:
        """run.json, once the run directory is checked against it: render's files unchanged since
        the run (a hand-edited params.json, a deck rendered again), every series and the dump
        as the run left them (no line or frame cut, lost or repeated, no byte changed), and
        render's files still the ones it wrote together."""
        result = self.result()
        recorded = result["fingerprint"]
        now = self.fingerprint()
        changed = [name for name, h in recorded["hashes"].items() if now["hashes"].get(name) != h]
        if changed:
            raise RunDirError(f"{self.dir}: {', '.join(changed)} changed after the run, so its results belong to other "
                              f"parameters; render it again (--overwrite) and run it")
        self.check_rendered()
        # the end state the deck writes last, whose checksum its run wrote: runs sharing this
        # packing start from it
        if (self / (PACKING_STATE + CHECKSUM)).exists() and not (self / PACKING_STATE).exists():
            raise RunDirError(f"{self / PACKING_STATE}: missing, though the run wrote it; run it again "
                              f"(granflow run {self.dir} --overwrite)")
        checked = [("series", n) for n in recorded["series"]] + ([("frames", DUMP)] if "frames" in recorded else [])
        for what, name in checked:
            was, is_ = (recorded["series"][name], now["series"].get(name)) if what == "series" else (recorded["frames"],
                                                                                                   now.get("frames"))
            if is_ is None:
                raise RunDirError(f"{self / name}: missing, though the run wrote it ({was['n']} records); run it again "
                                  f"(granflow run {self.dir} --overwrite)")
            if was != is_:
                raise RunDirError(f"{self / name}: not as the run left it ({was['n']} records from step {was['first']} "
                                  f"to {was['last']}; now {is_ and is_['n']}, {is_ and is_['first']} to "
                                  f"{is_ and is_['last']}): lines or frames were cut, lost or repeated")
        for name in sorted({*recorded["outputs"], *now["outputs"]}):
            if name not in now["outputs"]:
                raise RunDirError(f"{self / name}: missing, though the run wrote it; run it again "
                                  f"(granflow run {self.dir} --overwrite)")
            if recorded["outputs"].get(name) != now["outputs"].get(name):
                raise RunDirError(f"{self / name}: its bytes are not the ones the run left (run.json records their "
                                  "sha256), though its steps are: a value was changed, so its results are not the "
                                  f"run's; run it again (granflow run {self.dir} --overwrite)")
        return result

    def deck_hash(self) -> str:
        """One hash of the decks and the data file: restart files belong to exactly these."""
        h = hashlib.sha256()
        for name in (DECK, RESUME_DECK, DATA_FILE):
            path = self.dir / name
            h.update(read_bytes(path) if os.path.lexists(path) else b"")
        return h.hexdigest()

    # ---- what an engine wrote -----------------------------------------------------------
    def is_done(self) -> bool:
        return (self.dir / DONE).exists()

    def result(self) -> dict:
        """run.json: the engine, steps, timings and where the run started from."""
        if not self.is_done():
            raise RunDirError(f"{self.dir}: not finished (no {DONE}): its outputs are partial; "
                              f"`granflow run {self.dir}` resumes it")
        return _read_json(self / DONE, RESULT_SHAPE, f"run it again (granflow run {self.dir} --overwrite)")

    def output(self, key: str) -> Path:
        """The path of one of the geometry's ``OUTPUTS``, by what it holds (``"summary"``, ...)."""
        outputs = self.geometry.OUTPUTS
        if key not in outputs:
            raise RunDirError(f"{self.dir}: the {self.geometry.geometry} geometry's analysis writes no {key!r} "
                              f"(it writes {', '.join(outputs) or 'nothing'})")
        return self.dir / outputs[key]

    def json(self, name: str) -> dict:
        """An analysis product written as JSON (e.g. a Couette run's summary.json)."""
        path = self.dir / name
        if not path.exists():
            raise RunDirError(f"{path}: not here; analyse the run first (granflow analyze {self.dir})")
        return _read_json(path, {}, f"analyse the run again (granflow analyze {self.dir})")

    def summary(self) -> dict:
        """The numbers the geometry's analysis wrote: its ``OUTPUTS["summary"]``."""
        return self.json(self.output("summary").name)

    def series(self, name: str | None = None) -> pd.DataFrame:
        """A time series (default: the geometry's first), its columns named from its header line
        (``# TimeStep v_t ...``), so that geometries that record more need no other reader. A
        resumed run appended a second header; every header must name the same columns."""
        if name is None:
            if not self.geometry.SERIES:
                raise RunDirError(f"{self.dir}: the {self.geometry.geometry} geometry writes no time series")
            name = self.geometry.SERIES[0]
        return read_series(self.dir / name)

    def contacts(self) -> dict[int, np.ndarray]:
        """``{step: array of (id1, id2, fn_x, fn_y, ft_x, ft_y)}`` from the contact dump."""
        return read_contacts(self.dir / CONTACTS)

    def frame_steps(self) -> np.ndarray:
        """The step of every frame of the grain dump, from its TIMESTEP lines."""
        return frame_steps(self.dir / DUMP)

    def universe(self):
        """The grain dump as an MDAnalysis Universe, its topology (IDs, types) from the dump.

        - Positions are MDAnalysis's: float32 and relative to the box's lower corner
          ``run.origin`` = (xlo, ylo) (MDAnalysis's LAMMPS reader shifts them so). Add
          ``run.origin`` for the deck's frame, in which the bottom wall's centres lie at y = 0.
        - ``ts.time`` is the simulated time, step × dt in (d/g)^1/2 (MDAnalysis alone would
          count frames); ``ts.data["step"]`` is the step.
        - ``u.atoms.masses`` are each species' masses (the data file's density is a placeholder).
        - velocities are (vx, vy, 0); ``ts.forces`` is (fx, fy, 0), the total force on each atom;
          ``ts.data["omegaz"]``, ``["radius"]`` and ``["mass"]`` hold the spin, radius and mass.

        ``u.granflow_run`` is this RunDir: ``u.granflow_run.params``, its typed parameters, are what
        an analysis reads (one route, the one ``run.params`` is).
        A dump whose last frame is cut short is refused.
        """
        # MDAnalysis takes about a second to import: only here, so that a run's start never pays it
        import MDAnalysis as mda

        check_complete(self.dir / DUMP)
        if (self.dir / DUMP).stat().st_size == 0:
            # MDAnalysis raises an EOFError on a dump without a frame
            raise RunDirError(f"{self.dir / DUMP} holds no frame: the run dumped none (t_dump = "
                              f"{self.record['params'].get('t_dump')} is longer than what it dumps); render it with a "
                              "smaller t_dump and run it again")
        record = self.record
        # the topology (IDs and types) from the dump itself: it holds every disk, but not the
        # stick-slip stage that the data file also holds
        u = mda.Universe(str(self.dir / DUMP), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                         additional_columns=list(EXTRA_COLUMNS), dt=record["params"]["dt"], to_guess=())
        species = record["species"]
        u.add_TopologyAttr("masses", [float(species[str(t)]["m"]) for t in u.atoms.types.astype(int)])
        u.trajectory.add_transformations(_time_and_forces(record["params"]["dt"]))
        u.granflow_run = self
        return u


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _unsafe(st: os.stat_result, written: bool) -> str | None:
    """Why a file with this status must not be used, or None: a link (its target is another
    file), anything but a plain file (a FIFO blocks whoever opens it) and, for a file that is
    written, one with other hard links (they would change with it)."""
    if stat.S_ISLNK(st.st_mode):
        return "is a link"
    if not stat.S_ISREG(st.st_mode):
        return "is not a plain file"
    if written and st.st_nlink > 1:
        return f"has {st.st_nlink} hard links"
    return None


def open_plain(path: Path):
    """A run directory's file, opened for reading (binary) only if it is a plain file: never
    through a link (O_NOFOLLOW), and never blocking on a FIFO (O_NONBLOCK, which plain files
    ignore, then fstat). A hard link is read: reading cannot write through it."""
    def refused(why: str) -> RunDirError:
        return RunDirError(f"{path} {why}: granflow reads a run directory's files only as plain files of their own; "
                           "remove it and render (or run) again")

    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise refused("is a link") from None
        raise
    why = _unsafe(os.fstat(fd), written=False)
    if why:
        os.close(fd)
        raise refused(why)
    return os.fdopen(fd, "rb")


def read_bytes(path: Path) -> bytes:
    with open_plain(path) as f:
        return f.read()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open_plain(path) as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def identity(run_dir: Path, record: dict) -> dict[str, str]:
    """What params.json records as ``sha256``: the hash of each of the decks and the data file
    in ``run_dir``, and of ``record`` (params.json's contents) without that key, in one
    canonical form (sorted keys), so that an edit of any of the four is seen."""
    found = {name: sha256_file(Path(run_dir) / name) for name in (DECK, RESUME_DECK, DATA_FILE)
             if os.path.lexists(Path(run_dir) / name)}
    own = {k: v for k, v in record.items() if k != SHA256}
    return {**found, PARAMS_FILE: _sha256(json.dumps(own, sort_keys=True).encode())}


def seal(run_dir: Path) -> None:
    """Record in params.json what its run directory holds now, as render does: for a deck
    written by hand (a benchmark's bare deck, a test's edit), which a run would refuse
    otherwise. Never on a run's way: a run checks, it does not seal."""
    run = RunDir(run_dir)
    atomic.write_json(run / PARAMS_FILE, {**run.record, SHA256: identity(run.dir, run.record)})


def _misfit(value, shape, where: str = "") -> str | None:
    """What in ``value`` (read from JSON) does not have ``shape``, or None. A shape is a type
    (or a tuple of them); a dict of the keys that must be there, each with its shape
    (``_Maybe``: a key that may be absent); or ``{str: shape}``, an object whose every value
    has that shape."""
    if isinstance(shape, dict):
        if not isinstance(value, dict):
            return f"{where.rstrip('/') or 'its top level'} is {json.dumps(value)[:40]}, not an object"
        if list(shape) == [str]:
            items = [(k, shape[str]) for k in value]
        else:
            items = list(shape.items())
        for key, inner in items:
            if isinstance(inner, _Maybe):
                if key not in value:
                    continue
                inner = inner.shape
            if key not in value:
                return f"{where}{key} is missing"
            found = _misfit(value[key], inner, f"{where}{key}/")
            if found:
                return found
        return None
    if isinstance(value, bool) or not isinstance(value, shape):  # JSON's true is no number
        names = "a number" if shape == NUMBER else " or ".join(
            _JSON_NAMES[t] for t in (shape if isinstance(shape, tuple) else (shape,)))
        return f"{where.rstrip('/')} is {json.dumps(value)[:40]}, not {names}"
    return None


def _read_json(path: Path, shape: dict, remedy: str) -> dict:
    """A JSON file of the run directory, with the shape its readers rely on; else a
    RunDirError that names the file, what is wrong and ``remedy``."""
    try:
        data = json.loads(read_bytes(path))
    except ValueError as err:  # not JSON, or not UTF-8
        raise RunDirError(f"{path}: not valid JSON ({err}); {remedy}") from None
    wrong = _misfit(data, shape)
    if wrong:
        raise RunDirError(f"{path}: {wrong}; {remedy}")
    return data


def _steps_print(steps: np.ndarray) -> dict:
    """How many records, the first and last step (None when there is none) and a hash of them."""
    steps = np.asarray(steps, dtype=np.int64)
    return dict(n=len(steps), first=int(steps[0]) if len(steps) else None,
                last=int(steps[-1]) if len(steps) else None, sha256=_sha256(steps.tobytes()))


def _time_and_forces(dt: float):
    """An MDAnalysis on-the-fly transformation: the frame's simulated time and forces."""
    def transform(ts):
        ts.data["time"] = ts.data["step"] * dt
        ts.has_forces = True
        ts.forces = np.column_stack([ts.data["fx"], ts.data["fy"], np.zeros(ts.n_atoms)])
        return ts
    return transform


def read_series(path: Path) -> pd.DataFrame:
    """A time series file: see :meth:`RunDir.series`."""
    path = Path(path)
    if not os.path.lexists(path):
        raise SeriesError(f"{path}: no time series here; has the run finished?")
    text = read_bytes(path).decode(errors="replace")
    headers = {line for line in text.splitlines() if line.startswith("# TimeStep")}
    if len(headers) != 1:
        raise SeriesError(f"{path}: expected one column header '# TimeStep ...', found {len(headers)}")
    names = [SERIES_NAMES.get(c, c.removeprefix("v_")) for c in headers.pop()[2:].split()]
    frame = pd.read_csv(io.StringIO(text), sep=r"\s+", comment="#", names=names)
    if frame.isna().any().any() or not frame.step.is_monotonic_increasing:
        raise SeriesError(f"{path}: a line is incomplete or out of order")
    try:
        values = frame.to_numpy(dtype=float)
    except ValueError:
        raise SeriesError(f"{path}: a value is not a number; the series is damaged") from None
    if not np.isfinite(values).all():  # NaN is caught above as an incomplete line
        step = frame.step[~np.isfinite(values).all(axis=1)].iloc[0]
        raise SeriesError(f"{path}: the line of step {step} holds a value that is not finite (inf); the series is "
                          "damaged, or the run blew up: run it again")
    return frame


def read_contacts(path: Path) -> dict[int, np.ndarray]:
    """The contact dump (a LAMMPS local dump): ``{step: (id1, id2, fn_x, fn_y, ft_x, ft_y)}``,
    touching contacts only (LAMMPS also lists neighbours within the cutoff that do not touch,
    with zero force)."""
    frames: dict[int, np.ndarray] = {}
    with io.TextIOWrapper(open_plain(path)) as f:
        while line := f.readline():
            if not line.startswith("ITEM: TIMESTEP"):
                raise RunDirError(f"{path}: not a LAMMPS local dump")
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(5):  # box bounds and the column header
                f.readline()
            rows = [f.readline() for _ in range(n)]
            if n and (not rows[-1].endswith("\n") or len(rows[-1].split()) != 6):
                raise RunDirError(f"{path}: the frame at step {step} is cut short ({n} contacts announced); "
                                  "the dump is truncated or corrupt")
            a = np.loadtxt(rows, ndmin=2) if n else np.zeros((0, 6))
            touching = np.any(a[:, 2:] != 0.0, axis=1)
            frames[step] = a[touching]
    return frames


def frame_steps(path: Path) -> np.ndarray:
    """The step of every frame of a dump, from its TIMESTEP lines: MDAnalysis would parse every
    frame to give them, which took 40% of a Couette run's analysis."""
    return np.array([int(s) for s in re.findall(rb"ITEM: TIMESTEP\n(\d+)\n", read_bytes(path))], dtype=int)


def check_complete(path: Path, tail: int = 1 << 22) -> None:
    """Refuse a dump whose last frame is cut short: MDAnalysis reads such a frame without a
    word, with atoms missing."""
    if not os.path.lexists(path):
        raise RunDirError(f"{path}: no dump here; has the run finished?")
    with open_plain(path) as f:
        f.seek(0, 2)
        size = f.tell()
        if size == 0:  # no frame at all (a settle-only run dumps none): nothing is cut short
            return
        f.seek(max(0, size - tail))
        chunk = f.read()
    start = chunk.rfind(b"ITEM: TIMESTEP\n")
    lines = chunk[start:].split(b"\n") if start >= 0 else []
    try:
        n = int(lines[3])
        complete = (chunk.endswith(b"\n") and len(lines) - 1 == 9 + n
                    and len(lines[-2].split()) == len(lines[8].split()) - 2)
    except (IndexError, ValueError):
        complete = False
    if not complete:
        raise RunDirError(f"{path}: the last frame is cut short; the dump is truncated or corrupt")

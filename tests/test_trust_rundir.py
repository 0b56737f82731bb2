"""A run directory is one run: what render wrote together (params.json records the sha256 of the
deck, the resume deck, the data file and itself), under one lock, with outputs written only as
plain files of their own and read back only as the run left them. Every link or hard link these
tests plant points into their own tmp directory."""
import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys

import pytest

from granflow_wf import cli, engine, geometries, render, rundir
from granflow_wf.rundir import DATA_FILE, DECK, DONE, LOG, PARAMS_FILE, RESUME_DECK, RunDir

# restarts every 0.5: a run whose run.json is removed resumes from one
SMALL = dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=1, t_dump=0.2, t_restart=0.5)


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """A finished small run, to damage copies of."""
    out = render.render(geometries.Couette.parse(SMALL), tmp_path_factory.mktemp("done") / "run")
    engine.run(out, screen=False)
    return out


@pytest.fixture
def copy(done, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(done, out)
    return out


def _edit_json(path, change):
    record = json.loads(path.read_text())
    change(record)
    path.write_text(json.dumps(record, indent=2))


def _one_line_error(capsys, *names):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and all(n in err for n in names), err
    return err


def test_temporaries_have_names_no_link_can_be_planted_under(tmp_path):
    # the temporaries were .NAME.partial-PID.SUFFIX: a link planted under this process's PID was
    # written through, then renamed into place
    victim = tmp_path / "victim"
    victim.write_text("precious")
    out = tmp_path / "run"
    out.mkdir()
    for name in (DECK, DATA_FILE, PARAMS_FILE, DONE):
        stem, suffix = os.path.splitext(name)
        (out / f".{stem}.partial-{os.getpid()}{suffix}").symlink_to(victim)
    render.render(geometries.Couette.parse(SMALL), out)
    engine.run(out, screen=False)
    assert victim.read_text() == "precious"
    assert not any((out / name).is_symlink() for name in (DECK, DATA_FILE, PARAMS_FILE, DONE))
    RunDir(out).verify()
    # mkstemp's temporaries are the owner's alone; what is renamed into place is as open() makes it
    umask = os.umask(0)
    os.umask(umask)
    assert (out / PARAMS_FILE).stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_hard_linked_output_is_never_written_through(tmp_path, copy):
    # a fresh start: LAMMPS would truncate the log, and with it the file it shares
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "fresh")
    victim = tmp_path / "victim"
    victim.write_text("precious")
    os.link(victim, out / LOG)
    with pytest.raises(rundir.RunDirError, match="log.lammps has 2 hard links"):
        engine.run(out, screen=False)
    assert victim.read_text() == "precious"
    # a resume cuts the series back to its restart in place
    (copy / DONE).unlink()
    assert engine.resume_point(copy) is not None
    os.link(copy / "wall.dat", tmp_path / "wall-victim")
    before = (tmp_path / "wall-victim").read_bytes()
    with pytest.raises(rundir.RunDirError, match="wall.dat has 2 hard links"):
        engine.run(copy, screen=False)
    assert (tmp_path / "wall-victim").read_bytes() == before


@pytest.mark.parametrize("name", [PARAMS_FILE, DECK])
@pytest.mark.parametrize("command", ["run", "analyze"])
def test_a_fifo_never_blocks_run_or_analyze(copy, name, command):
    if command == "run":
        (copy / DONE).unlink()  # an unfinished run: the runner itself reads the files
    (copy / name).unlink()
    os.mkfifo(copy / name)
    # in a process of its own: one blocked on the FIFO (or taken down by LAMMPS reading it) is
    # killed at the timeout, and the test fails
    done = subprocess.run([sys.executable, "-m", "granflow_wf.cli", command, str(copy)], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2
    err = done.stderr.strip()
    assert len(err.splitlines()) == 1 and f"{copy / name} is not a plain file" in err, err


def test_params_json_edited_between_render_and_run_is_refused(tmp_path, capsys):
    # the deck would run at U = 5 and the analysis read U = 50
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    _edit_json(out / PARAMS_FILE, lambda r: r["params"].update(U=50.0))
    assert cli.main(["run", str(out), "--quiet"]) == 2
    _one_line_error(capsys, f"{out / PARAMS_FILE}: changed since it was rendered", "--overwrite")
    assert not (out / LOG).exists()


@pytest.mark.parametrize("name", [DECK, RESUME_DECK, DATA_FILE])
def test_a_deck_or_data_file_edited_before_a_resume_is_refused(copy, capsys, name):
    # it used to start over silently under the edited deck, params.json still the old one
    (copy / DONE).unlink()
    series = (copy / "wall.dat").read_bytes()
    with open(copy / name, "a") as f:
        f.write("\n")
    assert cli.main(["run", str(copy), "--quiet"]) == 2
    _one_line_error(capsys, f"{copy / name}: changed since it was rendered", "render it again")
    assert (copy / "wall.dat").read_bytes() == series


def _hold_lock(run_dir):
    """The runner's lock, held as a runner holds it (flock on .granflow.lock)."""
    fd = os.open(run_dir / rundir.LOCK, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    return fd


def test_render_is_refused_while_a_run_holds_the_lock(copy):
    p = geometries.Couette.parse(SMALL)
    fd = _hold_lock(copy)
    try:
        outputs = {f.name: f.read_bytes() for f in copy.iterdir()}
        for overwrite in (False, True):
            with pytest.raises(rundir.RunDirError, match="another granflow run or render is using this directory"):
                render.render(p.replace(U=10), copy, overwrite=overwrite)
        # neither the parameters nor the outputs nor the lock changed under the run
        assert {f.name: f.read_bytes() for f in copy.iterdir()} == outputs
    finally:
        os.close(fd)
    render.render(p.replace(U=10), copy, overwrite=True)
    assert RunDir(copy).params.U == 10


def test_a_finished_run_is_not_run_again_and_another_engine_needs_overwrite(copy, capsys):
    (copy / "summary.json").write_text("{}")  # what an analysis wrote of this run
    stamps = {name: (copy / name).stat().st_mtime_ns for name in ("wall.dat", LOG, DONE)}
    assert cli.main(["run", str(copy), "--quiet"]) == 0
    out = capsys.readouterr().out.strip()
    assert len(out.splitlines()) == 1 and "has finished already" in out, out
    assert {name: (copy / name).stat().st_mtime_ns for name in stamps} == stamps
    assert engine.run(copy, screen=False) == RunDir(copy).result()  # the library says the same, quietly
    series = (copy / "wall.dat").read_bytes()
    assert cli.main(["run", str(copy), "--quiet", "--engine", "reference"]) == 2
    _one_line_error(capsys, "holds a finished lammps run", "--overwrite")
    assert (copy / "wall.dat").read_bytes() == series
    # --overwrite runs it again from the start, and its old analysis is gone
    assert cli.main(["run", str(copy), "--quiet", "--overwrite"]) == 0
    assert not (copy / "summary.json").exists()
    assert RunDir(copy).verify()["resumed_from"] is None


def test_a_packing_whose_params_json_was_edited_before_its_run_is_refused(tmp_path):
    # settled at e = 0.82, its params.json edited to claim 0.92 before it ran: its run.json
    # records the edited file, so only the identity that render recorded shows the edit
    pack = render.render(geometries.Couette.parse(dict(SMALL, e=0.82)).packing(), tmp_path / "packing")
    engine.run(pack, screen=False)
    _edit_json(pack / PARAMS_FILE, lambda r: r["params"].update(e=0.92))
    edited = hashlib.sha256((pack / PARAMS_FILE).read_bytes()).hexdigest()
    _edit_json(pack / DONE, lambda r: r["fingerprint"]["hashes"].update({PARAMS_FILE: edited}))
    run = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    with pytest.raises(engine.RunError, match=r"packing .* cannot be used: .*params.json: changed since it was "
                                              "rendered"):
        engine.run(run, screen=False, packing=pack)
    assert not RunDir(run).is_done()


@pytest.mark.parametrize("value", ["inf", "-inf"])
def test_a_series_holding_a_non_finite_value_is_refused(copy, value):
    lines = (copy / "wall.dat").read_text().splitlines(keepends=True)
    fields = lines[5].split()
    fields[2] = value
    lines[5] = " ".join(fields) + "\n"
    (copy / "wall.dat").write_text("".join(lines))
    with pytest.raises(rundir.RunDirError, match=f"wall.dat: the line of step {fields[0]} holds a value that is not "
                                                 "finite"):
        RunDir(copy).series()


RUN_JSON = {
    "not JSON": lambda text: text[:-20],
    "not an object": lambda text: "[]",
    "no fingerprint": lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "fingerprint"}),
    "a fingerprint of the wrong type": lambda text: json.dumps({**json.loads(text), "fingerprint": "x"}),
    "its series' steps missing": lambda text: text.replace('"first"', '"firs"'),
    "steps a string": lambda text: json.dumps({**json.loads(text), "steps": "5"}),
    "no hashes of its outputs (an older run)": lambda text: text.replace('"outputs"', '"outputz"'),
}


@pytest.mark.parametrize("what", RUN_JSON)
def test_a_malformed_run_json_is_named_not_a_traceback(copy, capsys, what):
    text = (copy / DONE).read_text()
    (copy / DONE).write_text(RUN_JSON[what](text))
    with pytest.raises(rundir.RunDirError, match="run.json"):
        RunDir(copy).verify()
    for command in (["analyze", str(copy)], ["run", str(copy), "--quiet"]):
        assert cli.main(command) == 2
        _one_line_error(capsys, f"{copy / DONE}: ", "--overwrite")


@pytest.mark.parametrize("change, named", [
    (lambda r: r.update(derived=[]), "derived is [], not an object"),
    (lambda r: r.update(species="x"), 'species is "x", not an object'),
    (lambda r: r.pop(rundir.SHA256), "sha256 is missing"),
])
def test_a_params_json_of_the_wrong_shape_is_named_not_a_traceback(tmp_path, capsys, change, named):
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    _edit_json(out / PARAMS_FILE, change)
    assert cli.main(["run", str(out), "--quiet"]) == 2
    _one_line_error(capsys, f"{out / PARAMS_FILE}: {named}", "render the run again")


@pytest.mark.parametrize("args", [["--engine", "liggghts"], ["--packing", "UNRUN"],
                                  ["--ranks", "2", "--max-ranks", "2", "--mpi", "no-such-mpiexec"]])
def test_run_overwrite_refused_for_another_reason_keeps_the_finished_run(copy, tmp_path, capsys, args):
    # --overwrite clears only once nothing else can refuse the run (it cleared first, then refused)
    unrun = render.render(geometries.Couette.parse(SMALL).packing(), tmp_path / "unrun")
    args = [str(unrun) if a == "UNRUN" else a for a in args]
    assert cli.main(["run", str(copy), "--overwrite", *args]) == 2
    capsys.readouterr()
    assert (copy / DONE).exists() and (copy / "wall.dat").exists()
    assert RunDir(copy).verify()


def test_render_overwrite_clears_the_runs_outputs_and_nothing_else(copy, tmp_path):
    (copy / "notes.txt").write_text("mine")
    render.render(geometries.Couette.parse(SMALL), copy, overwrite=True)
    assert (copy / "notes.txt").read_text() == "mine"
    assert not (copy / DONE).exists() and not (copy / "wall.dat").exists()
    # a directory that never held a run of ours: nothing of it is removed
    other = tmp_path / "other"
    other.mkdir()
    (other / "wall.dat").write_text("someone else's")
    render.render(geometries.Couette.parse(SMALL), other, overwrite=True)
    assert (other / "wall.dat").read_text() == "someone else's"


def test_a_restart_of_another_run_is_never_resumed_from(done, copy, tmp_path):
    # the same deck with another seed: its restart files, with their own checksums, planted in a
    # copy of the first run, resumed as if they were its own
    other = render.render(geometries.Couette.parse({**SMALL, "seed": 777}), tmp_path / "other")
    engine.run(other, screen=False)
    assert (other / DECK).read_bytes() == (done / DECK).read_bytes()
    (copy / DONE).unlink()
    for name in rundir.RESTARTS:
        for f in (name, name + rundir.CHECKSUM):
            shutil.copyfile(other / f, copy / f)
    assert not any(engine.checksum_holds(copy / name) for name in rundir.RESTARTS)
    assert all(engine.checksum_holds(done / name) for name in rundir.RESTARTS)


@pytest.mark.parametrize("name", ["wall.dat", "dump.lammpstrj", "contacts.dump"])
def test_a_deleted_series_or_dump_is_named_missing(copy, name):
    (copy / name).unlink()
    with pytest.raises(rundir.RunDirError, match=f"{name}: missing, though the run wrote it"):
        RunDir(copy).verify()


def test_run_of_a_directory_without_a_run_says_only_that(tmp_path, capsys):
    assert cli.main(["run", str(tmp_path / "none")]) == 2
    out = capsys.readouterr()
    assert out.out == "" and "no such run directory" in out.err  # not "the engine's log is ..." of no log


def test_a_deleted_end_state_is_named_missing_and_a_packing_file_is_no_packing(done, copy, tmp_path):
    (copy / rundir.PACKING_STATE).unlink()
    with pytest.raises(rundir.RunDirError, match="final.restart: missing, though the run wrote it"):
        RunDir(copy).verify()
    fresh = render.render(geometries.Couette.parse(SMALL), tmp_path / "fresh")
    with pytest.raises(engine.RunError, match="is not a run directory"):
        engine.run(fresh, screen=False, packing=done / PARAMS_FILE)


def test_render_overwrite_that_fails_keeps_the_old_run(copy, monkeypatch):
    # a packing that cannot be built: refused before anything of the old run is cleared
    def refuse(self):
        raise ValueError("no packing")

    monkeypatch.setattr(geometries.Couette, "configuration", refuse)
    with pytest.raises(ValueError, match="no packing"):
        render.render(geometries.Couette.parse(SMALL), copy, overwrite=True)
    assert (copy / DONE).exists() and RunDir(copy).verify()

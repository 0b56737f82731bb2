"""A run directory you can trust: bad values are named, links are never written through, one
runner at a time, a finished run is not rendered over by accident, and default names never
collide. Every link these tests plant points into their own tmp directory."""
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from granflow_wf import engine, geometries, params, render, rundir, study
from granflow_wf.engine import probe
from granflow_wf.rundir import RunDir

SMALL = dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=1, t_dump=0.2)


@pytest.mark.parametrize("settings, key", [
    (dict(t_shear=1e308), "t_shear"), (dict(t_sample=1e308), "t_sample"), (dict(t_restart=1e308), "t_restart"),
    (dict(t_thermo=1e308), "t_thermo"), (dict(t_dump=1e308), "t_dump"), (dict(dt=5e-324), "t_"),
    (dict(M_w=5e-324), "M_w"), (dict(N=10**12), "N"), (dict(k_n=1e308), "k_n"), (dict(P_ext=1e308), "P_ext"),
])
def test_values_that_overflowed_are_refused_naming_the_key(settings, key):
    with pytest.raises(params.ParamError, match=key):
        geometries.Couette.parse(settings)


def test_a_link_planted_in_a_run_directory_is_never_written_through(tmp_path):
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    victim = tmp_path / "victim"
    victim.write_text("precious")
    for name in ("log.lammps", "wall.dat", "restart.b", "dump.lammpstrj"):
        (out / name).symlink_to(victim)
        with pytest.raises(rundir.RunDirError, match=f"{name} is a link"):
            engine.run(out, screen=False)
        (out / name).unlink()
    assert victim.read_text() == "precious"
    # render replaces a link under its own files' names, and leaves the target alone
    (out / rundir.DATA_FILE).unlink()
    (out / rundir.DATA_FILE).symlink_to(victim)
    render.render(geometries.Couette.parse(SMALL), out)
    assert victim.read_text() == "precious" and not (out / rundir.DATA_FILE).is_symlink()


def test_one_runner_at_a_time_and_no_render_beside_it(tmp_path):
    p = geometries.Couette.parse(dict(SMALL, t_shear=200))
    out = render.render(p, tmp_path / "run")
    first = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "run", str(out), "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while not (out / "wall.dat").exists() and time.time() < deadline:
            time.sleep(0.05)
        assert first.poll() is None, "the first run ended before the second could start"
        with pytest.raises(rundir.RunDirError, match="another granflow run or render is using this directory"):
            engine.run(out, screen=False)
        # a render beside the run would have it analysed as another U; with --overwrite it would
        # remove the outputs and the lock under it
        rendered = {name: (out / name).read_bytes() for name in rundir.RENDERED}
        for overwrite in (False, True):
            with pytest.raises(rundir.RunDirError, match="another granflow run or render is using this directory"):
                render.render(p.replace(U=10), out, overwrite=overwrite)
        assert {name: (out / name).read_bytes() for name in rundir.RENDERED} == rendered
        assert (out / rundir.LOCK).exists() and (out / "wall.dat").exists()
    finally:
        first.kill()
        first.wait()
    assert not (out / rundir.DONE).exists()


def test_a_finished_run_is_not_rendered_over_unless_asked_and_then_starts_clean(tmp_path):
    p = geometries.Couette.parse(SMALL)
    out = render.render(p, tmp_path / "run")
    engine.run(out, screen=False)
    with pytest.raises(render.RenderError, match="holds a finished run"):
        render.render(p.replace(U=10), out)
    assert RunDir(out).params.U == 5
    lock = (out / rundir.LOCK).stat().st_ino
    render.render(p.replace(U=10), out, overwrite=True)
    assert RunDir(out).params.U == 10
    left = {f.name for f in out.iterdir()}
    assert left == {*rundir.RENDERED, rundir.LOCK}, left  # the old run's outputs are gone
    # the lock stays the same file: had render removed it, a runner still running would hold a
    # lock on a file no longer here, and a second runner could lock a new one beside it
    assert (out / rundir.LOCK).stat().st_ino == lock


def test_an_unfinished_run_says_how_to_resume_it(tmp_path):
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    with pytest.raises(rundir.RunDirError, match=re.escape(f"`granflow run {out}` resumes it")):
        RunDir(out).result()


def test_default_names_differ_for_different_parameters():
    a, b = geometries.Couette.parse(dict(U=10)), geometries.Couette.parse(dict(U=10.0000001))
    assert a.unique_name() != b.unique_name()
    small = geometries.Couette.parse(dict(U=10, N=150, L=15))
    assert small.name() == a.name() and small.unique_name() != a.unique_name()
    assert a.unique_name() == a.name() == "e0.92_P24_U10"


@pytest.mark.parametrize("change, message", [
    (lambda c: c.update(profile="smoke\n"), "does not match"),
    (lambda c: c["profiles"]["smoke"]["validation"]["couette"].update(seeds=[1, 1]), "non-unique"),
    (lambda c: c["profiles"]["smoke"]["mpi_check"].update(ranks=[2, 2]), "non-unique"),
    (lambda c: c["profiles"]["smoke"]["mpi_check"].update(ranks=[1, 100000]), "greater than the maximum"),
    (lambda c: c["profiles"]["smoke"]["mpi_check"].update(t_steady=float("nan")), "not a finite number"),
])
def test_config_values_that_slipped_through_are_refused(change, message):
    config = yaml.safe_load(open(Path(__file__).resolve().parent.parent / "config" / "config.yaml"))
    config["profile"] = "smoke"
    change(config)
    with pytest.raises(params.ParamError, match=message):
        study.validate(config)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished small run, to damage copies of."""
    # long enough to analyse: 60 frames after a settling of 0.5
    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=6, t_dump=0.1)),
                        tmp_path_factory.mktemp("finished") / "run")
    engine.run(out, screen=False)
    return out


def _lines(path):
    return path.read_bytes().splitlines(keepends=True)


DAMAGE = {
    "the dump cut at a frame boundary": ("dump.lammpstrj", lambda b: b[: b.rfind(b"ITEM: TIMESTEP")]),
    "the series missing its last lines": ("wall.dat", lambda b: b"".join(b.splitlines(keepends=True)[:-5])),
    "a gap in the series": ("wall.dat", lambda b: b"".join(line for k, line in enumerate(b.splitlines(keepends=True))
                                                           if not 3 <= k < 8)),
    "a line repeated": ("wall.dat", lambda b: b + b.splitlines(keepends=True)[-1]),
    "a frame repeated": ("dump.lammpstrj", lambda b: b + b[b.rfind(b"ITEM: TIMESTEP"):]),
    "params.json edited by hand": ("params.json", lambda b: b.replace(b'"L": 10.0', b'"L": 10.5')),
    # the steps as they were, values changed: only a hash of the bytes shows it
    "P_xy multiplied by 1000 from line 20 on": ("wall.dat", lambda b: _scaled(b, 20, 2, 1000)),
    "a grain moved in the dump's last frame": ("dump.lammpstrj", lambda b: _scaled(b, b"ITEM: ATOMS", 2, 2)),
    "a contact force changed in the contact dump": ("contacts.dump", lambda b: _scaled(b, b"ITEM: ENTRIES", 2, 2)),
}


def _scaled(data: bytes, start: int | bytes, column: int, factor: float) -> bytes:
    """``data`` with ``column`` multiplied by ``factor`` on every line from line ``start`` on,
    or (bytes) on every line after the last one that starts so; comment and ITEM lines left alone."""
    lines = data.splitlines(keepends=True)
    if isinstance(start, bytes):
        start = max(k for k, line in enumerate(lines) if line.startswith(start)) + 1
    for k in range(start, len(lines)):
        fields = lines[k].split()
        if fields and not lines[k].startswith((b"#", b"ITEM")):
            fields[column] = repr(float(fields[column]) * factor).encode()
            lines[k] = b" ".join(fields) + b"\n"
    return b"".join(lines)


@pytest.mark.parametrize("what", DAMAGE)
def test_a_damaged_run_is_not_analysed(finished, tmp_path, what):
    import shutil

    from granflow_wf import cli

    out = tmp_path / "run"
    shutil.copytree(finished, out)
    name, damage = DAMAGE[what]
    (out / name).write_bytes(damage((out / name).read_bytes()))
    with pytest.raises((rundir.RunDirError, params.ParamError)):
        RunDir(out).verify()
    assert cli.main(["analyze", str(out)]) == 2
    assert not (out / "summary.json").exists()


def test_the_undamaged_run_is_analysed(finished, tmp_path):
    import shutil

    from granflow_wf import cli

    out = tmp_path / "run"
    shutil.copytree(finished, out)
    assert cli.main(["analyze", str(out)]) == 0


def test_a_run_too_short_to_analyse_says_so(tmp_path):
    from granflow_wf import cli

    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    engine.run(out, screen=False)
    with pytest.raises(rundir.RunDirError, match="too short to analyse.*t_dump"):
        cli._analyze(type("Args", (), {"run_dir": str(out)}))


def test_a_dump_that_ends_inside_a_frame_never_finishes_a_run(tmp_path):
    # a resumed run whose dump was left ending in a frame's first lines: the runner refuses to
    # mark it finished
    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    engine.run(out, screen=False)
    (out / rundir.DONE).unlink()
    with open(out / rundir.DUMP, "ab") as f:
        f.write(b"ITEM: TIMESTEP\n1\n")
    run = RunDir(out)
    with pytest.raises(rundir.RunDirError, match="cut short"):
        run.check_complete(run.params.total_steps())


def _processes_with(text: str) -> list[int]:
    """The PIDs whose command line holds ``text``."""
    from pathlib import Path

    found = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and text in (proc / "cmdline").read_bytes().decode(errors="replace"):
                found.append(int(proc.name))
        except OSError:
            continue
    return found


@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM"])
def test_mpi_ranks_die_with_their_runner(tmp_path, how):
    import os
    import signal

    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=200)), tmp_path / "run")
    runner = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "run", str(out), "--quiet", "--ranks", "2"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    # the ranks' command lines hold the job, which names the run directory
    while len(_processes_with(f'"run_dir": "{out}"')) < 2 and time.time() < deadline:
        time.sleep(0.1)
    assert len(_processes_with(f'"run_dir": "{out}"')) >= 2, "the ranks never started"
    os.kill(runner.pid, getattr(signal, how))
    runner.wait()
    deadline = time.time() + 10
    while _processes_with(f'"run_dir": "{out}"') and time.time() < deadline:
        time.sleep(0.1)
    assert not _processes_with(f'"run_dir": "{out}"'), "ranks outlived their runner"


@pytest.mark.parametrize("md_engine", ["lammps", "liggghts"])
def test_a_damaged_restart_is_passed_over_without_harm_to_the_runner(tmp_path, md_engine):
    # a restart whose header is garbage (LAMMPS aborts the process that reads it; LIGGGHTS
    # echoes non-UTF-8 bytes): the probe says it cannot be read, and a resume takes the other
    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=2, t_restart=0.5, engine=md_engine)),
                        tmp_path / "run")
    engine.run(out, screen=False)
    steps = {name: engine.restart_step(out / name, md_engine) for name in rundir.RESTARTS}
    assert all(s is not None for s in steps.values())
    newer = max(steps, key=steps.get)
    data = bytearray((out / newer).read_bytes())
    data[8:200] = bytes(range(192, 256)) * 3
    (out / newer).write_bytes(bytes(data))
    assert engine.restart_step(out / newer, md_engine) is None
    older = min(steps, key=steps.get)
    assert engine.resume_point(out) == engine.Restart(older, steps[older])


@pytest.mark.parametrize("text, read_as", [("0150", 104), ("010", 8), ("1:30", 90), ("0x1F", 31)])
def test_a_yaml_11_number_in_a_config_file_stops_snakemake_naming_it(tmp_path, text, read_as):
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    config = (root / "config" / "config.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    # the smoke profile's couette cell: N: 150 becomes the YAML 1.1 form
    bad.write_text(config.replace("fixed: {N: 150, L: 15,", f"fixed: {{N: {text}, L: 15,", 1))
    assert bad.read_text() != config
    # planned in a directory of its own: the repository's results (a smoke run) would change the plan
    out = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--directory", str(tmp_path), "--snakefile",
                          str(root / "Snakefile"), "--configfile", str(bad), "--config", "profile=smoke"],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert f"'{text}' would be read as the number {read_as}" in out.stdout + out.stderr


def test_a_restart_damaged_after_it_was_whole_is_never_resumed(tmp_path):
    # LAMMPS reads many damaged restarts back as valid: each is checksummed once whole, and a
    # resume takes only one whose checksum holds
    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=2, t_restart=0.5)), tmp_path / "run")
    engine.run(out, screen=False)
    assert all(engine.checksum_holds(out / name) for name in rundir.RESTARTS)
    resume = engine.resume_point(out)
    newer = resume.file
    data = bytearray((out / newer).read_bytes())
    data[len(data) // 2] ^= 0xFF  # one flipped byte among the atoms
    (out / newer).write_bytes(bytes(data))
    assert engine.restart_step(out / newer) == resume.step  # LAMMPS itself reads it back without a word
    assert not engine.checksum_holds(out / newer)
    assert engine.resume_point(out).file != newer


@pytest.mark.parametrize("text", ["{not json", '{"geometry": "couette"}'])
def test_a_malformed_params_json_is_named_not_a_traceback(tmp_path, capsys, text):
    from granflow_wf import cli

    out = render.render(geometries.Couette.parse(SMALL), tmp_path / "run")
    (out / rundir.PARAMS_FILE).write_text(text)
    for command in (["run", str(out), "--quiet"], ["analyze", str(out)]):
        assert cli.main(command) == 2
        assert "params.json" in capsys.readouterr().err


def test_keys_alone_lists_the_geometries(capsys):
    from granflow_wf import cli

    assert cli.main(["keys"]) == 0
    listed = {line.split()[0] for line in capsys.readouterr().out.splitlines()}
    assert listed == set(geometries.GEOMETRIES)


def test_a_config_without_fig4_plans_a_study_without_its_summary(tmp_path, snakemake):
    config = yaml.safe_load((tmp_path / "config" / "config.yaml").read_text())
    del config["profiles"]["smoke"]["figures"]["fig4"]
    bad = tmp_path / "nofig4.yaml"
    bad.write_text(yaml.safe_dump(config))
    out = subprocess.run(snakemake + ["-n", "--configfile", str(bad), "--replace-workflow-config",
                                      "--config", "profile=smoke"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "rule summary:" not in out.stdout and "rule simulate:" in out.stdout


def test_analyze_says_why_a_number_is_missing(capsys):
    # the Couette headline names a sliding bottom wall and a run that is not steady
    s = {"U": 10.0, "t_steady": 3.0, "V_static": {"value": 0.39, "error": 0.01},
         "top_slip": {"value": 1.0, "error": 0.1},
         "stationarity": {"momentum_x": {"slope": 85.0, "error": 4.7, "drift": 0.76, "steady": False}, "steady": False},
         "h": {"value": 12.2, "error": 0.03}}
    line = geometries.Couette.analysis().headline(s)
    assert "gamma_c = none" in line and "V_static = 0.39" in line and "momentum_x drifts by +76%" in line


def test_a_run_prints_progress_not_lammps_boilerplate(tmp_path):
    # LAMMPS's own output goes to log.lammps; the runner prints a progress line at most every
    # 10 s (not a terminal) and its last line
    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=3)), tmp_path / "run")
    done = subprocess.run([sys.executable, "-m", "granflow_wf.cli", "run", str(out)], capture_output=True, text=True)
    assert done.returncode == 0
    lines = done.stdout.splitlines()
    assert len(lines) <= 3 and lines[-1].startswith("finished") and "Neighbor list" not in done.stdout
    assert "Neighbor list" in (out / rundir.LOG).read_text()
    p = geometries.Couette.parse(dict(SMALL, t_shear=3))
    line = engine.Progress(out / rundir.LOG, p, 0).line(p.total_steps() // 2, 2.0)
    assert line.startswith(f"t = {p.total_steps() // 2 * p.dt:.1f} of {p.total_steps() * p.dt:.1f} (d/g)^1/2 (50%)")
    assert "steps/s" in line and "00:00:02 left" in line


def test_a_probe_that_aborts_leaves_the_runner_standing(tmp_path, monkeypatch):
    # LAMMPS aborts the whole process on some damaged restart headers; the probe runs in a child
    # process, so an abort there only marks the restart unreadable. The child here aborts as
    # LAMMPS would (SIGABRT), whatever the file
    out = render.render(geometries.Couette.parse(dict(SMALL, t_shear=2, t_restart=0.5)), tmp_path / "run")
    engine.run(out, screen=False)
    aborts = tmp_path / "aborts"
    aborts.write_text("#!/bin/sh\nkill -ABRT $$\n")
    aborts.chmod(0o755)
    # the probe starts its child with the interpreter its module sees as sys.executable
    monkeypatch.setattr(probe.sys, "executable", str(aborts))
    assert engine.restart_step(out / rundir.RESTARTS[0]) is None
    assert engine.resume_point(out) is None  # no readable restart: the run would start again


@pytest.mark.parametrize("geometry, settings", [("couette", dict(U=1e308)), ("stickslip", dict(k_sp=1e308)),
                                                ("collision", dict(x1=1e308)),
                                                ("couette", dict(U_pre=1e308)), ("couette", dict(L=1e308))])
def test_numbers_far_beyond_any_cell_are_refused_naming_the_key(geometry, settings):
    # render accepted them and the run failed in LAMMPS without naming them ("Non-numeric variable
    # value", "Bad grid of processors")
    key = next(iter(settings))
    with pytest.raises(params.ParamError, match=f"{key} = 1e\\+308 is not allowed: it is far beyond any cell"):
        geometries.geometry_class(geometry).parse(settings)


def test_a_run_that_dumped_no_frame_is_refused_by_analyze_in_one_line(tmp_path):
    # the default t_dump (1) is longer than the shear: no frame (MDAnalysis raised an EOFError)
    out = render.render(geometries.Couette.parse(dict(N=60, L=10, t_settle=0.5, t_shear=0.5)), tmp_path / "run")
    engine.run(out, screen=False)
    with pytest.raises(rundir.RunDirError, match="holds no frame: the run dumped none"):
        RunDir(out).universe()


def test_a_terminal_that_cannot_show_the_keys_characters_gets_escapes():
    import os

    out = subprocess.run([sys.executable, "-m", "granflow_wf.cli", "keys", "couette"], capture_output=True, text=True,
                         env={**os.environ, "PYTHONIOENCODING": "ascii"})
    assert out.returncode == 0 and "\\u2265" in out.stdout, out.stderr[-500:]


def test_a_profile_without_validation_plans_without_tracebacks(snakemake, tmp_path):
    config = yaml.safe_load((tmp_path / "config" / "config.yaml").read_text())
    config["profiles"]["smoke"].pop("validation")
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    out = subprocess.run(snakemake + ["-n", "--config", "profile=smoke"], capture_output=True, text=True)
    assert "InputFunctionException" not in out.stdout + out.stderr and "Traceback" not in out.stdout + out.stderr, \
        (out.stdout + out.stderr)[-2000:]

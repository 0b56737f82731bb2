"""The runner: the libmpi preload, and errors that name the run."""
import os
import subprocess
import sys

import pytest

from granflow_wf import engine, geometries, render, rundir
from granflow_wf.rundir import RunDir


def test_lammps_imports_without_ld_library_path():
    # without site's .pth files (python -S: no preload of make install's), the wheel's module
    # fails with OSError: libmpi.so.12; granflow's own loader preloads the library itself
    import sysconfig
    from pathlib import Path

    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    paths = [sysconfig.get_paths()["purelib"], str(Path(__file__).resolve().parent.parent)]
    start = f"import sys; sys.path[:0] = {paths!r}; "
    bare = subprocess.run([sys.executable, "-S", "-c", start + "import lammps; lammps.lammps(cmdargs=['-log', 'none', "
                           "'-screen', 'none'])"], env=env, capture_output=True, text=True)
    fixed = subprocess.run([sys.executable, "-S", "-c", start + "from granflow_wf import engine; "
                            "print(engine.lammps_version())"], env=env, capture_output=True, text=True)
    assert fixed.returncode == 0, fixed.stderr
    assert fixed.stdout.strip() == "20250722"
    assert bare.returncode != 0 and "libmpi" in bare.stderr


def test_lammps_failure_names_the_run_and_its_parameters(tmp_path):
    p = geometries.Collision.parse({"vx1": 1.0})
    out = render.render(p, tmp_path)
    deck = out / "in.lammps"
    deck.write_text(deck.read_text().replace("run             ", "run_typo        "))
    rundir.seal(out)  # as if render had written the typo (a run refuses a deck render did not write)
    with pytest.raises(engine.RunError) as err:
        engine.run(out, screen=False)
    text = str(err.value)
    assert str(out) in text and "run_typo" in text and "vx1=1.0" in text
    assert not RunDir(out).is_done()
    assert (out / "log.lammps").exists()  # LAMMPS's own text is where the error points


def test_an_output_is_whole_or_absent(tmp_path):
    # a writer that fails half-way leaves neither a partial file nor its temporary
    from granflow_wf import atomic

    target = tmp_path / "summary.json"
    with pytest.raises(RuntimeError):
        with atomic.replacing(target) as tmp:
            tmp.write_text('{"half": ')
            raise RuntimeError("disk full")
    assert list(tmp_path.iterdir()) == []
    atomic.write_json(target, {"whole": 1})
    assert target.read_text() == '{\n  "whole": 1\n}\n' and len(list(tmp_path.iterdir())) == 1


def test_same_parameters_and_seed_give_identical_outputs(tmp_path):
    from granflow_wf import render

    p = geometries.Couette.parse(dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=1, t_dump=0.2))
    runs = [render.render(p, tmp_path / name) for name in ("a", "b")]
    for out in runs:
        engine.run(out, screen=False)
    for name in ("wall.dat", "dump.lammpstrj", "contacts.dump", "in.lammps", "initial.data"):
        assert (runs[0] / name).read_bytes() == (runs[1] / name).read_bytes(), name
    record = RunDir(runs[0]).record
    assert record["versions"]["git"] not in ("", None) and record["params"]["seed"] == p.seed


def test_a_truncated_dump_is_an_error_not_a_thinner_profile(tmp_path):
    from granflow_wf import render


    p = geometries.Couette.parse(dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=1, t_dump=0.2))
    out = render.render(p, tmp_path / "run")
    engine.run(out, screen=False)
    dump = out / rundir.CONTACTS
    text = dump.read_bytes()
    dump.write_bytes(text[: len(text) - 40])  # the last frame loses its last contacts
    with pytest.raises(ValueError, match="cut short"):
        rundir.read_contacts(dump)
    RunDir(out).universe()  # whole: reads
    grains = out / rundir.DUMP
    text = grains.read_bytes()
    grains.write_bytes(text[: len(text) - 300])
    with pytest.raises(ValueError, match="cut short"):
        RunDir(out).universe()
    series = out / "wall.dat"
    text = series.read_bytes()
    series.write_bytes(text[: len(text) - 20])  # the last line loses its last columns
    with pytest.raises(rundir.SeriesError, match="incomplete"):
        RunDir(out).series()


def test_a_series_stride_samples_the_series_without_touching_the_trajectory(tmp_path):
    # the stride only thins the samples of each window: the dumps stay identical to the last
    # digit, the series keeps one line a window, and a line's time is the mean of its samples
    import numpy as np



    # a window of 1000 steps, a whole number of strides: the settling (whole windows) and so
    # the start of the shear are the same step in both runs
    base = geometries.Couette.parse(dict(N=60, L=10, M_w=10, U=5, t_settle=1.12, t_sample=0.112, t_shear=2, t_dump=0.5,
                                    series_stride=1))
    strided = base.replace(series_stride=10)
    n = strided.derived()["sample_steps"]
    assert n == base.derived()["sample_steps"] == 1000
    # otherwise the window is rounded to whole strides
    assert geometries.Couette.parse(dict(series_stride=10)).derived()["sample_steps"] == 890
    runs = {}
    for name, p in (("every", base), ("strided", strided)):
        d = render.render(p, tmp_path / name)
        engine.run(d, screen=False)
        runs[name] = d
    every, thin = RunDir(runs["every"]).series(), RunDir(runs["strided"]).series()
    assert thin.step.diff().dropna().eq(n).all()
    # samples at the window's last step and every 10th before it
    samples = thin.step.to_numpy()[:, None] - 10 * np.arange(n // 10)[None, :]
    assert np.allclose(thin.t, (samples * strided.dt).mean(axis=1), rtol=0, atol=1e-9)
    # the same physics: where both dump, the frames agree to the last digit
    frames = {name: (d / "dump.lammpstrj").read_text().split("ITEM: TIMESTEP\n")[1:] for name, d in runs.items()}
    same = {f.split("\n", 1)[0]: f for f in frames["every"]}
    shared = [f for f in frames["strided"] if f.split("\n", 1)[0] in same]
    assert shared and all(same[f.split("\n", 1)[0]] == f for f in shared)
    assert len(every) == len(thin)


def test_a_plain_import_lammps_works_in_the_environment():
    # as LAMMPS's Python docs show it, without granflow and without LD_LIBRARY_PATH
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    out = subprocess.run([sys.executable, "-c", "import lammps; lmp = lammps.lammps(cmdargs=['-log', 'none', "
                          "'-screen', 'none']); print(lmp.version()); lmp.close()"], capture_output=True, text=True,
                         env=env)
    assert out.returncode == 0 and out.stdout.strip().isdigit(), out.stderr

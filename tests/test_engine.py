"""The runner: the libmpi preload, and errors that name the run."""
import os
import subprocess
import sys

import pytest

from granflow_wf import engine, params, render


def test_lammps_imports_without_ld_library_path():
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    # without the preload the wheel's module fails with OSError: libmpi.so.12
    bare = subprocess.run([sys.executable, "-c", "import lammps; lammps.lammps(cmdargs=['-log','none','-screen','none'])"],
                          env=env, capture_output=True, text=True)
    fixed = subprocess.run([sys.executable, "-c", "from granflow_wf import engine; print(engine.lammps_version())"],
                           env=env, capture_output=True, text=True)
    assert fixed.returncode == 0, fixed.stderr
    assert fixed.stdout.strip() == "20250722"
    if bare.returncode == 0:
        pytest.skip("this environment finds libmpi by itself; the preload is not exercised")
    assert "libmpi" in bare.stderr


def test_lammps_failure_names_the_run_and_its_parameters(tmp_path):
    p = params.Collision.parse({"vx1": 1.0})
    out = render.render(p, tmp_path)
    deck = out / "in.lammps"
    deck.write_text(deck.read_text().replace("run             ", "run_typo        "))
    with pytest.raises(engine.RunError) as err:
        engine.run(out, screen=False)
    text = str(err.value)
    assert str(out) in text and "run_typo" in text and "vx1=1.0" in text
    assert not engine.is_done(out)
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

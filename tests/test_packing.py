"""Shared settled packings and MPI ranks: a run that starts from a packing is the run that
settled itself; a run on 2 ranks goes through the same engine code."""
import json

import pytest

from granflow_wf import engine, geometries, params, render, study
from granflow_wf.rundir import RunDir

SMALL = dict(N=60, L=10, M_w=10, t_settle=2, t_shear=3, t_dump=0.5, t_restart=1)


def _lines(path):
    """The series without its header lines (a resumed run repeats them)."""
    return [line for line in path.read_text().splitlines() if not line.startswith("#")]


@pytest.mark.parametrize("md_engine", params.DECK_ENGINES)
def test_a_run_from_a_shared_packing_is_the_run_that_settled_itself(tmp_path, md_engine):
    p = geometries.Couette.parse({**SMALL, "U": 5, "engine": md_engine})
    pack = render.render(p.packing(), tmp_path / "packing")
    engine.run(pack, screen=False)
    shared = render.render(p, tmp_path / "shared")
    result = engine.run(shared, screen=False, packing=pack)
    alone = render.render(p, tmp_path / "alone")
    engine.run(alone, screen=False)
    assert result["packing"]["step"] == p.derived()["settle_steps"]
    # the same deck from the same state: identical to the last digit, settling included
    assert _lines(shared / "wall.dat") == _lines(alone / "wall.dat")
    assert (shared / "dump.lammpstrj").read_bytes() == (alone / "dump.lammpstrj").read_bytes()
    series = RunDir(shared).series()
    assert series.step.is_monotonic_increasing and series.step.diff().nunique() == 1  # one line a window


def test_runs_that_differ_only_after_the_settling_share_one_packing():
    runs = {f"couette/{u}": geometries.Couette.parse({**SMALL, "U": u}) for u in (1, 5, 10)}
    runs["couette/e82"] = geometries.Couette.parse({**SMALL, "U": 5, "e": 0.82})
    runs["chute/a"] = geometries.Chute.parse(dict(N=60, L=10, theta=20, theta_end=20, t_run=4))
    runs["chute/b"] = geometries.Chute.parse(dict(N=60, L=10, theta=35, theta_end=12, t_hold=1, t_ramp=1, t_run=4))
    packings = study.packings(runs)
    assert len(packings) == 3
    assert all(p.derived()["shear_steps" if p.geometry == "couette" else "run_steps"] == 0 for p in packings.values())


def test_a_packing_of_other_fields_is_refused_naming_them(tmp_path):
    pack = render.render(geometries.Couette.parse({**SMALL, "U": 5, "e": 0.82}).packing(), tmp_path / "packing")
    engine.run(pack, screen=False)
    run = render.render(geometries.Couette.parse({**SMALL, "U": 5}), tmp_path / "run")
    with pytest.raises(engine.RunError, match=r"not this run's packing: e differ"):
        engine.run(run, screen=False, packing=pack)
    unfinished = render.render(geometries.Couette.parse({**SMALL, "U": 5}).packing(), tmp_path / "unfinished")
    with pytest.raises(engine.RunError, match="has not finished"):
        engine.run(run, screen=False, packing=unfinished)
    # the e = 0.82 packing's params.json edited after its run to claim e = 0.92: refused, by name
    edited = json.loads((pack / "params.json").read_text())
    edited["params"]["e"] = 0.92
    (pack / "params.json").write_text(json.dumps(edited))
    with pytest.raises(engine.RunError, match=r"packing .* cannot be used: .*params.json changed after the run"):
        engine.run(run, screen=False, packing=pack)


def test_two_mpi_ranks_run_the_same_deck_through_the_same_engine(tmp_path, capfd):
    p = geometries.Couette.parse({**SMALL, "U": 5})
    d = render.render(p, tmp_path / "mpi")
    result = engine.run(d, screen=True, ranks=2)
    assert result["ranks"] == 2 and json.loads((d / "run.json").read_text())["steps"] == result["steps"]
    assert result["steps"] == p.derived()["settle_steps"] + p.derived()["shear_steps"]
    assert "on 2 procs" in (d / "log.lammps").read_text()
    # LAMMPS's progress lines pass through to ours
    assert "CPULeft" in capfd.readouterr().out
    series = RunDir(d).series()
    assert len(series) == result["steps"] // p.derived()["sample_steps"]


def test_a_missing_mpi_launcher_is_a_clear_error(tmp_path):
    d = render.render(geometries.Couette.parse({**SMALL, "U": 5}), tmp_path / "mpi")
    with pytest.raises(engine.RunError, match="needs the MPI launcher 'no-such-mpiexec'"):
        engine.run(d, screen=False, ranks=2, mpi="no-such-mpiexec")
    with pytest.raises(engine.RunError, match="ranks must be a whole number"):
        engine.run(d, screen=False, ranks=0)

"""What a batch scheduler needs from granflow, without one: the record of the job a run ran in,
one LIGGGHTS rank inside a SLURM job step, MPI ranks that form one job or none, and time limits
and site settings for the SLURM profile. tests/cluster/run.sh runs the study on a real one."""
import json
import shlex
import subprocess
import sys

import pytest

from granflow_wf import cluster, engine, geometries, params, render

#: what srun puts into a job step's environment (a subset, as measured on Slurm 22.05)
SLURM_STEP = {"SLURM_JOB_ID": "4242", "SLURM_JOBID": "4242", "SLURM_STEP_ID": "0", "SLURM_STEPID": "0",
              "SLURM_PROCID": "0", "SLURM_LOCALID": "0", "SLURM_NTASKS": "1", "SLURM_NPROCS": "1",
              "SLURM_STEP_NUM_TASKS": "1", "SLURM_NODEID": "0", "SLURMD_NODENAME": "node7", "SLURM_NODELIST": "node7",
              "SLURM_SRUN_COMM_HOST": "127.0.0.1", "SLURM_SRUN_COMM_PORT": "1", "SLURM_STEP_LAUNCHER_PORT": "1"}


@pytest.mark.parametrize("md_engine", params.DECK_ENGINES)
def test_a_run_records_the_slurm_job_it_ran_in(tmp_path, monkeypatch, md_engine):
    # LIGGGHTS inside a job step: Open MPI reads the step's variables as a direct launch by srun
    # and aborts in MPI_Init unless granflow keeps them from it
    for k, v in SLURM_STEP.items():
        monkeypatch.setenv(k, v)
    p = geometries.Collision.parse(dict(engine=md_engine, t_run=0.02))
    d = render.render(p, tmp_path / "run")
    result = engine.run(d, screen=False)
    assert result["scheduler"] == dict(system="slurm", job_id="4242", node="node7")
    assert json.loads((d / "run.json").read_text())["scheduler"]["job_id"] == "4242"


def test_outside_a_batch_job_the_record_says_so(tmp_path, monkeypatch):
    monkeypatch.delenv("SLURM_JOB_ID", raising=False)
    d = render.render(geometries.Collision.parse(dict(t_run=0.02)), tmp_path / "run")
    assert engine.run(d, screen=False)["scheduler"] is None


def test_mpi_copies_that_are_not_one_job_refuse_to_run(tmp_path):
    # a launcher without a process-management interface (srun under MpiDefault=none) starts
    # each rank as a 1-rank job of its own; every copy would write the same run directory
    d = render.render(geometries.Collision.parse(dict(t_run=0.02)), tmp_path / "run")
    job = json.dumps(dict(run_dir=str(d), args=[], before=[], deck="in.lammps", runner=1, ranks=2, mpi="srun"))
    out = subprocess.run([sys.executable, "-m", "granflow_wf.engine", job], capture_output=True, text=True)
    assert out.returncode == 1
    assert "'srun' started 2 separate copies of a 1-rank job" in out.stdout and "srun --mpi=pmi2" in out.stdout
    assert not (d / "log.lammps").exists()


def test_a_time_limit_follows_the_steps_and_grows_on_retry():
    short = geometries.Couette.parse(dict(N=150, L=15, t_settle=2, t_shear=3))
    long = geometries.Couette.parse(dict(N=7500, L=300, t_settle=20, t_shear=100))
    assert cluster.runtime_minutes(short) == cluster.MIN_RUNTIME_MINUTES
    expected = cluster.RUNTIME_MARGIN * long.total_steps() * 7500 * cluster.GRAIN_STEP_SECONDS["lammps"] / 60
    assert cluster.runtime_minutes(long) == pytest.approx(expected, abs=1)
    assert cluster.runtime_minutes(long, ranks=2) == pytest.approx(expected / 2, abs=1)
    assert cluster.runtime_minutes(long, attempt=3) == 3 * cluster.runtime_minutes(long)
    # the reference DEM is slower per grain-step than LAMMPS
    assert cluster.runtime_minutes(long, engine="reference") > cluster.runtime_minutes(long)


def test_a_site_setting_from_an_unset_variable_is_refused_naming_it(monkeypatch):
    monkeypatch.delenv("GRANFLOW_SLURM_ACCOUNT", raising=False)
    settings = ["tmpdir=system_tmpdir", "slurm_account='$GRANFLOW_SLURM_ACCOUNT'", "runtime=10"]
    with pytest.raises(params.ParamError, match=r"needs the environment variable GRANFLOW_SLURM_ACCOUNT.*sacctmgr"):
        cluster.check_environment(settings)
    monkeypatch.setenv("GRANFLOW_SLURM_ACCOUNT", "")  # empty: the plugin chooses
    cluster.check_environment(settings)
    cluster.check_environment(None)


def test_every_figure_is_drawn_under_the_one_lock():
    # under a cluster executor Snakemake runs the local figure rules in threads, several at once:
    # every function of the package that makes a figure holds pyplot's lock while it draws
    import importlib
    import inspect
    import pkgutil

    import granflow_wf

    drawn = []
    for module in pkgutil.walk_packages(granflow_wf.__path__, "granflow_wf."):
        if module.ispkg or module.name.endswith("__main__"):
            continue
        m = importlib.import_module(module.name)
        for _name, f in inspect.getmembers(m, inspect.isfunction):
            code = inspect.getsource(inspect.unwrap(f))
            if f.__module__ == m.__name__ and ("plt.subplots(" in code or "plt.figure(" in code):
                drawn.append(f)
    # the search finds the figures of every geometry and study
    assert {"fig2", "fig3", "fig4", "fig5", "snapshots", "chute_profiles", "draw", "validation_profiles"} <= {
        f.__name__ for f in drawn}
    assert all(getattr(f, "__wrapped__", None) for f in drawn), [f.__qualname__ for f in drawn
                                                                 if not hasattr(f, "__wrapped__")]


def test_the_slurm_profile_gives_one_rank_runs_no_launcher_and_mpi_runs_srun(snakemake):
    # a dry run through the profile: its resource expressions must come out as values, not text
    # (the MPI check's two-rank run is in the target `beyond`)
    import os
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    env = {**os.environ, "GRANFLOW_SLURM_ACCOUNT": "", "GRANFLOW_SLURM_PARTITION": ""}
    out = subprocess.run(snakemake + ["--profile", str(root / "workflow/profiles/slurm"),
                          "-n", "--forceall", "--cores", "2",
                          "--config", "profile=smoke", "max_ranks=2", "--", "all", "beyond"],
                         capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    runs = [shlex.split(line.split("Shell command: ", 1)[-1].split(" > ")[0]) for line in out.stdout.splitlines()
            if "granflow_wf.cli run" in line and "--ranks" in line]

    def option(args, name):
        return args[args.index(name) + 1]

    launchers = {(option(a, "--ranks"), option(a, "--mpi")) for a in runs}
    assert runs and launchers <= {("1", ""), ("2", "srun --mpi=pmi2")}, launchers
    assert ("2", "srun --mpi=pmi2") in launchers

"""The Snakemake DAG run for real (each test its own small study in its tmp dir): a failing run
is named while the rest goes on, and a killed study resumes its run from its last restart."""
import json
import os
import signal
import subprocess
import time

import yaml

from granflow_wf import engine, study
from granflow_wf.rundir import RunDir


def test_a_failing_run_is_named_and_the_rest_goes_on(tmp_path, snakemake):
    # one run whose grains fall through the wall (k_n = 1: LAMMPS loses atoms), one good run;
    # under --keep-going the good one finishes and the failure names its run and parameters
    good = {"N": 60, "L": 10, "M_w": 10, "U": 5, "t_settle": 0.5, "t_shear": 0.5}
    config = {"profile": "keepgoing", "profiles": {"keepgoing": {
        "runs": {"couette": [{"fixed": good, "sweep": {"k_n": [200000]}},
                             {"fixed": dict(good, t_settle=5), "sweep": {"k_n": [1]}}]},
        "figures": {"fig4": "couette/e0.92_P24_U5_k_n200000", "fig1": ["couette/e0.92_P24_U5_k_n200000"]}}}}
    path = tmp_path / "keepgoing.yaml"
    path.write_text(yaml.safe_dump(config))
    runs = tmp_path / "results" / "keepgoing" / "runs" / "couette"
    # the targets first: --configfile takes every argument after it
    targets = [str((runs / name / "run.json").relative_to(tmp_path)) for name in
               ("e0.92_P24_U5_k_n200000", "e0.92_P24_U5_k_n1")]
    out = subprocess.run(snakemake + targets + ["-j2", "--keep-going", "--nolock", "--configfile", str(path)],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert (runs / "e0.92_P24_U5_k_n200000" / "run.json").exists()
    assert not (runs / "e0.92_P24_U5_k_n1" / "run.json").exists()
    # the atoms are lost while the run's packing settles: that job fails, naming itself
    bad = study.runs(config)["couette/e0.92_P24_U5_k_n1"]
    log = (tmp_path / "results" / "keepgoing" / "logs" / "simulate" / "packings"
           / f"{study.packing_key(bad)}.log").read_text()
    assert "Lost atoms" in log and f"{bad.packing_name()} failed" in log and "k_n=1.0" in log


def test_a_killed_study_resumes_its_run_from_the_last_restart(tmp_path, snakemake):
    # one run through the DAG; kill Snakemake (and with it LAMMPS) once the run has written a
    # restart file past its settling, then run Snakemake again: the run continues from there
    fixed = {"N": 150, "L": 15, "U": 5, "t_settle": 1, "t_shear": 30, "t_restart": 1, "t_dump": 1}
    config = {"profile": "killed",
              "profiles": {"killed": {"runs": {"couette": {"fixed": fixed, "sweep": {"e": [0.92]}}}}}}
    path = tmp_path / "killed.yaml"
    path.write_text(yaml.safe_dump(config))
    p = study.runs(config)["couette/e0.92_P24_U5"]
    run = tmp_path / "results" / "killed" / "runs" / "couette" / "e0.92_P24_U5"
    target = [str((run / "run.json").relative_to(tmp_path)), "-j1", "--nolock", "--configfile", str(path)]
    proc = subprocess.Popen(snakemake + target, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    # past the settling plus two restart intervals: a restart file of the run's own exists
    past = p.derived()["settle_steps"] + 2 * p.derived()["restart_steps"]
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        # restart.a and restart.b alternate from the packing's state on: past the third
        # restart, restart.b (the second, at `past`) is whole, and checksummed
        if (run / "wall.dat").exists() and len(RunDir(run).series()) \
                and RunDir(run).series().step.iloc[-1] > past + p.derived()["restart_steps"] \
                and engine.checksum_holds(run / "restart.b"):
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be killed: make it longer"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (run / "run.json").exists()
    out = subprocess.run(snakemake + target, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    log = (tmp_path / "results" / "killed" / "logs" / "simulate" / "runs" / "couette" / "e0.92_P24_U5.log").read_text()
    resumed = json.loads((run / "run.json").read_text())["resumed_from"]
    assert resumed and resumed["step"] >= past - p.derived()["restart_steps"]
    assert f"resuming from {resumed['file']} at step {resumed['step']}" in log
    # nothing lost and nothing twice: one line a window, to the end of the run
    series = RunDir(run).series()
    assert series.step.diff().nunique() == 1
    assert len(series) == (p.derived()["settle_steps"] + p.derived()["shear_steps"]) // p.derived()["sample_steps"]

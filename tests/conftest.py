import sys
from pathlib import Path

import pytest

from granflow_wf import geometries, params
from granflow_wf.geometries.collision import verification


@pytest.fixture
def run_collision(tmp_path):
    """Render and run one collision on an engine (LAMMPS by default); return its contact."""
    counter = iter(range(1000))

    def _run(engine_name="lammps", **settings):
        c = verification.collision_outcome(settings, engine_name, tmp_path / f"collision{next(counter)}")
        return geometries.Collision.parse(settings), c

    return _run


#: the MD engines that every physics test runs on
MD_ENGINES = list(params.DECK_ENGINES)
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def snakemake(tmp_path):
    """The command that runs Snakemake on the repository's workflow and a copy of its config,
    working in the test's tmp dir: what it writes, and what the repository's own results (a smoke
    run) would change in a plan, stay out of each other's way."""
    (tmp_path / "config").mkdir(exist_ok=True)
    (tmp_path / "config" / "config.yaml").write_bytes((ROOT / "config" / "config.yaml").read_bytes())
    return [sys.executable, "-m", "snakemake", "--directory", str(tmp_path), "--snakefile", str(ROOT / "Snakefile")]


def run_on_engine(request, tmp_path_factory, cls, settings, name):
    """For a fixture parametrised over MD_ENGINES: ``settings`` rendered for its engine and run."""
    p = cls.parse({**settings, "engine": request.param})
    return p, render_and_run(p, tmp_path_factory.mktemp(name))


def render_and_run(p, out):
    """Render ``p`` into ``out`` and run it on LAMMPS; the run directory."""
    from granflow_wf import engine, render

    out = render.render(p, out)
    engine.run(out, screen=False)
    return out


def window_means(p, function, series):
    """``function`` of time averaged over each line's window of steps, as the deck's series
    are (each line is the mean over every series_stride-th of the sample_steps steps that end at
    its step)."""
    import numpy as np

    n, stride = p.derived()["sample_steps"], p.series_stride
    steps = series.step.to_numpy()[:, None] - stride * np.arange(n // stride)[None, :]
    return function(steps * p.dt).mean(axis=1)


def kill_after_restart(out, restart: str = "restart.a"):
    """Run ``out`` in a child process and SIGKILL it as soon as ``restart`` is whole (checksummed,
    so the other restart file has been written after it), long before the end. The resume
    point (an engine.Restart)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from granflow_wf import engine
    from granflow_wf.rundir import RunDir

    # its own session, so that the engine it starts (LIGGGHTS runs as a child process) stops and
    # dies with it
    proc = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "run", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while proc.poll() is None and time.time() < deadline:
        if (out / f"{restart}.sha256").exists():
            # stopped, the restart is checked: on a fast engine the file may already have been
            # written again since its checksum (measured on LIGGGHTS), and then the run goes on
            os.killpg(proc.pid, signal.SIGSTOP)
            if engine.checksum_holds(out / restart):
                break
            os.killpg(proc.pid, signal.SIGCONT)
        time.sleep(0.005)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not RunDir(out).is_done(), "the run finished before it could be killed"
    return engine.resume_point(out)

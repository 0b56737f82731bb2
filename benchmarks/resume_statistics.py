"""A run killed with SIGKILL and resumed, against the same run uninterrupted.

Kills a 150-grain Couette run soon after its second restart file, resumes it, and prints: whether
the wall series is identical up to the restart, how far the two runs drift apart after it, and
the steady means of P_xy and h of both with their block errors. Not a timed test.

    .venv/bin/python benchmarks/resume_statistics.py
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granflow_wf import engine, geometries, render
from granflow_wf.analysis import stats
from granflow_wf.rundir import RunDir

if __name__ == "__main__":
    p = geometries.Couette.parse(dict(N=150, L=15, U=5, t_settle=2, t_shear=20, t_restart=2, t_dump=1))
    work = Path(tempfile.mkdtemp())
    whole, killed = render.render(p, work / "whole"), render.render(p, work / "killed")
    engine.run(whole, screen=False)
    proc = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "run", str(killed), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not (killed / "restart.a.sha256").exists():
        time.sleep(0.01)
    time.sleep(0.3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    step = engine.run(killed, screen=False)["resumed_from"]["step"]
    a, b = RunDir(whole).series(), RunDir(killed).series()
    before, after = a.step <= step, a.step > step
    print(f"resumed at step {step} of {a.step.iloc[-1]}; series identical up to it: {a[before].equals(b[before])}")
    for col in ("Pxy_top", "h"):
        d = np.abs(a[col][after].to_numpy() - b[col][after].to_numpy())
        print(f"|difference| of {col} in the first windows after it: " + ", ".join(f"{x:.2g}" for x in d[:5]))
    late = a.t > p.t_settle + 5
    for label, s in (("uninterrupted", a), ("killed and resumed", b)):
        (m, e), (mh, eh) = (stats.mean_sem(s[c][late].to_numpy()) for c in ("Pxy_top", "h"))
        print(f"{label:20s} P_xy = {m:.3f} ± {e:.3f}   h = {mh:.4f} ± {eh:.4f}")

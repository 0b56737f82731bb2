"""Figures, laid out for reading rather than for print: what the paper shows, and the checks."""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ENGINE_STYLE = {"lammps": dict(color="C0", marker="o", label="LAMMPS (velocity Verlet)"),
                "reference": dict(color="C3", marker="s", label="reference DEM (Gear)")}


def validation_profiles(profiles: dict[str, dict], path: Path, title: str) -> None:
    """V_x(y) and nu(y) of both engines overlaid, with their error bars."""
    fig, (ax_v, ax_n) = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    for engine, prof in profiles.items():
        y = prof["y"][0]
        style = ENGINE_STYLE[engine]
        ok = np.isfinite(prof["V_x"][0])
        ax_v.errorbar(prof["V_x"][0][ok], y[ok], xerr=prof["V_x"][1][ok], ms=4, lw=1, capsize=2, **style)
        ax_n.errorbar(prof["nu"][0], y, xerr=prof["nu"][1], ms=4, lw=1, capsize=2, **style)
    ax_v.set_xlabel(r"$V_x$ [$(gd)^{1/2}$]")
    ax_n.set_xlabel(r"area fraction $\nu$")
    ax_v.set_ylabel(r"$y$ [$d$] (bottom wall at 0)")
    ax_v.legend(loc="upper left", fontsize=8)
    top = max(p["y"][0][p["nu"][0] > 0.01].max() for p in profiles.values())
    ax_v.set_ylim(-1, top + 1)
    fig.suptitle(textwrap.fill(title, 110), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

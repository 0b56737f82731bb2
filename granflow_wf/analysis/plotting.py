"""What every figure shares: pyplot behind one lock, each figure saved with the data it draws as a
CSV beside it, and the snapshots of Figs. 1(a-c) (disks to scale, coloured by their velocity)."""
from __future__ import annotations

import functools
import hashlib
import textwrap
import threading
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from .. import atomic, build  # noqa: E402
from ..rundir import RunDir  # noqa: E402

#: pyplot and matplotlib's text layout are not thread-safe, and Snakemake runs the local rules'
#: `run:` blocks in threads of its own process, several at once, when it submits the other jobs
#: to a cluster (measured under the SLURM executor: three figure rules together, whatever
#: local-cores says, and mathtext raised ParseException). Every figure is drawn under this lock.
_PYPLOT = threading.RLock()


def one_at_a_time(draw):
    @functools.wraps(draw)
    def locked(*args, **kwargs):
        with _PYPLOT:
            return draw(*args, **kwargs)

    return locked


#: the PNG text chunk that names the data a figure draws: the sha256 of its CSV
DRAWN_FROM = "granflow data sha256"


def save(fig, path: Path, data: pd.DataFrame, **kwargs) -> None:
    """The figure, and the data it draws as a CSV beside it (the same name, .csv). The figure
    carries the CSV's sha256 (``DRAWN_FROM``), so that a figure and a CSV of two different runs
    are told apart (``drawn_from``)."""
    text = data.to_csv(index=False)
    atomic.savefig(fig, path, metadata={DRAWN_FROM: hashlib.sha256(text.encode()).hexdigest()}, **kwargs)
    atomic.write_text(Path(path).with_suffix(".csv"), text)
    plt.close(fig)


def drawn_from(png: Path) -> str:
    """Whether a figure's CSV is the data it drew: "same run", "another run" (the CSV is not the
    one saved with it), or "unknown" (a figure saved without its data's fingerprint)."""
    from PIL import Image

    with Image.open(png) as image:
        digest = image.text.get(DRAWN_FROM)
    if digest is None:
        return "unknown"
    csv = Path(png).with_suffix(".csv")
    same = csv.is_file() and hashlib.sha256(csv.read_bytes()).hexdigest() == digest
    return "same run" if same else "another run"


def last_frame(run: RunDir | Path) -> dict:
    """The last frame of a run's dump, for a snapshot: positions in the deck's frame, diameters,
    types, v_x and v_y, the mean height of the type-2 wall grains (the slab's bottom wall), and
    the cell's length along its periodic x (None for a geometry that is not periodic)."""
    run = RunDir.of(run)
    u = run.universe()
    ts = u.trajectory[-1]
    xy = u.atoms.positions[:, :2].astype(float) + run.origin
    types = u.atoms.types.astype(int)
    return dict(xy=xy, d=2 * ts.data["radius"].astype(float), type=types, vx=u.atoms.velocities[:, 0].astype(float),
                vy=u.atoms.velocities[:, 1].astype(float), L=getattr(run.params, "L", None),
                bottom=xy[types == build.FIXED_WALL, 1].mean())


@one_at_a_time
def snapshots(frames: list[dict], path: Path) -> None:
    """Figs. 1a/b: instantaneous configurations, disks to scale; the walls grey, the grains
    coloured by V_x/U. Same scale for every panel, so that the dilation shows."""
    height = max(f["xy"][:, 1].max() + f["d"].max() for f in frames)
    width = 3.6
    fig, axes = plt.subplots(1, len(frames), figsize=(width * len(frames) + 1.2, width * height / frames[0]["L"] + 0.9),
                             squeeze=False)
    axes = axes[0]
    for ax, f, letter in zip(axes, frames, "abcdefgh"):
        grain = build.is_grain(f["type"])
        for mask, colors in ((~grain, np.where(f["type"][~grain] == build.FIXED_WALL, "0.55", "0.25")),):
            ax.add_collection(EllipseCollection(f["d"][mask], f["d"][mask], 0, units="xy", offsets=f["xy"][mask],
                                                transOffset=ax.transData, facecolors=colors, edgecolors="none"))
        coll = EllipseCollection(f["d"][grain], f["d"][grain], 0, units="xy", offsets=f["xy"][grain],
                                 transOffset=ax.transData, cmap="viridis", edgecolors="none")
        coll.set_array(f["vx"][grain] / f["vscale"])
        coll.set_clim(0, 1)
        ax.add_collection(coll)
        ax.set_xlim(0, f["L"])
        ax.set_ylim(-f["d"].max(), height)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_title(textwrap.fill(f"({letter}) {f['title']}", 50), fontsize=9)
    fig.colorbar(coll, ax=axes.tolist(), label=frames[0]["vlabel"], shrink=0.6)
    data = pd.concat([pd.DataFrame(dict(panel=k, type=f["type"], x=f["xy"][:, 0], y=f["xy"][:, 1], d=f["d"], vx=f["vx"],
                                        colour=f["vx"] / f["vscale"])) for k, f in enumerate(frames)])
    save(fig, path, data, dpi=130, bbox_inches="tight")

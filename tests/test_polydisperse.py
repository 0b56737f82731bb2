"""Grains of unequal size: the seeded size distributions, the start without overlaps, and a
cell that settles on every engine with its areas, masses and types intact."""
import numpy as np
import pytest
from conftest import MD_ENGINES
from scipy.spatial import cKDTree

from granflow_wf import build, engine, geometries, model, render
from granflow_wf.analysis.profiles import PlanarProfiles
from granflow_wf.rundir import RunDir


def _overlap(x, d, L):
    """The largest overlap of two disks, periodic along x (negative: the closest gap)."""
    tree = cKDTree(np.column_stack([x[:, 0] % L, x[:, 1] - x[:, 1].min()]), boxsize=[L, 1e9])
    i, j = tree.query_pairs(d.max() * 1.5, output_type="ndarray").T
    dx = x[i] - x[j]
    dx[:, 0] -= L * np.round(dx[:, 0] / L)
    return float(((d[i] + d[j]) / 2 - np.hypot(*dx.T)).max())


@pytest.mark.parametrize("dist, weights", [("uniform", [0.2] * 5), ("bidisperse", [0.3, 0.7])])
def test_sizes_are_drawn_from_the_distribution_and_start_apart(dist, weights):
    p = geometries.Couette.parse(dict(N=4000, L=100, polydispersity=0.2, size_distribution=dist, small_fraction=0.3))
    c = p.configuration()
    g = build.is_grain(c.type)
    species = p.species()
    sizes = np.array(p.grain_sizes)
    counts = np.array([np.sum(c.diameter[g] == s) for s in sizes])
    assert counts.sum() == p.N
    # each class's count within 4 binomial standard deviations of its weight
    sd = np.sqrt(p.N * np.array(weights) * (1 - np.array(weights)))
    assert np.all(np.abs(counts - p.N * np.array(weights)) < 4 * sd)
    assert sizes.min() == pytest.approx(0.8) and sizes.max() == pytest.approx(1.2)
    for t in set(c.type[g]):  # one type a size class, its mass from its area
        d = c.diameter[c.type == t]
        assert np.all(d == species[t]["d"]) and species[t]["m"] == pytest.approx(model.grain_mass(d[0]))
    assert _overlap(c.x[g], c.diameter[g], p.L) < 0


def test_monodisperse_grains_are_the_papers_whatever_the_size_settings():
    plain = geometries.Couette.parse(dict(N=150, L=15))
    other = geometries.Couette.parse(dict(N=150, L=15, size_distribution="bidisperse", size_classes=3))
    assert plain.grain_sizes == (model.D,) and set(plain.configuration().type) == {1, 2, 3}
    assert plain.packing_name() == other.packing_name()  # the size settings change nothing at 0
    assert plain.packing_name() != plain.replace(polydispersity=0.1).packing_name()


@pytest.mark.parametrize("engine_name", MD_ENGINES + ["reference"])
def test_a_bidisperse_cell_settles_with_its_areas_on_every_engine(tmp_path, engine_name):
    # nine small grains (0.7 d) in ten: the grains' area is 0.61 of as many unit disks on
    # average, so a packing fraction from unit disks would be 1.6 times too large
    settings = dict(N=60, L=10, d_w=1, wall_gap=0, t_settle=3, t_shear=5, t_dump=0.5, U=1,
                    polydispersity=0.3, size_distribution="bidisperse", small_fraction=0.9)
    p = geometries.Couette.parse({**settings, "engine": "liggghts" if engine_name == "liggghts" else "lammps"})
    out = render.render(p, tmp_path / "run")
    engine.run(out, screen=False, engine=engine_name)
    run = RunDir(out)
    u = run.universe()
    start = p.configuration()
    g = build.is_grain(start.type)
    area = float(np.sum(np.pi * start.diameter[g] ** 2 / 4))
    # the drawn area against its mean, within 4 binomial standard deviations of the small count
    small, large = (np.pi * d**2 / 4 for d in p.grain_sizes)
    mean = p.N * (0.9 * small + 0.1 * large)
    assert abs(area - mean) < 4 * np.sqrt(p.N * 0.9 * 0.1) * (large - small) < p.N * np.pi / 4 - mean
    prof = PlanarProfiles(u, bin_width=0.25).run().results
    assert float(np.sum(prof.nu) * 0.25 * p.L) == pytest.approx(area, rel=1e-6)
    # the last frame: every grain kept its size and type, and the settled grains barely overlap
    u.trajectory[-1]
    grains = u.select_atoms(build.GRAINS)
    assert grains.n_atoms == p.N
    assert sorted(set(grains.types.astype(int))) == [build.GRAIN, build.grain_type(1)]
    r = u.trajectory.ts.data["radius"][grains.ix]
    assert np.allclose(np.sort(2 * r), np.sort(start.diameter[g]))
    assert _overlap(grains.positions[:, :2].astype(float), 2 * r, p.L) < 0.01

"""The builders of initial configurations, and the overlap check that every render applies."""
import math

import numpy as np
import pytest

from granflow_wf import build, geometries, render
from granflow_wf.tokens import RenderError


def _config(xy, d, box=(0.0, 10.0, 0.0, 10.0), periodic_x=True, types=None):
    n = len(xy)
    return build.Configuration(box=box, type=np.ones(n, int) if types is None else np.asarray(types),
                               diameter=np.full(n, d) if np.isscalar(d) else np.asarray(d, float),
                               x=np.asarray(xy, float), v=np.zeros((n, 2)), omega=np.zeros(n), info={},
                               periodic_x=periodic_x)


def test_the_overlap_check_finds_the_pair_across_the_periodic_edge_and_lets_touching_disks_be():
    # two unit disks 0.2 d apart across x = 0 overlap by 0.8 d; two that touch do not count
    c = _config([[0.1, 5.0], [9.9, 5.0], [3.0, 5.0], [4.0, 5.0]], 1.0)
    (i, j, depth), = c.overlaps()
    assert (i, j) == (0, 1) and depth == pytest.approx(0.8)
    assert _config([[0.1, 5.0], [9.9, 5.0]], 1.0, periodic_x=False).overlaps() == []


def test_a_type_that_touches_nothing_is_left_out():
    c = _config([[3.0, 5.0], [3.2, 5.0]], 1.0, types=[1, build.STAGE])
    assert c.overlaps(touching={build.STAGE}) == [] and len(c.overlaps()) == 1


def test_render_refuses_an_overlapping_start_naming_the_pair(tmp_path, monkeypatch):
    p = geometries.Couette.parse({"N": 150, "L": 15})
    good = p.configuration()
    grains = np.nonzero(good.type == build.GRAIN)[0]
    good.x[grains[1]] = good.x[grains[0]] + [0.3, 0.0]
    monkeypatch.setattr(type(p), "configuration", lambda self: good)
    with pytest.raises(RenderError, match=rf"worst, by 0.7 d: atom {grains[0] + 1} \(grain.*atom {grains[1] + 1}"):
        render.render(p, tmp_path)
    assert not (tmp_path / "in.lammps").exists()


@pytest.mark.parametrize("region", [build.Box(0.0, 12.0, 0.0, 30.0), build.Disk(0.0, 0.0, 10.0, y_max=2.0)])
def test_a_lattice_fill_lies_inside_its_region_from_the_bottom_up_without_overlaps(region):
    d = np.full(100, 1.0)
    xy = build.lattice_fill(region, d)
    assert region.holds(xy, 0.5).all()
    assert _config(xy, d, periodic_x=False).overlaps() == []
    # the lowest sites: no site of the region left empty below the highest grain's row
    assert np.all(np.diff(xy[:, 1]) >= -1e-12)


def test_a_random_fill_is_a_different_packing_for_another_seed():
    region, d = build.Box(0.0, 20.0, 0.0, 40.0), np.full(200, 1.0)
    a, b = (build.random_fill(region, d, np.random.default_rng(seed)) for seed in (1, 2))
    for xy in (a, b):
        assert region.holds(xy, 0.5).all() and _config(xy, d, periodic_x=False).overlaps() == []
    # not a permutation of one another: the nearest other centre is far, for most grains
    nearest = np.min(np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert np.median(nearest) > 0.2


def test_a_region_too_small_says_how_many_it_holds():
    # unit disks from (0.5, 0.5) at 1.002 d: two in the first row, one in the second, none above
    with pytest.raises(build.FillError, match="holds 3 lattice sites"):
        build.lattice_fill(build.Box(0.0, 2.2, 0.0, 2.2), np.full(5, 1.0))
    with pytest.raises(build.FillError, match="no room for grain"):
        build.random_fill(build.Box(0.0, 3.0, 0.0, 3.0), np.full(20, 1.0), np.random.default_rng(0), tries=200)


def test_a_ring_holds_as_many_wall_grains_as_fit_evenly_spaced():
    xy = build.ring(1.0, 2.0, 10.0, 2.0)
    r = np.hypot(xy[:, 0] - 1.0, xy[:, 1] - 2.0)
    assert np.allclose(r, 10.0)
    chord = np.hypot(*(xy - np.roll(xy, 1, axis=0)).T)
    assert np.allclose(chord, chord[0]) and chord[0] >= 2.0
    # one more would overlap
    assert 2 * 10.0 * math.sin(math.pi / (len(xy) + 1)) < 2.0

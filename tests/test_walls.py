"""Wall designs as parameters: every design is a rigid row of frozen grains, disordered along x
(wall_jitter) or bumpy along y (wall_offset) by seeded draws; none lets a grain through or
makes wall grains overlap."""
import numpy as np
import pytest

from granflow_wf import build, geometries, model, params, render, rundir

CELL = dict(N=150, L=15, d_w=2)


def _rows(p):
    c = build.cell(p, top=True)
    return c, c.x[c.type == build.FIXED_WALL], c.x[c.type == build.TOP_WALL]


@pytest.mark.parametrize("design", [dict(wall_jitter=0.2), dict(wall_offset=0.3),
                                    dict(wall_jitter=0.15, wall_offset=0.2)])
def test_a_disordered_wall_keeps_its_grains_apart_and_the_grains_above(design):
    p = geometries.Couette.parse({**CELL, **design})
    c, bottom, top = _rows(p)
    for row in (bottom, top):
        dx = np.diff(row[:, 0], append=row[0, 0] + p.L)
        gaps = np.hypot(dx, np.diff(row[:, 1], append=row[0, 1])) - p.d_w
        assert gaps.min() >= -1e-12, "wall grains overlap"
        assert gaps.max() < model.D, "a grain fits through the wall"
        assert np.abs(row[:, 0] - (np.arange(p.n_wall) + 0.5) * p.wall_spacing).max() <= p.wall_jitter + 1e-12
    assert np.abs(bottom[:, 1]).max() <= p.wall_offset
    assert np.abs(top[:, 1] - c.info["y_top0"]).max() <= p.wall_offset
    # the grains start clear of both walls
    grains = c.x[c.type == build.GRAIN]
    assert grains[:, 1].min() - (p.d_w + model.D) / 2 > bottom[:, 1].max()
    assert grains[:, 1].max() + (p.d_w + model.D) / 2 < top[:, 1].min()


def test_the_draws_belong_to_the_seed_and_leave_the_grains_start_alone():
    a, b = (geometries.Couette.parse({**CELL, "wall_jitter": 0.2, "seed": s}) for s in (1, 2))
    plain = geometries.Couette.parse({**CELL, "seed": 1})
    ca, cb, cp = build.cell(a, top=True), build.cell(b, top=True), build.cell(plain, top=True)
    walls = ca.type != build.GRAIN
    assert not np.allclose(ca.x[walls], cb.x[walls])  # each realisation has its own wall
    np.testing.assert_array_equal(ca.v, cp.v)  # the same initial velocities as the plain wall's
    # the bottom and the top walls are drawn apart
    bottom, top = ca.x[ca.type == build.FIXED_WALL, 0], ca.x[ca.type == build.TOP_WALL, 0]
    assert not np.allclose(bottom, top)


@pytest.mark.parametrize("design, message", [
    (dict(wall_jitter=0.3), r"wall_jitter = 0.3 is not allowed here: at most half the gap"),
    (dict(d_w=1, wall_gap=0.6, wall_jitter=0.3), r"could open a gap of 1.27 d"),
    (dict(wall_offset=0.6), r"^wall_offset "),
])
def test_a_wall_that_lets_grains_through_or_overlaps_is_refused(design, message):
    with pytest.raises(params.ParamError, match=message):
        geometries.Couette.parse({**CELL, **design})


def test_a_bumpy_wall_stays_where_the_deck_puts_it(tmp_path):
    # the frozen bottom row keeps its drawn heights through a run; the layout's y_bottom is their mean
    from granflow_wf import engine

    p = geometries.Couette.parse({**CELL, "wall_offset": 0.3, "t_settle": 1, "t_shear": 1, "t_dump": 0.5,
                                  "t_restart": 1, "U": 5})
    d = render.render(p, tmp_path / "run")
    engine.run(d, screen=False)
    run = rundir.RunDir(d)
    u = run.universe()
    bottom = u.select_atoms("type 2")
    start = build.cell(p, top=True).x[build.cell(p, top=True).type == build.FIXED_WALL]
    for _ in u.trajectory[[0, -1]]:
        # the dump in float32
        np.testing.assert_allclose(bottom.positions[:, 1] + run.origin[1], start[:, 1], atol=1e-6)
    assert run.layout["y_bottom"] == pytest.approx(start[:, 1].mean())


@pytest.mark.parametrize("top", [dict(top_d_w=1), dict(top_layers=2), dict(top_d_w=1, top_wall_gap=0.5, top_layers=2)])
def test_a_top_wall_of_its_own_design_carries_the_load_as_one_body(top):
    p = geometries.Couette.parse({**CELL, **top})
    c = build.cell(p, top=True)
    d_top, n, spacing, layers = p.row(1)
    wall, d = c.x[c.type == build.TOP_WALL], c.diameter[c.type == build.TOP_WALL]
    assert len(wall) == p.n_top == n * layers
    # the bottom wall is the bottom wall's design whatever the top's
    assert (c.diameter[c.type == build.FIXED_WALL] == p.d_w).all() and (c.type == build.FIXED_WALL).sum() == p.n_wall
    row = wall[:n]  # the row first, then the glued layer
    assert (d[:n] == d_top).all() and (d[n:] == model.D).all()
    np.testing.assert_allclose(np.diff(row[:, 0]), spacing)
    if layers == 2:
        # every glued grain touches both grains of its pocket (periodic in x), below the row
        right = np.roll(row, -1, axis=0)
        right[-1, 0] += p.L
        for g, a, b in zip(wall[n:], row, right):
            for w in (a, b):
                dx = (g[0] - w[0] + p.L / 2) % p.L - p.L / 2
                assert np.hypot(dx, g[1] - w[1]) == pytest.approx((d_top + model.D) / 2)
            assert g[1] < row[0, 1]
    # equal masses, so that aveforce moves the wall as one body, and the load adds up to P_ext L
    derived = p.derived()
    assert p.m_wall_grain * p.n_top == pytest.approx(p.M_w)
    assert derived["load_per_wall_grain"] * p.n_top == pytest.approx(p.P_ext * p.L)
    assert p.species()[build.TOP_WALL]["d"] == d_top
    grains = c.x[c.type == build.GRAIN]
    gaps = np.hypot(*(wall[:, None, :] - grains[None, :, :]).transpose(2, 0, 1)) - (d[:, None] + model.D) / 2
    assert gaps.min() > 0.09  # the grains start clear of the wall


@pytest.mark.parametrize("top, message", [
    (dict(top_d_w=1, top_wall_gap=1.2), r"top_d_w, top_wall_gap = 1, 1.2: evenly spaced wall grains would leave gaps"),
    (dict(top_wall_gap=-0.5), r"^top_wall_gap = -0.5 is not allowed"),
    (dict(top_layers=3), r"^top_layers = 3 "),
    (dict(top_d_w=1.5), r"^top_d_w = 1.5 "),
])
def test_a_top_wall_that_lets_grains_through_is_refused(top, message):
    with pytest.raises(params.ParamError, match=message):
        geometries.Couette.parse({**CELL, **top})


def test_a_chute_counts_with_the_cells_whose_top_wall_is_its_base_and_a_pre_shear_is_a_design(tmp_path):
    from granflow_wf.studies import walls

    def cell(name, **settings):
        d = render.render(geometries.Couette.parse({**CELL, "U": 5, **settings}), tmp_path / name)
        (d / "summary.json").write_text('{"V_static": {"value": 0.001}, "top_slip": {"value": 0.5}}')
        return d

    chute = render.render(geometries.Chute.parse({"N": 150, "L": 15, "d_w": 2, "theta": 15}), tmp_path / "chute")
    (chute / "chute.json").write_text('{"theta": 15, "Vx_base_final": 0.0, "shear_final": 0.0}')
    runs, _, designs = walls.tables([cell("plain"), cell("pre", U_pre=10, t_pre=1), cell("top", top_d_w=1), chute])
    assert len(designs) == 3
    plain = designs[designs.design == "d_w = 2, gap 0.5"].iloc[0]
    assert (plain.holds, plain.grips, plain.locks) == ("1/1", "1/1", "1/1")
    assert set(designs.design) == {"d_w = 2, gap 0.5", "d_w = 2, gap 0.5; pre-sheared at U = 10 for 1",
                                   "d_w = 2, gap 0.5; top d_w = 1, gap 0"}

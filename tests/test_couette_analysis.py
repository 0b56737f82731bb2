"""The boundary numbers of Fig. 4: the algorithm on a profile with a known answer, and
``granflow analyze`` end to end on a cell with a static crystal under a flowing layer."""
import json
import math

import numpy as np
import pytest

from granflow_wf import cli, engine, geometries, render
from granflow_wf.geometries.couette import analysis as couette


def layered(y, rows, v_of_row, width=0.08):
    """A time-averaged layered packing: each row of grain centres a narrow peak of rho (y_c, a
    bin's mean centre height, is its row's), every bin of a row moving at the row's V_x (a layer
    slides as a whole)."""
    rho = sum(np.exp(-0.5 * ((y - r) / width) ** 2) for r in rows)
    nearest = np.asarray(rows)[np.argmin(np.abs(y[:, None] - np.asarray(rows)[None, :]), axis=1)]
    return rho, nearest, v_of_row(nearest)


def test_boundary_recovers_a_known_jump_in_shear_rate_from_the_layers():
    y = np.arange(0.125, 20, 0.25)
    rows = 0.5 + 0.9 * np.arange(20)
    y_b, gamma_c = 7.3, 1.7
    rho, y_c, v_x = layered(y, rows, lambda r: np.where(r > y_b, gamma_c * (r - y_b), 0.0))
    v_x += 0.01 * np.sin(7 * y) * (y < y_b)  # static noise well below the threshold
    nu = np.where(y < 18, 0.85, 0.0)
    found_y, found_g = couette.boundary(y, v_x, nu, rho, y_c)
    assert found_y == pytest.approx(y_b, abs=0.05)
    assert found_g == pytest.approx(gamma_c, rel=1e-3)
    # a straight line through the bins sees the layers' staircase instead (the old estimator)
    first = (y > y_b) & (y <= y_b + 1.5) & (nu > 0)
    assert abs(np.polyfit(y[first], v_x[first], 1)[0] - gamma_c) > 0.1 * gamma_c


def test_no_boundary_when_everything_flows():
    y = np.arange(0.125, 10, 0.25)
    rho, y_c, v_x = layered(y, 0.5 + 0.9 * np.arange(11), lambda r: 0.5 + r)
    assert all(math.isnan(v) for v in couette.boundary(y, v_x, np.full_like(y, 0.8), rho, y_c))


def test_no_boundary_when_only_the_top_layer_slides():
    # the top wall drags its neighbouring layer over a static packing (small U): one flowing
    # layer, so no shear-rate profile and no phase boundary (a line through it once gave y_b < 0)
    y = np.arange(0.125, 25, 0.25)
    nu = np.where(y < 22.75, 0.85, 0.0)
    rho, y_c, v_x = layered(y, 0.5 + 0.87 * np.arange(26), lambda r: np.where(r < 22, 0.002 * np.sin(5 * r), 0.14))
    rho[nu == 0] = 0
    v_x[nu == 0] = np.nan
    assert all(math.isnan(v) for v in couette.boundary(y, v_x, nu, rho, y_c))


@pytest.fixture(scope="module")
def analyzed(tmp_path_factory):
    # 30 layers of crystal: enough load on the bottom wall that it holds (N = 300 slid there)
    p = geometries.Couette.parse(dict(N=450, L=15, U=10, t_settle=5, t_shear=25, t_dump=0.1))
    out = render.render(p, tmp_path_factory.mktemp("analyze"))
    engine.run(out, screen=False)
    assert cli.main(["analyze", str(out)]) == 0
    return p, out, json.loads((out / "summary.json").read_text())


def test_analyze_finds_a_static_crystal_under_a_flowing_layer(analyzed):
    p, out, s = analyzed
    assert s["t_steady"] > p.t_settle
    assert 0 < s["y_b"]["value"] < s["h"]["value"]
    assert s["gamma_c"]["value"] > 0 and s["gamma_c"]["error"] > 0
    assert s["flowing_layers"]["value"] >= 2
    assert s["dilatancy"]["value"] > 0  # shear dilates the cell
    assert abs(s["V_static"]["value"]) < couette.FLOW_THRESHOLD  # the crystal holds on the wall


def test_stress_at_the_boundary_is_the_wall_traction(analyzed):
    p, out, s = analyzed
    a, b = s["P_xy_b"], s["Pxy_top"]
    assert abs(a["value"] - b["value"]) < 3 * math.hypot(a["error"], b["error"])


def test_analyze_refuses_an_unfinished_run(tmp_path):
    out = render.render(geometries.Couette.parse(dict(N=60, L=10)), tmp_path)
    assert cli.main(["analyze", str(out)]) == 2


def _stationary(blocks, rng):
    """stationarity() on a steady momentum and h (white noise) and the given blocks."""
    import pandas as pd

    t = np.linspace(20, 120, 1000)
    series = pd.DataFrame(dict(t=t, h=20 + 0.01 * rng.standard_normal(len(t))))
    return couette.stationarity(series, t, 2700 + rng.standard_normal(len(t)), blocks)


def test_a_reported_number_that_drifts_between_the_halves_makes_a_run_not_steady():
    rng = np.random.default_rng(7)
    # gamma_c steps from 1.56 to 1.38 half way, with block errors of 0.02: the momentum, h and
    # y_b stay level, so only the halves of gamma_c can see it
    blocks = [dict(gamma_c=g + 0.02 * rng.standard_normal(), y_b=15 + 0.05 * rng.standard_normal())
              for g in [1.56] * 5 + [1.38] * 5]
    out = _stationary(blocks, rng)
    assert out["momentum_x"]["steady"] and out["h"]["steady"] and out["y_b"]["steady"]
    assert not out["gamma_c"]["steady"] and not out["steady"]
    assert out["gamma_c"]["first"] == pytest.approx(1.56, abs=0.03) and out["gamma_c"]["difference"] < 0


def test_halves_that_only_scatter_raise_few_alarms():
    # with nothing drifting, the family of checks fails about STEADY_ALPHA of the time
    rng = np.random.default_rng(11)
    alarms = sum(not _stationary([{k: rng.standard_normal() for k in couette.HALVES} for _ in range(10)],
                                 rng)["steady"] for _ in range(400))
    assert alarms <= 12  # 1% of 400 is 4; P(binomial(400, 0.01) > 12) < 1e-3

"""The vertical channel, the geometry that docs/extending.md adds: its flow closes momentum
balance on the walls (that it lives in its own folder: tests/test_layout.py)."""
import math

import pytest
from conftest import MD_ENGINES, run_on_engine

from granflow_wf import cli, geometries
from granflow_wf.analysis import stats
from granflow_wf.analysis.profiles import inside_packing
from granflow_wf.params import ParamError
from granflow_wf.rundir import RunDir

# the smoke profile's channel: steady after about 15 (d/g)^1/2, 25 more to average
CELL = dict(N=60, L=10, d_w=2, H=12, t_run=40, t_dump=0.2, t_restart=5)


@pytest.fixture(scope="module", params=MD_ENGINES)
def flow(request, tmp_path_factory):
    p, out = run_on_engine(request, tmp_path_factory, geometries.Channel, CELL, "channel")
    assert cli.main(["analyze", str(out)]) == 0
    return p, RunDir(out)


def test_the_walls_carry_the_weight_of_the_steady_flow(flow):
    # nothing accelerates in a steady flow, so the two walls' shear stresses add up to the
    # grains' weight per length along x, N m g / L, within the block error of their mean
    p, run = flow
    s = run.json("channel.json")
    assert s["Vx_mean"] > 1.0  # it flows
    assert abs(s["walls_Pxy"] - s["weight"]) <= stats.critical_z(1) * s["walls_Pxy_err"], s


def test_the_flow_is_fastest_in_the_middle(flow):
    # Poiseuille: the walls hold the grains back, so V_x peaks between them
    import pandas as pd

    p, run = flow
    t = pd.read_csv(run / "channel_profiles.csv")
    t = t[inside_packing(t.nu)].reset_index(drop=True)
    peak = t.V_x.idxmax()
    assert abs(t.y[peak] - p.H / 2) < p.H / 4  # in the middle half
    for edge in (0, len(t) - 1):  # and faster than at either edge of the packing, beyond errors
        assert t.V_x[peak] - t.V_x[edge] > stats.critical_z(2) * math.hypot(t.V_x_err[peak], t.V_x_err[edge])


def test_a_height_far_beyond_any_cell_is_refused_naming_it():
    # render accepted it and the run failed in LAMMPS ("Bad grid of processors"), H unnamed
    with pytest.raises(ParamError, match="H = 1e\\+308 is not allowed: it is far beyond any cell"):
        geometries.Channel.parse(dict(H=1e308))

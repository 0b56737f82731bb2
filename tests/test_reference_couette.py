"""Cross-check (c): a small Couette cell on both engines. The dynamics is chaotic, so the
engines are compared statistically: steady-state wall stresses, wall spacing and the V_x
profile must agree within the bound that any row exceeds by chance with 1% probability
(stats.critical_z: Student's t with Welch's degrees of freedom, Bonferroni). The errors come from six independent
seeds an engine: the blocks of a single run of this small cell underestimate them (slow modes
of the flowing layer; one seed gave 3.4 sigma at one bin while six seeds agree to 1.1 sigma).

Slow (three minutes, most of them the reference DEM's six runs): `make test-slow` runs it. The
study checks the same pair in its own validation (`snakemake validation`: LAMMPS, LIGGGHTS and
the reference DEM at the paper profile's state point, in results/paper/validation/)."""
import pytest

from granflow_wf.geometries.couette import Couette
from granflow_wf.studies import validation

SMALL = dict(N=60, L=10, M_w=10, U=5, P_ext=24, t_settle=5, t_shear=15, t_dump=0.2)
SEEDS = [1, 2, 3, 4, 5, 6]
T_STEADY = 3.0  # shear time discarded before averaging

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    p = Couette.parse(SMALL)
    dirs = validation.run_ensemble(p, SEEDS, tmp_path_factory.mktemp("small_couette"))
    table, _ = validation.compare_couette(dirs, T_STEADY)
    print("\n" + validation.markdown(table, "Small Couette cell, LAMMPS against the reference"))
    return table


def test_wall_stresses_and_height_agree(comparison):
    walls = comparison[comparison.quantity.isin(validation.WALL_QUANTITIES)]
    assert len(walls) == 4
    assert walls.agree.all(), walls.to_string()


def test_velocity_profile_agrees(comparison):
    prof = comparison[comparison.quantity.str.startswith("V_x")]
    assert len(prof) >= 4
    assert prof.agree.all(), prof.to_string()


def test_liggghts_agrees_with_lammps_in_the_same_small_cell(tmp_path):
    # the LIGGGHTS dialect of the same cell, the same six seeds: a different engine and different
    # initial trajectories (LIGGGHTS's torque arm is r - delta/2), the same statistics
    p = Couette.parse(SMALL)
    dirs = validation.run_ensemble(p, SEEDS, tmp_path, engines=("lammps", "liggghts"))
    table, _ = validation.compare_couette(dirs, T_STEADY)
    print("\n" + validation.markdown(table, "Small Couette cell, LAMMPS against LIGGGHTS", ("lammps", "liggghts")))
    assert table.agree.all(), table.to_string()

"""The polydispersity study's measures on profiles whose answer is known, its verdicts, and its
runs: δ = 0 is the study's own runs, not a second copy of them."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from granflow_wf import study
from granflow_wf.analysis import verdicts
from granflow_wf.studies import polydisperse, summary

CONFIG = Path(__file__).resolve().parent.parent / "config" / "config.yaml"


#: the bins of the profiles: 0-30 d every 0.05 d
_Y = np.arange(0.0, 30.0, 0.05)


def _profiles(v_x, nu, p_xx, y=_Y, U=30.0):
    """A profiles.csv and a profiles_paper.csv of a packing filling 0-30 d (P_yy = 30)."""
    profile = pd.DataFrame(dict(y=y, nu=nu(y), V_x=v_x(y)))
    smoothed = pd.DataFrame(dict(y=y, nu=nu(y), P_xx=p_xx(y), P_yy=np.full_like(y, 30.0),
                                 P_xx_err=np.full_like(y, 0.3), P_yy_err=np.full_like(y, 0.3)))
    return profile, smoothed, U


def test_an_exponential_creep_gives_its_decay_length_and_a_step_a_narrow_edge():
    lam, U = 4.0, 30.0
    creep = _profiles(lambda y: U * np.exp((y - 30) / lam), lambda y: 0.85 - 0.01 * y, lambda y: 30 + 0 * y)
    assert polydisperse.shear_zone(*creep)["decay_length"] == pytest.approx(lam, rel=0.02)
    # a static crystal below y = 15, a linear flow above it, nu stepping down at the boundary
    step = _profiles(lambda y: np.where(y > 15, (y - 15) * U / 15, 0.0), lambda y: np.where(y > 15, 0.7, 0.9),
                     lambda y: 30 + 0 * y)
    sharp = polydisperse.shear_zone(*step)
    # V_x climbs the decade 0.01 U-0.1 U within 1.35 d above the boundary: 0.59 d a factor e
    assert sharp["decay_length"] == pytest.approx(1.35 / math.log(10), rel=0.05)
    # the smoothed nu falls 0.2 between two bins: a width of two bins (a central difference), against
    # the creep's 19 d
    assert sharp["nu_width"] < 0.15 < 15 < polydisperse.shear_zone(*creep)["nu_width"]


def test_a_pxx_peak_stands_out_and_a_flat_noisy_profile_has_none():
    rng = np.random.default_rng(1)
    flat = _profiles(lambda y: y, lambda y: 0.85 + 0 * y, lambda y: 30 + rng.normal(0, 0.3, len(y)))
    none = polydisperse.pxx_enhancement(flat[1])
    # the largest of about 500 unit-error bins: a few errors up, well under the bound's use here
    assert 0 < none["pxx_enhancement"] < 0.05 and none["pxx_peak_z"] < 5
    peak = _profiles(lambda y: y, lambda y: 0.85 + 0 * y, lambda y: 30 + 60 * np.exp(-0.5 * ((y - 14) / 1.0) ** 2))
    out = polydisperse.pxx_enhancement(peak[1])
    assert out["pxx_enhancement"] == pytest.approx(2.0, rel=0.01)
    assert out["pxx_peak_y"] == pytest.approx(14, abs=0.05) and out["pxx_peak_z"] > 30


def _table(z_mono, z_wide, gap_mono=14.6, gap_wide=3.0, locks=True):
    row = dict(U=33.5, realisations=3, top_slip=5.0, steady="3/3", pxx_enhancement_err=0.05,
               theta_m_err=0.3, theta_r_err=1.0, theta_gap_err=1.0, theta_r_base_locks=locks, theta_m=30.0,
               theta_r=15.0)
    return pd.DataFrame([dict(row, delta=0.0, pxx_enhancement=2.1, pxx_peak_z_min=z_mono[0], pxx_peak_z_max=z_mono[1],
                              theta_gap=gap_mono),
                         dict(row, delta=0.2, pxx_enhancement=0.1, pxx_peak_z_min=z_wide[0], pxx_peak_z_max=z_wide[1],
                              theta_gap=gap_wide)])


def test_the_beyond_the_paper_rows_follow_the_measurements():
    pxx, gap = summary._polydisperse(_table((40, 60), (1.0, 2.0)))
    assert pxx.verdict == verdicts.AGREES and gap.verdict == verdicts.AGREES
    # one realisation at the widest spread with a peak: the enhancement has not disappeared
    assert summary._polydisperse(_table((40, 60), (1.0, 3.5)))[0].verdict == verdicts.DISAGREES
    # the gap grows, or its shrinking is within the errors
    assert summary._polydisperse(_table((40, 60), (1, 2), gap_wide=20.0))[1].verdict == verdicts.DISAGREES
    assert summary._polydisperse(_table((40, 60), (1, 2), gap_wide=14.0))[1].verdict == verdicts.TENSION
    # a base that slides under the slowest flow measures the wall, not theta_r
    assert summary._polydisperse(_table((40, 60), (1, 2), locks=False))[1].verdict == verdicts.NOT_COMPARABLE


def test_the_monodisperse_end_of_the_study_is_the_papers_own_runs():
    config = yaml.safe_load(CONFIG.read_text())
    for profile in ("paper", "smoke"):
        config["profile"] = profile
        own, side = study.runs(config), study.side_study(config, "polydisperse")
        mono = {k for k, p in side.items() if p.polydispersity == 0}
        assert mono and mono <= set(own)
        assert all(k not in own and k.split("/")[1].startswith("polydisperse_") for k, p in side.items()
                   if p.polydispersity > 0)

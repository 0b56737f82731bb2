"""The contact model's numbers against the paper's."""
import math

import pytest

from granflow_wf import model

# the paper's rounding of e is to two digits; 0.5% is what the issue asks of the model
PAPER_TOLERANCE = 0.005


@pytest.mark.parametrize("e, gamma_n", sorted(model.PAPER_GAMMA_N.items()))
def test_paper_gamma_gives_paper_e(e, gamma_n):
    assert model.e_n(gamma_n) == pytest.approx(e, rel=PAPER_TOLERANCE)


@pytest.mark.parametrize("e", [0.5, 0.82, 0.92, 0.99])
def test_gamma_inverts_e_exactly(e):
    assert model.e_n(model.gamma_n(e)) == pytest.approx(e, rel=1e-12)


def test_gamma_for_092_is_papers():
    assert model.gamma_n(0.92) == pytest.approx(model.PAPER_GAMMA_N[0.92], rel=PAPER_TOLERANCE)


def test_gamma_for_082_is_papers_within_its_rounding_of_e():
    # the paper's 80.5 gives e = 0.8185, which it quotes as 0.82; inverting 0.82 exactly gives
    # 79.74. The two differ by as much as e's last quoted digit allows, and no more.
    g = model.gamma_n(0.82)
    lo, hi = model.gamma_n(0.825), model.gamma_n(0.815)
    assert lo < g < hi and lo < model.PAPER_GAMMA_N[0.82] < hi


def test_time_step_resolves_collision_as_paper():
    tc = model.t_col(model.PAPER_GAMMA_N[0.92])
    assert tc == pytest.approx(4.97e-3, rel=PAPER_TOLERANCE)
    assert tc / model.DT_PAPER == pytest.approx(44, abs=0.5)


def test_shear_restitution_equals_normal():
    c = model.contact(0.82)
    assert c["gamma_s"] == c["gamma_n"] / 2
    assert c["e_s"] == pytest.approx(c["e_n"], rel=1e-12)


def test_wall_contact_has_twice_the_reduced_mass():
    g = model.gamma_n(0.92)
    duration, e_wall = model.normal_collision(g, mu_r=1.0)
    assert duration == pytest.approx(math.pi / math.sqrt(model.K_N - g * g / 16), rel=1e-12)
    assert e_wall == pytest.approx(math.exp(-g / 4 * duration), rel=1e-12)
    assert e_wall > 0.92


def test_overdamped_contact_is_refused():
    with pytest.raises(ValueError, match="overdamps"):
        model.t_col(1e4)

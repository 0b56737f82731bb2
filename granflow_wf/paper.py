"""The numbers that Thompson & Grest (1991) report, to compare ours with.
Not inputs of the model: granflow_wf.model holds those.

Uncertainties are the paper's where it states one. Where it writes "about" (≈), or gives a
number with no uncertainty, the error is half a unit of the last digit it quotes
(``half_last_digit``): the least the number can mean, one rule for every such number rather than
a percentage chosen per number. How much a verdict rests on that rule is shown beside it: the
summary gives each such row's verdict with a reading error of READING_SENSITIVITY of the value
too. The paper's qualitative claims become interval tests whose regions are declared here too
(granflow_wf/analysis/verdicts.py).
"""


def half_last_digit(written: str) -> float:
    """Half a unit of the last digit of a number as the paper writes it: "1.7" -> 0.05, "15" -> 0.5."""
    decimals = len(written.partition(".")[2])
    return 0.5 * 10.0 ** -decimals


#: the relative reading error beside the rule's, to show how much a verdict depends on it
READING_SENSITIVITY = 0.10

#: static yield angle from the chute, degrees (32.0 +- 0.5, independent of e)
THETA_M = 32.0
THETA_M_ERR = 0.5
#: angle of repose from chute flow (motion ceases), degrees, for each e
THETA_R_CHUTE = {0.92: (14.0, 1.0), 0.82: (15.0, 1.0)}
#: angle of repose from the stress at the Couette phase boundary, degrees ("about 15"), at this e
THETA_R_STRESS = 15.0
THETA_R_STRESS_E = 0.92
THETA_R_STRESS_ERR = half_last_digit("15")
#: critical shear rate at the phase boundary of the Fig. 4 system, (g/d)^1/2 ("about 1.7")
GAMMA_C = 1.7
GAMMA_C_ERR = half_last_digit("1.7")
#: layers that flow over the compact static assembly in steady Couette flow
FLOWING_LAYERS = (6, 12)
#: the restitution the paper quotes for each of its gamma_n, (g/d)^1/2 (two digits)
RESTITUTION = {33.5: 0.92, 80.5: 0.82}
RESTITUTION_ERR = half_last_digit("0.92")
#: "the curves are flat at large U, in sharp contrast with the gamma_dot^2 dependence": over the
#: upper half of a curve P_xy ∝ U^alpha with |alpha| below this, closer to flat (0) than to
#: linear (1), and far from Bagnold's 2
FLAT_EXPONENT = 0.5
#: "a drastic reduction in friction" at small U: P_xy at the smallest U below this fraction of
#: the plateau, at least a halving
DRASTIC_DROP = 0.5
#: the bounds above are ours, not the paper's: each claim that rests on one is judged over this
#: range of it as well (any value in it reads the paper's words as fairly), and reported stable
#: or threshold-dependent
FLAT_EXPONENT_RANGE = (0.4, 0.5, 0.6)
DRASTIC_DROP_RANGE = (0.4, 0.5, 0.6)
#: Fig. 1(c): "steady-state flow" in the chute at this angle (degrees) and e
FIG1C_THETA = 15.0
FIG1C_E = 0.92
#: the local normal stresses of the flow curves of Fig. 5, mg/d, and their restitution
FIG5_P_YY = (31.0, 26.0, 16.0)
FIG5_E = 0.92

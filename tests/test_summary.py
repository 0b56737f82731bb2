"""The summary against the paper: verdicts that can fail, and every row the paper gives."""
import math

from granflow_wf import paper
from granflow_wf.analysis import summary


def test_a_number_agrees_within_the_larger_uncertainty_and_not_beyond():
    assert summary.compare("g", 1.68, 0.01, paper.GAMMA_C, paper.GAMMA_C_ERR).verdict == summary.AGREES
    assert summary.compare("g", 1.60, 0.12, paper.GAMMA_C, paper.GAMMA_C_ERR).verdict == summary.AGREES
    row = summary.compare("g", 1.39, 0.09, paper.GAMMA_C, paper.GAMMA_C_ERR)
    assert row.verdict == summary.DISAGREES and "3.0 σ" in row.test
    assert summary.compare("g", math.nan, 0.1, 1.7, 0.05).verdict == summary.MISSING


def test_the_markdown_counts_verdicts_and_keeps_its_table_whole():
    rows = [summary.compare("a", 1.0, 0.1, 1.0, 0.1), summary.compare("b |x|", 3.0, 0.1, 1.0, 0.1),
            summary.statement("c", "yes", "—", None, "t")]
    text = summary.markdown(rows, "t")
    assert "1 of 3 agree, 1 disagree, 1 have no result." in text
    # a | inside a cell is escaped, so every row has the header's five columns
    table = [line for line in text.splitlines() if line.startswith("| ")]
    assert all(line.replace("\\|", "").count("|") == 6 for line in table)


def test_the_pxx_row_reads_the_papers_smoothed_profile_near_the_boundary():
    import numpy as np
    import pandas as pd

    y = np.arange(0.125, 30, 0.25)
    nu = np.where(y < 25, 0.85, 0.0)
    fig4 = {"y_b": {"value": 16.0, "error": 0.1}}
    flat = pd.DataFrame(dict(y=y, nu=nu, P_xx=np.full_like(y, 50.0), P_xx_err=np.full_like(y, 3.0)))
    assert summary._pxx_enhancement(fig4, flat).verdict == summary.DISAGREES
    peaked = flat.assign(P_xx=50.0 + 70.0 * np.exp(-((y - 15.0) ** 2) / 0.5))
    row = summary._pxx_enhancement(fig4, peaked)
    assert row.verdict == summary.AGREES and "crystal's middle 50" in row.ours
    assert summary._pxx_enhancement({"y_b": {"value": None, "error": None}}, peaked).verdict == summary.MISSING

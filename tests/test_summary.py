"""The summary against the paper: verdicts that can fail, and every row the paper gives."""
import json
import math

import pandas as pd
import pytest

from granflow_wf import geometries, render
from granflow_wf.analysis import verdicts
from granflow_wf.geometries.chute import compare as chute_compare
from granflow_wf.geometries.couette import compare as couette_compare
from granflow_wf.studies import summary


def test_a_synthetic_offset_of_one_sigma_agrees_and_of_three_does_not():
    # ours and the paper's errors combine in quadrature: sigma_c = hypot(0.3, 0.4) = 0.5
    ref, ref_err, err = 10.0, 0.4, 0.3
    for offset, allowed in ((0.5, {verdicts.AGREES}), (1.5, {verdicts.TENSION, verdicts.DISAGREES}),
                            (1.6, {verdicts.DISAGREES}), (1.2, {verdicts.TENSION})):
        row = verdicts.compare("x", ref + offset, err, ref, ref_err)
        assert row.verdict in allowed, (offset, row)
        assert math.isclose(row.z, offset / 0.5)
    assert verdicts.compare("x", math.nan, 0.1, 1.7, 0.05).verdict == verdicts.MISSING


def test_a_failed_precondition_makes_a_row_not_comparable_but_keeps_its_number():
    row = verdicts.compare("x", 10.0, 0.1, 10.0, 0.1,
                           preconditions=[("bottom wall holds", True), ("top wall grips", False)])
    assert row.verdict == verdicts.NOT_COMPARABLE and row.z == 0.0
    assert "bottom wall holds ✓" in row.preconditions and "top wall grips ✗" in row.preconditions


def test_a_claim_is_an_interval_test():
    # inside the region with its 90% interval: agrees; entirely outside: disagrees; across: tension
    assert verdicts.interval("f", "flat", 0.1, 0.1, -0.5, 0.5).verdict == verdicts.AGREES
    assert verdicts.interval("f", "flat", 0.45, 0.1, -0.5, 0.5).verdict == verdicts.TENSION
    assert verdicts.interval("f", "flat", 2.0, 0.1, -0.5, 0.5).verdict == verdicts.DISAGREES
    # few realisations widen the interval (Student's t)
    assert verdicts.interval("f", "flat", 0.3, 0.1, -0.5, 0.5).verdict == verdicts.AGREES
    assert verdicts.interval("f", "flat", 0.3, 0.1, -0.5, 0.5, dof=2).verdict == verdicts.TENSION


def test_the_markdown_counts_verdicts_by_kind_and_keeps_its_table_whole(tmp_path):
    from dataclasses import asdict

    import pandas as pd

    rows = [verdicts.compare("a", 1.0, 0.1, 1.0, 0.1), verdicts.compare("b |x|", 3.0, 0.1, 1.0, 0.1),
            verdicts.statement("c", "yes", "—", None, "t"),
            verdicts.compare("d", 1.0, 0.1, 1.0, 0.1, kind=verdicts.MODEL),
            verdicts.interval("e", "grows", 1.0, 0.1, 0.0, math.inf, preconditions=[("steady", False)])]
    table = pd.DataFrame([asdict(r) for r in rows])
    assert list(table.columns[:11]) == ["what", "paper", "paper_error", "ours", "ours_error", "error_kind",
                                        "realisations", "z", "verdict", "test", "preconditions"]
    text = verdicts.markdown(table, "t")
    # a check of the model is not counted with the paper's numbers, nor a claim with them
    assert "- the paper's number: 2 rows, 1 agrees, 1 disagrees\n" in text
    assert "- the paper's claim: 2 rows, 1 not comparable, 1 no result\n" in text
    assert "- model check: 1 row, 1 agrees\n" in text
    # what the not comparable row would be: its own column, and counted
    assert "- the 1 not comparable row, without its preconditions: 1 agrees\n" in text
    assert "| **not comparable** | agrees |" in text
    # a | inside a cell is escaped, so every row has the header's twelve columns
    lines = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(lines) == 6 and all(line.replace("\\|", "").count("|") == 13 for line in lines)


def test_a_reading_error_is_half_the_last_digit_and_its_sensitivity_is_shown():
    from granflow_wf import paper

    assert paper.half_last_digit("1.7") == 0.05 and paper.half_last_digit("15") == 0.5
    assert math.isclose(paper.half_last_digit("0.92"), 0.005)
    assert paper.GAMMA_C_ERR == 0.05 and paper.THETA_R_STRESS_ERR == 0.5
    # 1.38 +- 0.09 against 1.7: z = 3.1 with half the last digit, 1.7 with 10% of the value
    row = verdicts.compare("g", 1.38, 0.09, paper.GAMMA_C, paper.GAMMA_C_ERR,
                           sensitivity_err=paper.READING_SENSITIVITY * paper.GAMMA_C)
    assert row.verdict == verdicts.DISAGREES and row.sensitivity.startswith(verdicts.AGREES)
    assert verdicts.compare("g", 1.38, 0.09, 1.7, 0.05).sensitivity == ""


def test_a_curves_preconditions_name_the_one_that_fails_and_where():
    points = pd.DataFrame(dict(U=[7.5, 10.0, 15.0], V_static_max_abs=[0.0, 0.0, 0.0], top_slip_max=[0.1, 0.1, 0.1],
                               steady=[True, True, False]))
    held = couette_compare.walls_over(points)
    assert [ok for _, ok in held] == [True, True, False]
    assert held[2][0] == "steady at U = 7.5–15 (not at U = 15)"
    assert verdicts.interval("f", "flat", 0.1, 0.1, -0.5, 0.5, preconditions=held).unconditioned == verdicts.AGREES


def test_the_pxx_row_reads_the_papers_smoothed_profile_near_the_boundary():
    import numpy as np
    import pandas as pd

    y = np.arange(0.125, 30, 0.25)
    nu = np.where(y < 25, 0.85, 0.0)
    fig4 = {"y_b": {"value": 16.0, "error": 0.1}}
    flat = pd.DataFrame(dict(y=y, nu=nu, P_xx=np.full_like(y, 50.0), P_xx_err=np.full_like(y, 3.0)))
    assert couette_compare.pxx_enhancement(fig4, flat).verdict != verdicts.AGREES
    peaked = flat.assign(P_xx=50.0 + 70.0 * np.exp(-((y - 15.0) ** 2) / 0.5))
    row = couette_compare.pxx_enhancement(fig4, peaked)
    assert row.verdict == verdicts.AGREES and "median 50" in row.note
    assert couette_compare.pxx_enhancement({"y_b": {"value": None, "error": None}}, peaked).verdict == verdicts.MISSING


def _bracket_row(base_locks, base_ratio):
    import pandas as pd

    from granflow_wf.geometries.chute import analysis as chute
    from granflow_wf.studies import angles

    row = dict(quantity="theta_r", e=0.82, protocol="fixed", criterion=chute.MOTION_CEASES, d_w=2.0, wall_gap=0.5,
               route="chute, fixed angles", value=14.5, error=0.5, n=6, lowest_tried=math.nan, base_ratio=base_ratio,
               base_locks=base_locks, detail="", paper=15.0, paper_error=1.0)
    return pd.DataFrame([row], columns=angles.ANGLE_COLUMNS)


class _Wall:
    """The Fig. 1c run's wall, all that the chute rows read of it."""
    params = type("P", (), {"d_w": 2.0, "e": 0.92, "U": 33.5, "P_ext": 24.0, "N": 750, "L": 30.0, "t_shear": 100.0})()
    derived = {"wall_gap": 0.5}


def test_a_chute_angle_whose_base_slides_is_not_comparable():
    # the same bracket, 0.5 sigma from the paper: comparable only when the slowest flow shears
    # down to the wall instead of sliding on it as a plug

    for locks, ratio, verdict in ((True, 0.08, verdicts.AGREES), (False, 0.55, verdicts.NOT_COMPARABLE)):
        rows = chute_compare.rows(_bracket_row(locks, ratio), _Wall)
        assert [r.verdict for r in rows] == [verdict]
        assert f"V_base/V_surface = {ratio:.2f}" in rows[0].preconditions


def test_stick_slip_ends_where_the_curve_turns_flat_or_not():
    cell = pd.DataFrame(dict(U_pre=10.0, k_sp=20.0, U_sp=[0.45, 0.6, 0.8, 1.0], realisations=3,
                             stick_slip_runs=[3, 2, 0, 0], reach=[2.3, 3.0, 4.7, 5.5]))
    # a stiffer spring and a start from the crystal that stick at every speed: not the cell's
    others = pd.concat([cell.assign(k_sp=80.0), cell.assign(U_pre=0.0)]).assign(stick_slip_runs=3)
    transition = pd.concat([others, cell], ignore_index=True)
    stress = pd.DataFrame(dict(e=0.82, P_ext=21.0, d_w=2.0, U=[0.5, 1.0, 2.0], V_static_max_abs=0.001,
                               top_slip_max=[0.1, 0.2, 0.4], steady=True))
    curve = dict(e=0.82, P_ext=21.0, d_w=2.0, edge_below=0.5, edge=1.0)
    row, = summary._stickslip_edge(transition, 10.0, 20.0, curve, stress)
    assert row.verdict == verdicts.AGREES  # stick-slip ends in (0.6, 0.8], the flat region starts in (0.5, 1]
    assert "slow by 3.0 σ of its velocity at 0.6, by 4.7 σ at 0.8" in row.ours
    row, = summary._stickslip_edge(transition, 10.0, 20.0, dict(curve, edge_below=1.0, edge=2.0), stress)
    assert row.verdict == verdicts.DISAGREES  # (0.6, 0.8] against (1, 2]
    assert "top wall grips" in row.preconditions


def test_the_time_step_row_holds_only_if_every_number_of_the_dt_check_agrees():
    table = pd.DataFrame({"quantity": ["Pxy_top", "h", "V_x(y=3.00)"], "sigmas": [0.4, 1.1, 0.2],
                          "critical": [3.0, 3.0, 3.0], "agree": [True, True, True]})
    row = summary.time_step(table, 2)
    assert row.verdict == verdicts.AGREES and "3 of 3 numbers agree at 2 dt" in row.ours
    table.loc[1, ["sigmas", "agree"]] = [4.2, False]
    row = summary.time_step(table, 2)
    assert row.verdict == verdicts.DISAGREES and "differ: h" in row.ours and "4.2 σ" in row.ours


def test_the_summary_says_which_revisions_rendered_its_runs(tmp_path):
    # runs rendered by two revisions: the page says that its results mix code, and counts each
    dirs = []
    for i, settings in enumerate([{"U": 5}, {"U": 10}, {"U": 20}]):
        d = render.render(geometries.Couette.parse({"N": 60, "L": 10, **settings}), tmp_path / str(i))
        dirs.append(d)
    rendered_at = render.git_revision()
    record = json.loads((dirs[2] / "params.json").read_text())
    record["versions"]["git"] = "0123456789ab"
    (dirs[2] / "params.json").write_text(json.dumps(record))
    one, mixed = summary.provenance(dirs[:2]), summary.provenance(dirs)
    assert "all rendered at one revision" in one and f"| `{rendered_at}` | couette 2 |" in one
    assert "mix decks of different code" in mixed and "rendered at 2 revisions" in mixed
    assert "| `0123456789ab` | couette 1 |" in mixed


def test_an_error_from_few_realisations_widens_a_numbers_bounds():
    # z = 2.5: tension for a Gaussian error; an error from four realisations (3 dof) is itself
    # uncertain, and the same 95.4% coverage reaches z = 3.3
    assert verdicts.compare("x", 12.5, 1.0, 10.0, 0.0).verdict == verdicts.TENSION
    assert verdicts.compare("x", 12.5, 1.0, 10.0, 0.0, dof=3).verdict == verdicts.AGREES
    agree, disagree = verdicts.bounds(3)
    assert math.isclose(agree, 3.31, abs_tol=0.01) and math.isclose(disagree, 9.2, abs_tol=0.1)
    # an exact paper's error adds degrees of freedom: Welch over the two
    assert verdicts.combined_dof([(1.0, 3), (0.0, math.inf)]) == 3
    assert verdicts.combined_dof([(1.0, 3), (1.0, math.inf)]) == 12


def test_a_verdict_that_rests_on_our_threshold_says_so():
    assert verdicts.over_thresholds("b", {0.4: "agrees", 0.5: "agrees", 0.6: "agrees"}) == "stable over b 0.4–0.6"
    text = verdicts.over_thresholds("b", {0.4: "disagrees", 0.5: "tension", 0.6: "agrees"})
    assert text == "threshold-dependent over b 0.4–0.6: 0.4: disagrees, 0.5: tension, 0.6: agrees"
    # the stick-slip edge: the flat region starts at U = 1 with |alpha| < 0.5, at 2 with < 0.4
    cell = pd.DataFrame(dict(U_pre=10.0, k_sp=20.0, U_sp=[0.45, 0.6, 0.8, 1.0], realisations=3,
                             stick_slip_runs=[3, 2, 0, 0]))
    stress = pd.DataFrame(dict(e=0.82, P_ext=21.0, d_w=2.0, U=[1.0, 2.0], V_static_max_abs=0.001,
                               top_slip_max=0.1, steady=True))
    curve = dict(e=0.82, P_ext=21.0, d_w=2.0, edge_below=0.5, edge=1.0,
                 edges={"0.4": [1.0, 2.0], "0.5": [0.5, 1.0], "0.6": [0.5, 1.0]})
    row, = summary._stickslip_edge(cell, 10.0, 20.0, curve, stress)
    assert row.verdict == verdicts.AGREES and row.thresholds.startswith(verdicts.DEPENDENT)


def test_fig5s_jump_is_a_gap_of_several_resolutions():
    def flow(slowest, spread):
        return pd.DataFrame(dict(P_yy_target=31.0, phase=["static", "static", "flowing", "flowing"],
                                 gamma_dot=[0.01, -0.02, slowest, 1.5], gamma_dot_spread=[0.0, 0.0, spread, 0.1]))
    # a slowest flowing point at 0.5 with a spread of 0.05: a gap of 9.6 resolutions, at any factor
    row, = couette_compare.fig5_rows(flow(0.5, 0.05))
    assert row.verdict == verdicts.AGREES and row.thresholds.startswith(verdicts.STABLE)
    # at 0.15 with a spread of 0.04 (3.3 resolutions): the old 3x-the-static rule passed any
    # flowing point above 0.06; this one holds at 2 and 3 resolutions, not at 5
    row, = couette_compare.fig5_rows(flow(0.15, 0.04))
    assert row.verdict == verdicts.AGREES and "5: disagrees" in row.thresholds


def test_fig3s_claims_are_apart_and_the_slips_after_a_stick_judged_over_a_range():
    from granflow_wf.geometries.stickslip import compare as stickslip_compare

    # as measured: 18 of 20 drops after a stick, the rise and collapse at 6 and 5 s.e.
    s = pd.Series(dict(U_sp=0.45, realisations=3, n_slips=20, n_slips_after_stick=18, rise_mean=0.06,
                       rise_sem=0.01, collapse_mean=-0.05, collapse_sem=0.01, period_mean=12.0, period_std=1.2,
                       stuck_fraction=0.4, stuck_fraction_err=0.05))
    lift, periodic = stickslip_compare.rows(s)
    assert lift.verdict == verdicts.AGREES and "6.0 s.e." in lift.ours
    assert periodic.verdict == verdicts.DISAGREES and "varying by 10%" in periodic.ours
    assert periodic.thresholds == ("threshold-dependent over fraction after a stick 0.8–1: 0.8: agrees, "
                                   "0.9: agrees, 1: disagrees")


def test_a_figure_and_a_csv_of_different_runs_are_refused(tmp_path):
    import matplotlib.pyplot as plt

    from granflow_wf.analysis import plotting

    def draw(name, y):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, y])
        plotting.save(fig, tmp_path / name, pd.DataFrame(dict(x=[0, 1], y=[0, y])))

    draw("a.png", 1.0)
    assert "| `a.png` | the data it drew |" in summary.figures([tmp_path / "a.png"])
    # a later run of the rule writes both again; a CSV of another run beside the old figure is refused
    draw("b.png", 2.0)
    (tmp_path / "a.csv").write_bytes((tmp_path / "b.csv").read_bytes())
    with pytest.raises(ValueError, match="a.png: the CSV beside the figure is not the data it drew"):
        summary.figures([tmp_path / "a.png", tmp_path / "b.png"])
    # a figure saved without the fingerprint (by an older revision) is said to be unknown
    fig, ax = plt.subplots()
    fig.savefig(tmp_path / "c.png")
    assert "unknown" in summary.figures([tmp_path / "c.png"])


def test_fig1c_asks_for_steady_flow_at_15_degrees(tmp_path):
    cell = dict(N=60, L=10, d_w=1, e=0.92, theta=35, t_hold=1, t_ramp=1, t_run=5)
    dirs = [render.render(geometries.Chute.parse({**cell, "theta_end": theta}), tmp_path / f"th{theta}")
            for theta in (15, 18)]

    def analysed(slope):
        for d in dirs:
            (d / "chute.json").write_text(json.dumps(dict(moving={"0.1": True}, Vx_final=0.8, Vx_surface_final=1.2,
                                                          Vx_slope=slope, Vx_slope_err=0.001, t_averaged=40.0)))
        return chute_compare.steady_flow_rows([summary.RunDir(d) for d in dirs])

    # only the paper's angle counts; a flow that goes on at a constant speed is steady
    row, = analysed(0.0005)
    assert row.verdict == verdicts.AGREES and "θ = 15°" in row.what and "d_w = 1" in row.what
    # one that is still slowing down (5 errors of its slope) is not
    assert analysed(-0.005)[0].verdict == verdicts.DISAGREES


def test_fig5_above_gamma_c_is_flat_and_its_plateaus_rise_with_the_load():
    import numpy as np

    rng = np.random.default_rng(3)
    rows = [dict(P_yy_target=target, phase="flowing", gamma_dot=g, P_xy=plateau + 0.05 * rng.standard_normal())
            for target, plateau in ((16.0, 5.0), (26.0, 8.0), (31.0, 9.5)) for g in (1.5, 2.0, 2.5, 3.0)]
    flat = couette_compare.fig5_plateau_rows(pd.DataFrame(rows))
    assert [r.verdict for r in flat] == [verdicts.AGREES] * 5
    assert [r.what for r in flat][3:] == ["Fig. 5: the plateau of P_xy rises with P_yy (16 → 26)",
                                          "Fig. 5: the plateau of P_xy rises with P_yy (26 → 31)"]
    # a curve that grows as gamma_dot^1 above gamma_c is not a constant
    steep = pd.DataFrame([dict(r, P_xy=r["gamma_dot"] * 4) for r in rows if r["P_yy_target"] == 16.0])
    assert couette_compare.fig5_plateau_rows(steep)[0].verdict == verdicts.DISAGREES


def test_the_stress_route_at_the_other_e_is_held_against_the_papers_chute_route(tmp_path):
    from granflow_wf import paper

    fig4 = summary.RunDir(render.render(geometries.Couette.parse(dict(N=150, L=15, e=0.92, P_ext=24, U=33.5,
                                                                      t_shear=520)), tmp_path / "fig4"))
    point = dict(P_ext=24.0, U=33.5, d_w=fig4.params.d_w, N=150, L=15.0, n_realisations=4, V_static_max_abs=0.0,
                 top_slip_max=0.1, steady=True, theta_r_b_deg=15.2, theta_r_b_deg_err=0.3,
                 theta_r_b_deg_err_from="realisations", theta_r_balance_deg=15.1, theta_r_balance_deg_err=0.2,
                 theta_r_balance_deg_err_from="blocks", cell=fig4.params.set_up())
    stress = pd.DataFrame([dict(point, e=0.92, t_shear=520.0), dict(point, e=0.82, t_shear=170.0),
                           dict(point, e=0.82, t_shear=320.0, theta_r_b_deg=18.0)])
    rows = couette_compare.stress_route(fig4, stress)
    assert len(rows) == 4 and rows[0].paper == paper.THETA_R_STRESS
    assert rows[0].what.endswith("; the paper's cell: both walls d_w = 2, gaps 0.5 d, no pre-shear")
    # at e = 0.82: the longest runs of the point, against the chute's 15 +- 1
    assert rows[2].paper == paper.THETA_R_CHUTE[0.82][0] and rows[2].ours == 18.0 and "chute route" in rows[2].what


def test_where_theta_ms_flow_starts_surface_or_block(tmp_path):
    cell = dict(N=60, L=10, d_w=1, e=0.92, theta=26, theta_end=34, t_ramp=8, t_run=8)
    runs = [summary.RunDir(render.render(geometries.Chute.parse({**cell, "seed": k}), tmp_path / f"r{k}"))
            for k in (1, 2)]

    def raised(*angles):
        for run, (shears, slides) in zip(runs, angles):
            (run.dir / "chute.json").write_text(json.dumps(dict(angles_pile_shears={"0.1": shears},
                                                                angles_base_slides={"0.1": slides})))
        return chute_compare.flow_start_rows(runs)

    # the pile shears inside first (or its base never slides): the flow starts at the surface
    row, = raised((31.0, 32.5), (31.2, float("nan")))
    assert row.verdict == verdicts.AGREES and "2 of 2 raises" in row.ours
    # a base that slides as soon as (or before) the pile shears: it moved as a block
    assert raised((31.0, 32.5), (31.6, 31.4))[0].verdict == verdicts.DISAGREES

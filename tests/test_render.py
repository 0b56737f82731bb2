"""Decks carry the model's numbers, and nothing but numbers and fixed tokens."""
import json
import re

import jinja2
import pytest

from granflow_wf import geometries, model, params, render, rundir


def _pair_style(deck: str) -> list[list[float]]:
    """The gran/hooke coefficient sets of a rendered deck's pair_style line."""
    line = next(text for text in deck.splitlines() if text.startswith("pair_style"))
    return [[float(x) for x in m.split()] for m in re.findall(r"gran/hooke((?: [-0-9.e+]+){6})", line)]


@pytest.mark.parametrize("e", [0.92, 0.82])
def test_couette_deck_carries_eq1_coefficients(tmp_path, e):
    p = geometries.Couette.parse({"e": e, "U": 5})
    deck = (render.render(p, tmp_path) / "in.lammps").read_text()
    subs = _pair_style(deck)
    g = model.gamma_n(e)
    # grain-grain and grain-bottom wall (mass m): Eq. (1) as it stands
    assert subs[0] == pytest.approx([model.K_N, 0.0, g, g / 2, model.MU, 1])
    # grain-top wall: LAMMPS damps with m*m_w/(m+m_w); scaled back to Eq. (1)'s m/2
    m_w = p.M_w / p.n_wall
    scale = (model.M / 2) / (model.M * m_w / (model.M + m_w))
    assert subs[1] == pytest.approx([model.K_N, 0.0, g * scale, g / 2 * scale, model.MU, 1])
    assert f"timestep        {model.DT_PAPER!r}" in deck
    assert "nve/sphere disc" in deck
    assert f"aveforce NULL {-p.P_ext * p.L / p.n_wall!r} NULL" in deck


def test_params_json_holds_fields_derived_and_versions(tmp_path):
    p = geometries.Couette.parse({"U": "33.5"})
    record = json.loads((render.render(p, tmp_path) / "params.json").read_text())
    assert record["name"] == "e0.92_P24_U33.5"
    assert record["params"]["U"] == 33.5
    assert record["derived"]["gamma_n"] == pytest.approx(model.gamma_n(0.92))
    assert record["derived"]["t_col"] == pytest.approx(model.t_col(model.gamma_n(0.92)))
    assert record["versions"]["lammps"] == "2025.7.22.4.0"


def test_data_file_has_walls_and_grains(tmp_path):
    p = geometries.Couette.parse({"N": 100, "L": 15})
    render.render(p, tmp_path)
    text = (tmp_path / rundir.DATA_FILE).read_text()
    assert f"{p.N + 2 * p.n_wall} atoms" in text


def test_finalize_refuses_strings_and_non_finite_numbers():
    env = render.environment()
    with pytest.raises(render.RenderError):
        env.from_string("{{ x }}").render(x="1\nshell touch pwned")
    with pytest.raises(render.RenderError):
        env.from_string("{{ x }}").render(x=float("nan"))
    with pytest.raises(jinja2.UndefinedError):
        env.from_string("{{ y }}").render()
    with pytest.raises(render.RenderError):
        render.Token("a ${b}")
    assert env.from_string("{{ x }} {{ t }}").render(x=2.5, t=render.Token("gran/hooke")) == "2.5 gran/hooke"


@pytest.mark.parametrize("settings, key", [
    ({"e": "1.0"}, "e"), ({"U": "-1"}, "U"), ({"P_ext": "0"}, "P_ext"), ({"mu": "-0.1"}, "mu"),
    ({"U": "ten"}, "U"), ({"d_w": "3"}, "d_w"), ({"dt": "0.001"}, "dt"), ({"N": "5"}, "N"),
    ({"tangential": "eq1\nshell"}, "tangential"),
])
def test_bad_values_are_refused_naming_the_key(settings, key):
    with pytest.raises(params.ParamError, match=rf"^{key} "):
        geometries.Couette.parse(settings)


def test_unknown_key_suggests_the_nearest():
    with pytest.raises(params.ParamError, match="Did you mean 'P_ext'"):
        geometries.Couette.parse({"P_ex": "24"})


def test_a_template_brings_every_template_it_extends():
    # the workflow renders a run again when any of these is newer than its deck
    assert [t.parent.name + "/" + t.name for t in render.template_chain(geometries.StickSlip)] == [
        "stickslip/deck.lmp.j2", "templates/cell.lmp.j2", "templates/base.lmp.j2", "dialects/lammps.j2"]
    assert render.template_chain(geometries.StickSlip, "liggghts")[-1].name == "liggghts.j2"


@pytest.mark.parametrize("e", [0.92, 0.82])
def test_liggghts_deck_carries_eq1_for_every_pair_of_types(tmp_path, e):
    # absolute damping: gamma m/2 is Eq. (1) for every pair, walls included, with no rescaling
    p = geometries.Couette.parse({"e": e, "U": 5, "engine": "liggghts"})
    deck = (render.render(p, tmp_path) / "in.lammps").read_text()
    g = model.gamma_n(e)
    expected = {"kn": model.K_N, "kt": 0.0, "gamman_abs": g * model.M / 2, "gammat_abs": g / 2 * model.M / 2,
                "coefficientFriction": model.MU}
    for name, value in expected.items():
        line = next(text for text in deck.splitlines() if f"property/global {name} " in text).split()
        assert line[5:7] == ["peratomtypepair", "3"]
        assert [float(x) for x in line[7:]] == pytest.approx([value] * 9)
    assert "hooke/stiffness tangential no_history absolute_damping on" in deck
    assert "gran/hooke" not in deck and "ternary(" not in deck and "comm_modify" not in deck


def test_the_dialect_flag_writes_a_liggghts_deck_and_must_agree_with_set(tmp_path, capsys):
    from granflow_wf import cli

    assert cli.main(["render", "collision", "--dialect", "liggghts", "--out", str(tmp_path / "a")]) == 0
    assert "communicate     single vel yes" in (tmp_path / "a" / "in.lammps").read_text()
    assert cli.main(["render", "collision", "--dialect", "liggghts", "--set", "engine=lammps",
                     "--out", str(tmp_path / "b")]) == 2
    assert "--dialect liggghts and --set engine=lammps disagree" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()

"""The Snakemake DAG: lint-clean, a real DAG for both profiles, bad config stopped up front."""
import subprocess
from pathlib import Path

import pytest
import yaml

from granflow_wf import study
from granflow_wf.params import ParamError

ROOT = Path(__file__).resolve().parent.parent



def _config():
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_lint_is_clean(snakemake):
    out = subprocess.run(snakemake + ["--lint"], capture_output=True, text=True)
    assert out.returncode == 0 and "Congratulations" in out.stdout + out.stderr, out.stdout + out.stderr


@pytest.mark.parametrize("profile", ["paper", "smoke"])
def test_dry_run_shows_render_simulate_chains(profile, snakemake):
    config = dict(_config(), profile=profile)
    # the study's runs, and its time-step check's at the paper's dt and at the profile's
    study_runs = {**study.runs(config), **study.dt_check(config)["runs"]}
    side = {k: p for s in study.SIDE_STUDIES for k, p in study.side_study(config, s).items()}
    side.update(study.mpi_check(config)["runs"])
    # the default target is the paper's study; `beyond` adds the side studies and the MPI check
    for targets, runs, rules, not_rules in (
            ([], study_runs, ("render", "simulate", "simulate_validation", "validation_report", "summary"),
             ("walls", "polydisperse", "mpi_check", "summary_beyond")),
            (["all", "beyond"], {**study_runs, **side}, ("walls", "polydisperse", "mpi_check", "summary_beyond"), ())):
        out = subprocess.run(snakemake + ["-n", "--forceall", "--config", f"profile={profile}", "--", *targets],
                             capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        for rule in rules:
            assert f"rule {rule}:" in out.stdout, (targets, rule)
        for rule in not_rules:
            assert f"rule {rule}:" not in out.stdout, (targets, rule)
        # every run, and once each settled packing that the runs share
        packings = study.packings(runs)
        assert len(packings) < len(runs)
        assert out.stdout.count("rule simulate:") == len(runs) + len(packings), targets


def test_engine_in_the_config_selects_the_engine_of_the_study_or_of_a_block():
    # the whole study: every run on LIGGGHTS, into its own root; the MPI check and the
    # validation keep their own engines
    config = dict(_config(), profile="smoke", engine="liggghts")
    assert study.root(config) == "results/smoke-liggghts"
    assert {p.engine for p in study.runs(config).values()} == {"liggghts"}
    assert {p.engine for p in study.mpi_check(config)["runs"].values()} == {"lammps"}
    # one block: its fixed engine wins over the study's default
    config = _config()
    config["profiles"]["smoke"]["runs"]["couette"]["fixed"]["engine"] = "liggghts"
    engines = {k.split("/")[0]: p.engine for k, p in study.runs(dict(config, profile="smoke")).items()}
    assert engines.pop("couette") == "liggghts" and set(engines.values()) == {"lammps"}
    assert study.root(dict(config, profile="smoke")) == "results/smoke"
    # a block that sweeps the engine keeps its sweep under a study-wide engine
    config = dict(_config(), profile="smoke", engine="liggghts")
    config["profiles"]["smoke"]["runs"]["couette"]["sweep"]["engine"] = ["lammps", "liggghts"]
    assert {p.engine for k, p in study.runs(config).items() if k.startswith("couette/")} == {"lammps", "liggghts"}
    # an engine that does not exist is named
    config = dict(_config(), profile="smoke", engine="gromacs")
    with pytest.raises(ParamError, match="engine = 'gromacs' is not allowed"):
        study.runs(config)


def test_bad_value_in_config_names_the_key():
    config = _config()
    config["profiles"]["paper"]["runs"]["couette"][0]["sweep"]["U"] = [5, -2]
    with pytest.raises(ParamError, match=r"profile 'paper', couette: U = -2.0 is not allowed"):
        study.runs(config)


def test_bad_value_stops_snakemake_before_any_job(tmp_path, snakemake):
    config = _config()
    config["profiles"]["paper"]["runs"]["couette"][0]["fixed"]["P_exxt"] = 24
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    out = subprocess.run(snakemake + ["-n", "--configfile", str(bad)], capture_output=True, text=True)
    assert out.returncode != 0
    assert "unknown key 'P_exxt'" in out.stderr + out.stdout and "P_ext" in out.stderr + out.stdout


def test_a_key_both_fixed_and_swept_is_refused():
    config = _config()
    config["profiles"]["paper"]["runs"]["couette"][0]["fixed"]["U"] = 7
    with pytest.raises(ParamError, match="U is both fixed and swept"):
        study.runs(config)


def test_a_missing_required_value_stops_snakemake_naming_it(tmp_path, snakemake):
    config = _config()
    del config["profiles"]["paper"]["validation"]["couette"]["seeds"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    # a whole config of its own, not merged into config/config.yaml
    out = subprocess.run(snakemake + ["-n", "--configfile", str(bad), "--replace-workflow-config"],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert "'seeds' is a required property" in out.stdout + out.stderr


def test_realisations_are_independent_runs_and_a_profile_can_extend_another():
    config = dict(_config(), profile="smoke")
    runs = study.runs(config)
    # the smoke Couette block asks for two: each state point twice, with seeds 12345 and 12346
    seeds = sorted(p.seed for k, p in runs.items() if k.startswith("couette/") and p.U == 5)
    assert seeds == [12345, 12346]
    assert len({study.packing_key(p) for k, p in runs.items() if k.startswith("couette/")}) == 2
    # precise: the paper profile with at least 9 realisations of every state point
    paper, precise = study.runs(dict(config, profile="paper")), study.runs(dict(config, profile="precise"))
    assert len(precise) == sum(9 for p in paper.values() if p.seed == 12345)
    # a profile that extends itself, through another, is refused
    config["profiles"]["paper"]["extends"] = "precise"
    with pytest.raises(ParamError, match="extend each other in a circle \\(precise -> paper -> precise\\)"):
        study.runs(dict(config, profile="precise"))


@pytest.mark.parametrize("profile", ["paper", "smoke", "chute_check"])
def test_every_run_reads_back_from_the_settings_its_render_job_passes(profile):
    # the render rule passes `granflow render --set KEY=VALUE` for the fields that differ from
    # their defaults: each must parse back to the very same parameters, or the deck would differ
    config = dict(_config(), profile=profile)
    runs = {k: p for side in study.SIDE_STUDIES for k, p in study.side_study(config, side).items()}
    runs.update(study.runs(config))
    runs.update({f"validation/{k}": p for g in study.validation(config).values() for k, p in g["runs"].items()})
    assert runs
    for key, p in runs.items():
        assert type(p).parse(p.settings()) == p, key


def test_a_profile_runs_at_its_dt_factor_only_with_its_dt_check():
    from granflow_wf import model

    config = dict(_config(), profile="smoke")
    smoke = config["profiles"]["smoke"]
    factor = smoke["dt_factor"]
    assert factor != 1
    # every run at the profile's step, unless its block gives its own
    assert {p.dt for p in study.runs(config).values()} == {model.DT_PAPER * factor}
    smoke["runs"]["couette"]["fixed"]["dt"] = model.DT_PAPER
    assert {p.dt for k, p in study.runs(config).items() if k.startswith("couette/")} == {model.DT_PAPER}
    # the check: its state point at the paper's dt and at the profile's, each over its seeds
    check = study.dt_check(config)
    n = len(smoke["dt_check"]["seeds"])
    assert sorted(p.dt for p in check["runs"].values()) == sorted([model.DT_PAPER, model.DT_PAPER * factor] * n)
    assert {check["dt"][k] for k in check["runs"]} == {1.0, factor}
    # the seeds and steps settle apart
    assert len({study.packing_key(p) for p in check["runs"].values()}) == 2 * n
    # a larger step without its check is refused, naming both keys
    del smoke["dt_check"]
    with pytest.raises(ParamError, match="dt_factor = 2 needs a dt_check"):
        study.dt_check(config)


def test_the_study_drives_fig3s_spring_and_the_spring_scan_is_beyond():
    # the paper's stick-slip cell has k_sp = 20 mg/d; the other springs are the side study's,
    # whose table draws the study's runs beside its own
    config = dict(_config(), profile="paper")
    study_springs = {p.k_sp for p in study.runs(config).values() if p.geometry == "stickslip"}
    scan = study.side_study(config, "spring")
    assert study_springs == {20}
    assert scan and {p.k_sp for p in scan.values()} == {5, 80}
    assert all(p.geometry == "stickslip" for p in scan.values())


def test_a_million_realisations_is_refused_before_any_run_is_planned():
    # the schema's bound, checked before the runs are expanded (a million would hang the plan)
    config = _config()
    config["profiles"]["paper"]["runs"]["couette"][0]["realisations"] = 1_000_000
    with pytest.raises(ParamError, match=r"^config, at profiles/paper/runs/couette/0/realisations: 1000000 is "
                                         r"greater than the maximum of 100$"):
        study.validate(config)

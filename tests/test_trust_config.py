"""A config and a command line you can trust: a key given twice, an alias bomb, sizes beyond any
study, text where a number belongs and number forms that only one of the two readers knew are
each refused with the file, the key and what is allowed, before anything runs."""
import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from granflow_wf import cli, engine, geometries, params, render, rundir, study
from granflow_wf.engine import mpi

ROOT = Path(__file__).resolve().parent.parent
CONFIG = (ROOT / "config" / "config.yaml").read_text()


def smoke(**changes):
    return {**yaml.safe_load(CONFIG), "profile": "smoke", **changes}


def test_a_key_given_twice_is_refused_naming_the_file_the_key_and_both_lines(tmp_path):
    bad = tmp_path / "twice.yaml"
    bad.write_text("profile: smoke\n" + CONFIG.replace("profile:", "profile: paper\n#", 1))
    assert yaml.safe_load(bad.read_text())["profile"] != "smoke"  # what YAML alone would plan
    first = 1
    second = bad.read_text().splitlines().index("profile: paper") + 1
    with pytest.raises(params.ParamError, match=re.escape(f"config file {bad}, at the top level: the key 'profile' is "
                                                          f"given twice (lines {first} and {second})")):
        study.check_config_files([bad])
    nested = tmp_path / "nested.yaml"
    nested.write_text("profiles:\n  smoke:\n    dt_factor: 2\n    dt_factor: 1\n")
    with pytest.raises(params.ParamError, match="at profiles/smoke: the key 'dt_factor' is given twice"):
        study.check_config_files([nested])
    study.check_config_files([ROOT / "config" / "config.yaml"])  # the repository's own has none


def test_an_alias_bomb_under_an_unknown_key_is_refused_at_once(tmp_path, snakemake):
    # nine levels of nine aliases: 9**9 leaves if anything walks them as a tree
    lines = ["bomb:", "  a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"  a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(CONFIG + "\n" + "\n".join(lines) + "\n")
    out = subprocess.run(snakemake + ["-n", "--configfile", str(bomb), "--config", "profile=smoke"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode != 0
    assert "'bomb' was unexpected" in out.stdout + out.stderr
    # and the file check itself reads each aliased node once
    check = f"from granflow_wf import study; study.check_config_files([{str(bomb)!r}])"
    child = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=30)
    assert child.returncode == 0, child.stderr


@pytest.mark.parametrize("value", ["abc", 0, 2.5, True])
def test_max_ranks_that_is_not_a_whole_number_is_named(value):
    with pytest.raises(params.ParamError, match=re.escape(f"max_ranks = {value!r} is not allowed: max_ranks must be a "
                                                          "whole number ≥ 1")):
        study.validate(smoke(max_ranks=value))


def _smoke_block(config, geometry="couette"):
    runs = config["profiles"]["smoke"]["runs"][geometry]
    return runs[0] if isinstance(runs, list) else runs


@pytest.mark.parametrize("where, size, message", [
    ("sweep", 1001, "is too long"),
    ("seeds", 101, "is too long"),
])
def test_lists_beyond_any_study_are_refused_by_the_schema(where, size, message):
    config = smoke()
    if where == "sweep":
        _smoke_block(config)["sweep"]["U"] = [float(k) for k in range(size)]
    else:
        config["profiles"]["smoke"]["validation"]["couette"]["seeds"] = list(range(1, size + 1))
    with pytest.raises(params.ParamError, match=message):
        study.validate(config)


def test_a_block_that_plans_too_many_runs_is_refused_before_any_is_parsed():
    config = smoke()
    block = _smoke_block(config)
    block["sweep"] = {"U": [float(k) for k in range(1000)], "e": [0.5 + k / 1000 for k in range(11)]}
    block.pop("realisations", None)
    study.validate(config)  # each list is within the schema's maximum
    with pytest.raises(params.ParamError, match=r"couette: the sweeps of U, e and realisations = 1 plan 11,000 runs; "
                                                r"a block may plan at most 10,000"):
        study.runs(config)


@pytest.mark.parametrize("text", ["１０", "٣", "1_000", "١٠٠"])
def test_number_forms_a_config_file_refuses_are_refused_on_the_command_line(text):
    with pytest.raises(params.ParamError, match=re.escape(f"N = {text!r} is not an integer in decimal digits")):
        geometries.Couette.parse(params.parse_sets([f"N={text}"]))
    with pytest.raises(params.ParamError, match=re.escape(f"U = {text!r} is not a number in decimal digits")):
        geometries.Couette.parse({"U": text})  # a quoted value in a config file: the same reader


@pytest.mark.parametrize("text, value", [("150", 150), ("1.5e2", 150), ("+150", 150), ("150.0", 150)])
def test_plain_decimal_numbers_still_read(text, value):
    assert geometries.Couette.parse({"N": text}).N == value


def test_a_t_sample_whose_window_is_not_the_one_asked_is_refused_naming_the_smallest_allowed():
    # t_sample = 0.0001 was stretched to one stride (0.00112), and the settling, counted in
    # windows, to 224 (d/g)^1/2 instead of 20
    with pytest.raises(params.ParamError, match=r"^t_sample = 0.0001 is not allowed: .* 10 steps, 0.00112 .* "
                                                r"t_sample must be ≥ 0.01232 \(d/g\)\^1/2, or a whole multiple of "
                                                r"series_stride·dt = 0.00112"):
        geometries.Couette.parse({"t_sample": 0.0001})
    with pytest.raises(params.ParamError, match="^t_sample = 5e-324 is not allowed"):  # was an OverflowError
        geometries.Couette.parse({"t_sample": 5e-324})


@pytest.mark.parametrize("geometry", ["couette", "chute"])
def test_every_accepted_t_sample_settles_for_the_time_asked(geometry):
    cls = geometries.geometry_class(geometry)
    accepted = 0
    for t_sample in [10 ** (k / 8) for k in range(-40, 0)] + [0.00112, 0.00224]:
        try:
            p = cls.parse({"t_sample": t_sample, "t_settle": 20})
        except params.ParamError as err:
            assert str(err).startswith("t_sample = "), err
            continue
        accepted += 1
        d = p.derived()
        assert d["sample_steps"] * p.dt == pytest.approx(t_sample, rel=0.05)
        assert d["settle_steps"] * p.dt == pytest.approx(20, rel=0.05)
    assert accepted >= 20


@pytest.mark.parametrize("settings, key, derived", [
    # each duration alone fits LAMMPS's 32-bit run length, what the deck counts from it does not
    (dict(t_sample=0.0109, t_restart=238000), "t_restart", "restart_steps"),
    (dict(t_pre=240510, t_shear=240518), "t_pre", "pre_steps"),
])
def test_a_count_of_steps_beyond_what_lammps_runs_is_refused_naming_its_duration(settings, key, derived):
    with pytest.raises(params.ParamError, match=rf"^{key} = .* makes {derived} = [0-9,]+, more steps than LAMMPS "
                                                r"counts in a run \(2,147,483,647\)"):
        geometries.Couette.parse(settings)


@pytest.mark.parametrize("settings, key", [
    (dict(d1=1e-300), "d1"), (dict(d2=1e-300), "d2"), (dict(d2=1e-160), "d2"),
    (dict(target="wall", m_w=1e-320, x1=-1.6), "m_w"),
])
def test_a_collision_mass_that_a_contact_cannot_divide_by_is_named(tmp_path, settings, key):
    # d1 = 1e-300 was a ZeroDivisionError in the deck's pair table
    with pytest.raises(params.ParamError, match=rf"^{key} = .* is not allowed: it gives a body the mass"):
        geometries.Collision.parse(settings)


@pytest.mark.parametrize("how, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_or_sigterm_stops_a_run_at_once_and_leaves_it_to_resume(tmp_path, how, status):
    # a deck of ~100 s: Ctrl-C used to wait for its end, then threw the finished run away
    out = render.render(geometries.Couette.parse(dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=200, t_dump=0.2,
                                                      t_restart=0.2)), tmp_path / "run")
    proc = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "run", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 60
        while not (out / "restart.a.sha256").exists() and time.time() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(how)
        sent = time.time()
        _, err = proc.communicate(timeout=10)
        took = time.time() - sent
    finally:
        proc.kill()
        proc.wait()
    assert took < 3, took
    assert proc.returncode == status
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert re.fullmatch(rf"granflow run: stopped by {how.name} at step \d+; nothing is lost: `granflow run {out}` "
                        r"resumes it from its last whole restart file\n", err), err
    assert engine.resume_point(out) is not None  # the runner's own test of a resumable directory
    assert not (out / rundir.DONE).exists() and not (out / rundir.PACKING_STATE).exists()


def test_more_ranks_than_cores_are_refused_unless_allowed(tmp_path, capsys):
    n = mpi.usable_cores() + 1
    assert cli.main(["run", str(tmp_path / "none"), "--ranks", str(n)]) == 2
    assert f"--ranks {n} is more than the {n - 1} cores this machine gives it" in capsys.readouterr().err
    # allowed: the ranks pass, and the run is refused for what it is (nothing rendered there)
    assert cli.main(["run", str(tmp_path / "none"), "--ranks", str(n), "--max-ranks", str(n)]) == 2
    assert "no such run directory" in capsys.readouterr().err


def test_set_without_an_equals_sign_says_how_to_write_it(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["render", "couette", "--set", "N", "150"])
    assert stop.value.code == 2
    assert "--set takes KEY=VALUE, e.g. --set N=150" in capsys.readouterr().err
    with pytest.raises(params.ParamError, match=r"--set takes KEY=VALUE, e\.g\. --set N=150"):
        params.parse_sets(["N"])


def test_a_reader_that_goes_away_stops_the_listing_quietly():
    # `granflow keys couette | head`: the pipe closes before granflow writes
    proc = subprocess.Popen([sys.executable, "-m", "granflow_wf.cli", "keys", "couette"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait()
    assert err == "" and proc.returncode == 128 + signal.SIGPIPE


def test_the_readmes_profiles_average_the_steady_state_that_analyze_averages(tmp_path):
    # its example averaged from frame 20 on, the transient of a short run included; and
    # u.trajectory.dt is the MD step, not the time between frames (as the README now says)
    p = geometries.Couette.parse(dict(N=60, L=10, M_w=10, U=5, t_settle=0.5, t_shear=3, t_dump=0.05, t_restart=0.5))
    out = render.render(p, tmp_path / "quick")
    engine.run(out, screen=False)
    assert cli.main(["analyze", str(out)]) == 0
    readme = (ROOT / "README.md").read_text()
    code = readme.split("Then open the run with MDAnalysis:", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    namespace = {}
    exec(code.replace('"results/runs/quick"', repr(str(out))).replace("print(", "(lambda *a: a)("), namespace)
    summary = json.loads((out / "summary.json").read_text())
    assert namespace["prof"].n_frames == summary["n_frames"]
    u, times = namespace["u"], namespace["times"]
    assert u.trajectory.dt == p.dt
    assert (times[1:] - times[:-1]).mean() == pytest.approx(p.t_dump, rel=0.2)


def test_profiles_that_extend_each_other_in_a_circle_are_named_so():
    config = {"profile": "a", "profiles": {"a": {"extends": "b"}, "b": {"extends": "a"}}}
    with pytest.raises(params.ParamError, match="in a circle \\(a -> b -> a\\)"):
        study._profile(config)


def test_realisations_whose_seeds_pass_the_largest_are_refused_naming_the_seed():
    p = geometries.Couette.parse(dict(seed=2**31 - 1))
    with pytest.raises(params.ParamError, match="seed = 2147483647 with realisations = 2 is not allowed"):
        study.realisations_of(p, 2)

"""No config or command-line value can put LAMMPS input into a deck.

LAMMPS has a ``shell`` command, expands ``${...}`` and ``$(...)``, continues lines at ``&`` and
starts comments at ``#``. Every value is parsed into a number or a token from a fixed set before
it reaches a template, so each of these is refused with the key's name; and a crafted attempt
run end to end never executes anything: its marker file never appears."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from granflow_wf import geometries, params, study

ROOT = Path(__file__).resolve().parent.parent

PAYLOADS = [
    "1\nshell touch {marker}",
    "shell touch {marker}",
    "${{shell touch {marker}}}",
    "$(v_x)",
    "1 &\nshell touch {marker}",
    "1 # shell touch {marker}",
    "1'; shell touch {marker}'",
    '1" shell touch {marker} "',
]


@pytest.mark.parametrize("payload", PAYLOADS)
@pytest.mark.parametrize("geometry, key", [("couette", "U"), ("stickslip", "U_sp"), ("chute", "theta"),
                                           ("couette", "tangential"), ("collision", "target")])
def test_every_payload_is_refused_naming_the_key(tmp_path, geometry, key, payload):
    value = payload.format(marker=tmp_path / "marker")
    with pytest.raises(params.ParamError, match=rf"^{key} = "):
        geometries.geometry_class(geometry).parse({key: value})


@pytest.mark.parametrize("payload", PAYLOADS)
def test_command_line_attempt_runs_nothing(tmp_path, payload):
    marker = tmp_path / "marker"
    out = subprocess.run([sys.executable, "-m", "granflow_wf.cli", "render", "couette", "--set",
                          "U=" + payload.format(marker=marker), "--out", str(tmp_path / "run")],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert "U = " in out.stderr
    assert not marker.exists()
    assert not (tmp_path / "run").exists()  # nothing was written either


def test_config_attempt_stops_the_study_and_runs_nothing(tmp_path, snakemake):
    marker = tmp_path / "marker"
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    config["profiles"]["smoke"]["runs"]["couette"]["fixed"]["t_dump"] = f"0.05\nshell touch {marker}"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    out = subprocess.run(snakemake + ["-j1", "--configfile", str(bad), "--config", "profile=smoke", "--nolock", "-n"],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert "t_dump = " in out.stdout + out.stderr
    assert not marker.exists()


def test_keys_that_are_not_identifiers_are_refused():
    with pytest.raises(params.ParamError, match="unknown key"):
        geometries.Couette.parse({"U\nshell touch x": 1})


def test_an_output_directory_that_cannot_be_made_is_a_clear_error(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = subprocess.run([sys.executable, "-m", "granflow_wf.cli", "render", "couette", "--out", str(blocker / "run")],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert "cannot read or write" in out.stderr and str(blocker / "run") in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize("name", ["../couette", "couette/../../etc", "/etc/passwd", "couette.lmp.j2"])
def test_a_geometry_is_a_name_from_the_registry_never_a_path(name):
    # the template file comes from the geometry's name: only registered names are accepted
    with pytest.raises(params.ParamError, match="unknown geometry"):
        geometries.geometry_class(name)


def test_run_names_are_safe_directory_names():
    for cls in geometries.GEOMETRIES.values():
        name = cls.parse({}).name(extra=("tangential",))
        assert "/" not in name and ".." not in name and name.replace("_", "").replace(".", "").isalnum()


def test_a_launcher_from_the_command_line_reaches_granflow_as_one_argument(tmp_path, snakemake):
    # the simulate rule's MPI launcher is a resource that anyone may set: pasted into its shell
    # command between quotes, a quote in it would end them and run what follows
    marker = tmp_path / "marker"
    config = dict(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()), profile="smoke")
    packing = next(iter(study.packings(study.runs(config))))
    target = f"results/smoke/packings/{packing}/run.json"
    out = subprocess.run(snakemake + ["-j1", "--config", "profile=smoke", "--set-resources",
                                      f"simulate:mpi=mpiexec'; touch {marker}; echo '", "--", target],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert (tmp_path / target).exists()
    assert not marker.exists()


def test_every_shell_command_keeps_each_path_resource_and_setting_one_argument(tmp_path, snakemake):
    # a quote planted in the interpreter's path (every rule's params.python) and in each resource
    # that reaches a command line: each printed command must still split into the words meant
    venv = tmp_path / "it's \"q\""
    (venv / "bin").mkdir(parents=True)
    python = venv / "bin" / "python"
    python.symlink_to(Path(sys.executable).resolve())
    (venv / "lib").symlink_to(Path(sys.prefix) / "lib")
    cfg = Path(sys.prefix) / "pyvenv.cfg"
    (venv / "pyvenv.cfg").write_text(cfg.read_text() if cfg.exists() else
                                     f"home = {Path(sys.executable).resolve().parent}\n"
                                     "include-system-site-packages = true\n")
    out = subprocess.run([str(python)] + snakemake[1:] + ["-n", "-p", "--config", "profile=smoke", "--set-resources",
                                                          "simulate:mpi=mpi'exec", "simulate:tasks=1'2"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    commands, rule = {}, None
    for line in out.stdout.splitlines():
        if m := re.fullmatch(r"\s*(?:local)?rule (\w+):", line):
            rule = m.group(1)
        elif line.startswith("Shell command: ") and line != "Shell command: None":  # None: a run: block
            commands.setdefault(rule, []).append(shlex.split(line[len("Shell command: "):]))
    # every rule with a shell command, whatever its geometry (analyze_GEOMETRY)
    shells = sum(f.read_text().count("    shell:") for f in [*ROOT.glob("workflow/rules/*.smk"),
                                                            *ROOT.glob("granflow_wf/geometries/*/rules.smk")])
    kinds = {re.sub(r"^analyze_\w+", "analyze", r) for r in commands}
    assert kinds == {"render", "render_validation", "simulate", "simulate_validation", "analyze", "collision"}
    assert len(kinds) == shells
    for rule, argvs in commands.items():
        for argv in argvs:
            assert argv[0] == str(python), (rule, argv)
            assert argv[-3] == ">" and argv[-1] == "2>&1", (rule, argv)
            if rule == "simulate":
                assert argv[argv.index("--ranks") + 1] == "1'2" and argv[argv.index("--mpi") + 1] == "mpi'exec"
            if rule.startswith("render"):
                assert argv[argv.index("--out") + 1].endswith("/" + Path(argv[-2]).stem), (rule, argv)
    # a run from a shared packing names it as one word
    packed = [a for a in commands["simulate"] if "--packing" in a]
    assert packed and all(a[a.index("--packing") + 1].count("/packings/") == 1 for a in packed)

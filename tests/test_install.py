"""A plain, non-editable install works outside the repository: the package's wheel alone (its
templates, the config's schema, every geometry's folder) renders, runs and analyses a run of
every geometry that has an analysis, at the smoke profile's size.

The wheel is unpacked beside the installed dependencies and run with ``python -S``, so that
neither the editable install of this checkout nor the working directory can lend it a file.
CI also installs it for real into a fresh venv (.ci/run)."""
import json
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
import yaml

from granflow_wf import study

ROOT = Path(__file__).resolve().parent.parent
def _smoke_cells() -> dict[str, list[str]]:
    """The first run of each geometry of the smoke profile that has an analysis, as --set
    arguments: every kind of geometry there is, at the smoke profile's size."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    config["profile"] = "smoke"
    cells = {}
    for p in study.runs(config).values():
        if p.OUTPUTS and p.geometry not in cells:
            cells[p.geometry] = [f"{k}={v}" for k, v in p.settings().items()]
    return cells


CELLS = _smoke_cells()


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The package's wheel, built from a copy of what it is made of (setuptools builds in the
    source tree) and unpacked into a directory of its own."""
    out = tmp_path_factory.mktemp("wheel")
    source = out / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    shutil.copytree(ROOT / "granflow_wf", source / "granflow_wf", ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(source)],
                   check=True, capture_output=True)
    site = out / "site"
    with zipfile.ZipFile(next(out.glob("granflow_wf-*.whl"))) as wheel:
        wheel.extractall(site)
    return site


def granflow(site: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """``granflow ARGS`` from the unpacked wheel, with the dependencies of this venv and nothing
    else: no .pth file (the editable install's finder) is read under -S."""
    boot = (f"import sys; sys.path[:0] = [{str(site)!r}, {sysconfig.get_paths()['purelib']!r}]; "
            "from granflow_wf import cli; sys.exit(cli.main(sys.argv[1:]))")
    return subprocess.run([sys.executable, "-S", "-c", boot, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def test_the_wheel_holds_the_templates_schema_and_rules(installed):
    package = installed / "granflow_wf"
    assert (package / "config.schema.yaml").exists() and (package / "templates" / "base.lmp.j2").exists()
    for folder in (package / "geometries").iterdir():
        if folder.is_dir() and (folder / "params.py").exists():
            assert (folder / "deck.lmp.j2").exists(), folder.name


@pytest.mark.parametrize("geometry", list(CELLS))
def test_an_installed_granflow_renders_runs_and_analyses_outside_the_checkout(installed, tmp_path, geometry):
    out = tmp_path / "run"
    settings = [f"--set={s}" for s in CELLS[geometry]]
    done = granflow(installed, tmp_path, "render", geometry, *settings, "--out", str(out))
    assert done.returncode == 0, done.stderr
    # the package that rendered it is the wheel's, not this checkout's: it knows no git revision
    assert json.loads((out / "params.json").read_text())["versions"]["git"] == "unknown"
    for command in (["run", str(out), "--quiet"], ["analyze", str(out)]):
        done = granflow(installed, tmp_path, *command)
        assert done.returncode == 0, done.stderr
    assert (out / study.geometry_class(geometry).OUTPUTS["summary"]).exists()

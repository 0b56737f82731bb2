"""The shape of the package: a geometry is one folder, and nothing else names it.

- The platform (every module of granflow_wf outside ``geometries/`` and ``studies/``, and the
  workflow's generic rules) names no geometry: no import of a geometry's folder, no string that
  is a geometry's name. The studies cut across named geometries, so they may.
- A geometry that no study reads (the worked examples of docs/extending.md) is named only in its
  own folder, its own test, the config and the docs: counted over the files git would commit,
  untracked ones included, so that a new geometry's test fails before ``git add`` too.
- The layers of pyproject.toml's import-linter contracts hold, and ruff passes.
"""
import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from granflow_wf.geometries import GEOMETRIES

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "granflow_wf"
#: the workflow's rules that every geometry shares
GENERIC_RULES = ["Snakefile", "workflow/rules/common.smk", "workflow/rules/simulate.smk", "workflow/rules/analyze.smk"]


def _project_files() -> list[str]:
    """Every file git would commit: tracked, and untracked unless ignored."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout.split()
    return [f for f in out if (ROOT / f).is_file()]


def _platform_modules() -> list[Path]:
    inside = [PACKAGE / "geometries", PACKAGE / "studies"]
    return [f for f in PACKAGE.rglob("*.py") if not any(d in f.parents for d in inside)]


def _strings_and_imports(path: Path) -> tuple[set[str], set[str]]:
    """The string constants of a module that are not docstrings, and the modules it imports."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
               and id(n) not in docstrings}
    imports = set()
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom):
            imports.add("." * n.level + (n.module or ""))
            imports.update(f"{'.' * n.level}{n.module or ''}.{a.name}" for a in n.names)
        elif isinstance(n, ast.Import):
            imports.update(a.name for a in n.names)
    return strings, imports


@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_the_platform_names_no_geometry(name):
    folder = GEOMETRIES[name].folder()
    for path in _platform_modules():
        strings, imports = _strings_and_imports(path)
        assert name not in strings, f"{path.relative_to(ROOT)} names the {name} geometry"
        assert not any(re.search(rf"geometries\.{folder}(\.|$)", i) for i in imports), \
            f"{path.relative_to(ROOT)} imports the {name} geometry's folder"
    for rules in GENERIC_RULES:
        assert not re.search(rf"\b{name}\b", (ROOT / rules).read_text(), re.I), f"{rules} names the {name} geometry"


def _read_by_a_study(name: str) -> bool:
    """Whether a study imports the geometry's folder, or a study's rules name it."""
    folder = GEOMETRIES[name].folder()
    studies = [_strings_and_imports(f)[1] for f in (PACKAGE / "studies").glob("*.py")]
    rules = [f for f in (ROOT / "workflow" / "rules").glob("*.smk") if str(f.relative_to(ROOT)) not in GENERIC_RULES]
    return (any(re.search(rf"geometries\.{folder}(\.|$)", i) for imports in studies for i in imports)
            or any(re.search(rf"\b{name}\b", f.read_text()) for f in rules))


#: the geometries that no study reads (the worked examples of docs/extending.md): named nowhere but
#: in their own files, the config and the docs
EXAMPLES = [name for name in GEOMETRIES if not _read_by_a_study(name)]


def test_the_worked_examples_are_examples():
    # the check below has geometries to check
    assert EXAMPLES


@pytest.mark.parametrize("name", EXAMPLES)
def test_an_example_geometry_lives_in_its_own_folder(name):
    folder = f"granflow_wf/geometries/{GEOMETRIES[name].folder()}/"
    allowed = ("config/", "docs/", "README.md", folder, f"tests/test_{name}.py")
    naming = [f for f in _project_files() if re.search(rf"\b{name}\b", (ROOT / f).read_text(errors="replace"), re.I)]
    assert any(f.startswith(folder) for f in naming), "the test sees the geometry's own folder"
    assert [f for f in naming if not f.startswith(allowed)] == []


def test_the_own_files_check_sees_untracked_files(tmp_path):
    # a file that is not yet added to git still counts: planted, it is seen; removed, it is gone
    planted = ROOT / "granflow_wf" / f"_untracked_probe_{tmp_path.name}.py"
    planted.write_text("# probe\n")
    try:
        assert str(planted.relative_to(ROOT)) in _project_files()
    finally:
        planted.unlink()
    assert str(planted.relative_to(ROOT)) not in _project_files()


def test_the_layers_hold():
    # pyproject.toml's import-linter contracts: imports only go down the layers
    out = subprocess.run([str(Path(sys.executable).parent / "lint-imports"), "--no-cache"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_ruff_passes():
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "."], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr

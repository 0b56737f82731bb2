# The software of every rule: this project and its pinned dependencies (pyproject.toml).
# Used with `snakemake --sdm conda`; the README's commands install the same into .venv.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..

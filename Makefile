# Two commands do all of the set-up: `make study` and `make test` each install LIGGGHTS when it
# is missing, create .venv when it is missing, install the project into it (idempotent), then
# run the study or the tests.
VENV   ?= .venv
PYTHON ?= python3
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.granflow-installed

.PHONY: study beyond smoke test test-slow install liggghts

# LIGGGHTS 3.8, the second engine, from Debian's packages (it has no PyPI wheel); sudo unless root
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

liggghts:
	@command -v liggghts >/dev/null || { $(SUDO) apt-get update -qq && \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts; }

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	# a plain `import lammps` in the venv finds the MPI library (engine.install_preload)
	$(BIN)/python -c "from granflow_wf import engine; engine.install_preload()"
	touch $(STAMP)

install: liggghts $(STAMP)

## the whole study on both cores
study: liggghts $(STAMP)
	$(BIN)/snakemake -j2

## beyond the paper: the side studies (walls, polydispersity) and the MPI check
beyond: liggghts $(STAMP)
	$(BIN)/snakemake -j2 beyond

## the same DAG on tiny cells, the paper's study and beyond it, in minutes
smoke: liggghts $(STAMP)
	$(BIN)/snakemake -j2 --config profile=smoke -- all beyond

## the test suite on both cores, a test file to a worker (its module fixtures are computed once);
## the long validation runs are in the study (snakemake validation) and in test-slow
test: liggghts $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile --durations=20

## the slow statistical cross-checks (the reference DEM against LAMMPS and LIGGGHTS in a small cell)
test-slow: liggghts $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile -m slow --durations=20

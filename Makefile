# Two commands do all of the set-up: `make study` and `make test` each create .venv when it is
# missing, install the project into it (idempotent), then run the study or the tests.
VENV   ?= .venv
PYTHON ?= python3
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.granflow-installed

.PHONY: study smoke test install

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

## the whole study on both cores
study: $(STAMP)
	$(BIN)/snakemake -j2

## the same DAG on tiny cells, in about a minute
smoke: $(STAMP)
	$(BIN)/snakemake -j2 --config profile=smoke

## the test suite; the long validation runs are in the study (snakemake validation)
test: $(STAMP)
	$(BIN)/python -m pytest

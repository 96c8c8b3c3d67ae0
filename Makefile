# Every target sets itself up: it creates .venv when missing and installs the package into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test reproduce bench docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,fast,distributed,docs,robust,web,webtest]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	OPENBLAS_NUM_THREADS=1 $(BIN)/pytest -q

reproduce: $(STAMP)
	$(BIN)/smithpred reproduce

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# HTML documentation (mathematics and API reference) in docs/_build/html; warnings are errors
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

clean:
	rm -rf $(VENV) build dist report .pytest_cache docs/_build docs/api

# Long fuzz run (tests/fuzz): FUZZ_EXAMPLES arm files and API calls; every outcome is logged and
# the counts (tracebacks, hangs, partial writes, untyped errors) printed at the end.
.PHONY: fuzz
FUZZ_EXAMPLES ?= 2000
fuzz: $(STAMP)
	rm -f $(VENV)/fuzz.log
	SMITHPRED_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) SMITHPRED_FUZZ_LOG=$(VENV)/fuzz.log \
		$(BIN)/pytest -q -p no:cacheprovider tests/fuzz
	$(BIN)/python -m tests.fuzz.summary $(VENV)/fuzz.log

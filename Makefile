# Two entry points for a fresh machine: `make reproduce` and `make test` (see README).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: reproduce test fuzz mutants clean-cache lint bench bench-quick clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,bench]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/auvsmc reproduce --out results --force

test: $(STAMP)
	$(BIN)/python -m pytest

# The fuzz tests with Hypothesis's "fuzz" profile (many more examples; tests/conftest.py).
fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=fuzz $(BIN)/python -m pytest -p no:cacheprovider -q tests/test_fuzz_documents.py tests/test_law_formulas.py

# Mutation score of the math modules (cosmic-ray; slow, not part of CI). See tests/MUTANTS.md.
# E.g. make mutants MUTANTS_ARGS="laws surfaces --sample 150 --work .mutants"
mutants: $(STAMP)
	$(BIN)/python tests/mutants.py $(MUTANTS_ARGS)

# The compiled code of test runs (tests/conftest.py keys it by a hash of the sources).
clean-cache:
	rm -rf .numba-cache
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/lint-imports

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_engine.py
	$(BIN)/python benchmarks/bench_study.py

bench-quick: $(STAMP)
	$(BIN)/python benchmarks/bench_engine.py --quick
	$(BIN)/python benchmarks/bench_study.py --quick

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache .numba-cache

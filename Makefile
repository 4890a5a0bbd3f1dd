# Two entry points for a fresh machine: `make reproduce` and `make test` (see README).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs
DOCS_OUT := docs/_build/html

.PHONY: reproduce test test-baseline test-min lock golden-update fuzz mutants clean-cache lint bench bench-quick tune-fronts docs docs-screenshot clean

# The pinned versions of every dependency (requirements/lock.txt, `make lock`): the paper's
# numbers and the test results come from known versions. uv, bootstrapped into the venv with
# pip, installs them; `pip install auvsmc` keeps pyproject.toml's ranges.
LOCK := requirements/lock.txt
UV := $(BIN)/uv
INSTALL = $(UV) pip install --quiet --python $(BIN)/python --constraint $(LOCK)

$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet "uv>=0.5"
	$(INSTALL) -e ".[dev,bench]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/auvsmc reproduce --out results --force

# The suite on up to 4 processes (pytest-xdist; 2 on a 2-core machine: about 2.5 min instead of 5);
# `pytest tests/test_x.py` alone runs in one process.
test: $(STAMP)
	$(BIN)/python -m pytest -n auto --maxprocesses 4

# The golden, fidelity and determinism tests again with numpy's SIMD dispatch forced to its
# baseline kernels (every group tests/cpu_dispatch.py finds in use) and numba compiling for a
# generic CPU: what a machine with another SIMD path computes. Its own numba cache directory.
BASELINE_TESTS := tests/test_golden.py tests/test_closed_loop.py tests/test_reproduce.py \
	tests/test_claim_verdicts.py tests/test_batch.py tests/test_study.py
test-baseline: $(STAMP)
	NPY_DISABLE_CPU_FEATURES="$$($(BIN)/python tests/cpu_dispatch.py)" NUMBA_CPU_NAME=generic \
		$(BIN)/python -m pytest -p no:cacheprovider -q $(BASELINE_TESTS)

# The test suite on the lowest versions pyproject.toml allows (uv's lowest-direct resolution:
# every direct dependency at its lower bound, the others at their newest), in a venv of its
# own. Old releases warn about their newer dependencies (matplotlib 3.9 about pyparsing's
# renamed functions): those DeprecationWarnings are not errors here, every other warning is.
MIN_VENV := .venv-min
test-min:
	$(PYTHON) -m venv $(MIN_VENV)
	$(MIN_VENV)/bin/python -m pip install --quiet "uv>=0.5"
	$(MIN_VENV)/bin/uv pip install --quiet --python $(MIN_VENV)/bin/python \
		--resolution lowest-direct -e ".[test]"
	$(MIN_VENV)/bin/python -m pytest -p no:cacheprovider -q -W ignore::DeprecationWarning

# Rewrite the lock from pyproject.toml's ranges (the newest versions that satisfy them, for
# every Python the project supports); commit it with the versions that changed.
lock: $(STAMP)
	$(UV) pip compile pyproject.toml --universal --python-version 3.11 --quiet \
		--extra dev --extra bench --extra docs --extra test --output-file $(LOCK)

# Rewrite the paper runs' reference values (tests/data/golden.json) after a change that is
# meant to move them; say why in the commit message.
golden-update: $(STAMP)
	$(BIN)/python tests/golden.py --update

# The fuzz tests with Hypothesis's "fuzz" profile (many more examples; tests/conftest.py).
fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=fuzz $(BIN)/python -m pytest -p no:cacheprovider -q tests/test_fuzz_documents.py tests/test_fuzz_cli.py tests/test_law_formulas.py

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
	$(BIN)/python benchmarks/bench_torpedo.py

bench-quick: $(STAMP)
	$(BIN)/python benchmarks/bench_engine.py --quick
	$(BIN)/python benchmarks/bench_study.py --quick

# The README's "At their best gains": each law tuned from examples/tune_<law>.toml into
# tune-<law>/, the holdout fronts overlaid (docs/tune_fronts.png and .md), then the weighted
# BLC (tune-blc-weighted/). About 10 minutes on 2 cores.
TUNED_LAWS := asmc blc bartoszewicz-1 bartoszewicz-2 super-twisting
tune-fronts: $(STAMP)
	for law in $(TUNED_LAWS); do \
	  $(BIN)/auvsmc tune examples/tune_$$law.toml --out tune-$$law --workers 2 --force || exit 1; \
	done
	$(BIN)/auvsmc tune-compare $(addprefix tune-,$(TUNED_LAWS)) --out docs/tune_fronts.png --levels 6 --force
	$(BIN)/auvsmc tune examples/tune_blc_weighted.toml --out tune-blc-weighted --workers 2 --force

$(DOCS_STAMP): $(STAMP)
	$(INSTALL) -e ".[dev,bench,docs]"
	touch $(DOCS_STAMP)

# The documentation site (warnings are errors, every reference resolved), then the check that
# every local link and image of the built pages exists. Sphinx reads on every core (-j auto);
# docs/gallery is kept between builds, so that sphinx-gallery runs only the examples whose
# source changed (its .md5 files): `make clean` or `rm -rf docs/gallery` runs them all again.
docs: $(DOCS_STAMP)
	rm -rf $(DOCS_OUT) docs/reference/generated
	MPLBACKEND=Agg $(BIN)/sphinx-build -j auto -W --keep-going -n -q -b html docs $(DOCS_OUT)
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/test_docs.py --built-site -k link

# Headless Chromium screenshots of the home page and of a gallery page (Debian: apt-get install chromium).
SCREENSHOTS := docs/_build/screenshots
CHROMIUM := chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
	--disable-background-networking --disable-component-update --disable-sync \
	--hide-scrollbars --window-size=1280,1600
docs-screenshot:
	test -f $(DOCS_OUT)/index.html || $(MAKE) docs
	mkdir -p $(SCREENSHOTS)
	$(CHROMIUM) --user-data-dir=$$(mktemp -d) --screenshot=$(SCREENSHOTS)/home.png \
		file://$(CURDIR)/$(DOCS_OUT)/index.html
	$(CHROMIUM) --user-data-dir=$$(mktemp -d) --screenshot=$(SCREENSHOTS)/gallery.png \
		file://$(CURDIR)/$(DOCS_OUT)/gallery/plot_01_first_simulation.html
	@echo "screenshots in $(SCREENSHOTS): home.png, gallery.png"

clean:
	rm -rf $(VENV) $(MIN_VENV) results .pytest_cache .mypy_cache .ruff_cache .numba-cache docs/_build \
		docs/gallery docs/reference/generated docs/sg_execution_times.rst

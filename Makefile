# Two entry points for a fresh machine: `make reproduce` and `make test` (see README).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs
DOCS_OUT := docs/_build/html

.PHONY: reproduce test fuzz mutants clean-cache lint bench bench-quick tune-fronts docs docs-screenshot clean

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
	$(BIN)/auvsmc tune-compare $(addprefix tune-,$(TUNED_LAWS)) --out docs/tune_fronts.png --levels 6
	$(BIN)/auvsmc tune examples/tune_blc_weighted.toml --out tune-blc-weighted --workers 2 --force

$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[dev,bench,docs]"
	touch $(DOCS_STAMP)

# The documentation site (warnings are errors, every reference resolved), then the check that
# every local link and image of the built pages exists.
docs: $(DOCS_STAMP)
	rm -rf $(DOCS_OUT) docs/reference/generated docs/gallery
	MPLBACKEND=Agg $(BIN)/sphinx-build -W --keep-going -n -q -b html docs $(DOCS_OUT)
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/test_docs.py -k link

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
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache .numba-cache docs/_build \
		docs/gallery docs/reference/generated docs/sg_execution_times.rst

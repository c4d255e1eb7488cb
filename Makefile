# Every target sets up its own virtual environment under the repository (.venv) on first use.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
CORE   := $(VENV)/.core-stamp
STORE  ?= results
QUICK  ?=

BENCH  := .venv-bench/.installed-stamp

.PHONY: install test lint format tables sota repro bench clean

# The harness and its dependencies (all that `make tables` needs), then the extras for tests, lint, Dask and
# the external optimizers (about half a minute more on a fresh clone).
# pip would byte-compile all of the dependencies' 3,400 modules, most of which the harness never imports
# (a third of the install's time); importing what `make tables` uses compiles just those, once, even where
# PYTHONDONTWRITEBYTECODE is set (as pip's compilation would).
$(CORE): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --no-compile -e .
	$(PY) -c "import sys; sys.dont_write_bytecode = False; import harness.cli, harness.report, \
		problems.cec2017, problems.uav, problems.uav_plots, mpl_toolkits.mplot3d, \
		matplotlib.backends.backend_agg, pandas.io.formats.csvs, pyarrow.parquet, pyarrow.pandas_compat; \
		harness.registry.available_optimizers()"
	touch $(CORE)

$(STAMP): $(CORE)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev,dask,external]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

# Runs experiments/repro.toml afresh and compares it with experiments/repro-expected.json (CI runs it).
repro: $(STAMP)
	$(PY) -m harness repro

# Regenerating the expected file is always this explicit step, never a side effect.
repro-update: $(STAMP)
	$(PY) -m harness repro --update

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .

# The study end to end: every paper spec is run (resuming what the store has) and rendered into reports/.
# QUICK=1: 3 runs at 3,000 evaluations each, in a store and a report folder of their own.
PAPER  := paper-cec2017 paper-uav
ifeq ($(QUICK),)
RUNARGS :=
OUTDIR  := $(STORE)
REPDIR  := reports
else
RUNARGS := --runs 3 --budget 3000
OUTDIR  := $(STORE)/quick
REPDIR  := reports/quick
endif

tables: $(CORE)
	@for s in $(PAPER); do \
		$(PY) -m harness run experiments/$$s.toml --store $(OUTDIR)/$$s.db $(RUNARGS) || exit 1; \
		$(PY) -m harness tables --store $(OUTDIR)/$$s.db --out $(REPDIR)/$$s --layout experiments/$$s.report.toml || exit 1; \
		$(PY) -m harness export --store $(OUTDIR)/$$s.db --format parquet --out $(REPDIR)/$$s/runs.parquet || exit 1; \
	done

# The state of the art beside the CEC 2017 competition's published runs (hours on 2 cores; resumable).
sota: $(STAMP)
	$(PY) -m harness run experiments/cec2017-sota.toml --store $(STORE)/cec2017-sota.db
	$(PY) -m harness import-published cec2017-competition --store $(STORE)/cec2017-sota.db
	$(PY) -m harness tables --store $(STORE)/cec2017-sota.db --out reports/cec2017-sota
	$(PY) experiments/published/against_published.py $(STORE)/cec2017-sota.db --label jso --entry jSO \
		--dims 10 30 --alpha 0.01 --out reports/cec2017-sota/jso-vs-published-jso.md

# mealpy 3.0.3 pins numpy <= 1.26, so comparisons against it get an environment of their own; the C++ peer
# minionpy 1.9.1 (numpy >= 1.21) shares it. The Makefile is a prerequisite so that an environment
# built before a peer was added here gets it.
$(BENCH): pyproject.toml Makefile
	python3 -m venv .venv-bench
	.venv-bench/bin/pip install --quiet --disable-pip-version-check "numpy<=1.26" "scipy<1.14" "pandas<2.3" \
		matplotlib tqdm threadpoolctl pyarrow opfunu==1.0.4 mealpy==3.0.3 minionpy==1.9.1
	.venv-bench/bin/pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $(BENCH)

bench: $(STAMP) $(BENCH)
	$(PY) benchmarks/cec_speed.py
	.venv-bench/bin/python benchmarks/fidelity_mealpy.py
	.venv-bench/bin/python benchmarks/peer_speed.py
	.venv-bench/bin/python benchmarks/lockstep_speed.py

clean:
	rm -rf $(VENV) .venv-bench build *.egg-info .pytest_cache .ruff_cache

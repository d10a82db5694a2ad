# granseg: two commands for a newcomer.
#   make all   - build .venv from environment.lock (if missing or stale), then run `snakemake -c2 all`
#   make test  - same set-up, then the test suite
#   make lock  - regenerate environment.lock from requirements.in (needs network access to PyPI)
# Options: CONFIG=config/test.yaml merges an override over config/config.yaml; CORES=N.
PYTHON ?= python3
VENV   := .venv
STAMP  := $(VENV)/.installed
CORES  ?= 2
CONFIG ?=
# `--configfile=FILE` (with "="): the option takes several files and would swallow the target.
SNAKEMAKE = $(VENV)/bin/snakemake --workflow-profile workflow/profiles/default -c$(CORES) \
	$(if $(CONFIG),--configfile=$(CONFIG))

# Threads: the explicit ADS kernels run one numba thread per Snakemake job (set in the
# Snakefile); workqueue avoids OpenMP spin barriers collapsing on shared 2-core machines.
export NUMBA_THREADING_LAYER ?= workqueue
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: all test lint report lock bench clean venv

all: $(STAMP)
	$(SNAKEMAKE) all

test: $(STAMP)
	$(VENV)/bin/python -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks workflow
	$(SNAKEMAKE) --lint

report: $(STAMP)
	$(SNAKEMAKE) --report results/report.zip all

bench: $(STAMP)
	$(VENV)/bin/python benchmarks/run.py

venv: $(STAMP)

# The stamp is older than a lock or pyproject when one changed: rebuild from scratch. pip
# installs the pinned uv (bootstrap.lock), uv the pinned environment: the same packages, with
# their bytecode, in a quarter of pip's time (23 s against 66 s with empty caches [measured]).
$(STAMP): environment.lock bootstrap.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --require-hashes --no-deps -r bootstrap.lock
	$(VENV)/bin/uv pip install --quiet --python $(VENV)/bin/python --require-hashes --no-deps \
	    --compile-bytecode -r environment.lock
	$(VENV)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

lock:
	$(PYTHON) -m venv .lockenv && .lockenv/bin/pip install --quiet uv
	.lockenv/bin/uv pip compile --generate-hashes --python-version 3.11 \
	    --python-platform x86_64-manylinux_2_28 requirements.in -o environment.lock
	echo "uv==$$(.lockenv/bin/uv --version | cut -d' ' -f2)" | .lockenv/bin/uv pip compile \
	    --generate-hashes --python-version 3.11 - -o bootstrap.lock
	rm -rf .lockenv

clean:
	rm -rf results results-test .snakemake

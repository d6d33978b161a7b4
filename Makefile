# Two entry points (see README): `make run` and `make test`. Both set everything up first.
# As root (CI, a fresh machine) the Debian packages the engines and the cluster tests need
# are installed with one apt-get: LIGGGHTS, YADE, and SLURM with munge and libpmix-dev
# (the `slurm` tests start a one-node cluster). Without them the pipeline refuses an engine
# that is missing before any job and the tests that need them skip, each saying how to
# install it; under CI (CI set) a missing one is an error.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
VENV ?= .venv
PY := $(VENV)/bin/python
export PATH := $(abspath $(VENV))/bin:$(PATH)
CORES ?= 2
APT_PACKAGES := liggghts yade slurm-wlm munge libpmix-dev

.PHONY: setup run test lint

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --upgrade --quiet pip
	$(PY) -m pip install --quiet -e '.[dev,slurm]'
	touch $@

setup: $(VENV)/.installed
	@missing=$$(for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done | xargs); \
	if [ -z "$$missing" ]; then echo "system packages installed: $(APT_PACKAGES)"; \
	elif [ "$$(id -u)" = 0 ]; then apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	else echo "not installed: $$missing (run: sudo apt-get update && sudo apt-get install -y $$missing)"; fi

run: setup
	snakemake --cores $(CORES) --report results/report.html --report-after-run

lint: setup
	ruff check . && ruff format --check .
	snakefmt --check Snakefile workflow/rules
	snakemake --lint

test: setup lint
	@if [ -n "$${CI:-}" ] && ! command -v liggghts >/dev/null; then \
		echo "CI must run the LIGGGHTS tests: apt-get update && apt-get install -y liggghts" >&2; \
		exit 1; fi
	@if [ -n "$${CI:-}" ] && ! command -v yade >/dev/null; then \
		echo "CI must run the YADE tests: apt-get update && apt-get install -y yade" >&2; \
		exit 1; fi
	status=0; $(PY) -m pytest || status=$$?; \
	if [ $$status -eq 5 ]; then echo "pytest collected no tests: failing" >&2; exit 1; fi; \
	exit $$status

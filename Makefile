# Two entry points (see README): `make run` and `make test`. Both set everything up first.
# As root (CI, a fresh machine) the Debian LIGGGHTS and YADE packages are installed with apt-get.
# Without it the pipeline stops before any job, and the LIGGGHTS tests skip, each saying
# how to install it; under CI a missing LIGGGHTS is an error.
# The same goes for SLURM and munge (Debian's slurm-wlm, munge and libpmix-dev, which the
# `slurm` tests start as a one-node cluster): installed as root, else the tests skip saying
# how to install them, and under CI they fail.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
VENV ?= .venv
PY := $(VENV)/bin/python
export PATH := $(abspath $(VENV))/bin:$(PATH)
CORES ?= 2
SLURM_PACKAGES := slurm-wlm munge libpmix-dev

.PHONY: setup run test lint

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --upgrade --quiet pip
	$(PY) -m pip install --quiet -e '.[dev,slurm]'
	touch $@

setup: $(VENV)/.installed
	@if command -v liggghts >/dev/null; then echo "liggghts: $$(command -v liggghts)"; \
	elif [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq liggghts; \
	else echo "liggghts not installed (run: sudo apt-get update && sudo apt-get install -y liggghts)"; fi
	@if command -v yade >/dev/null; then echo "yade: $$(command -v yade)"; \
	elif [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; \
	else echo "yade not installed (run: sudo apt-get update && sudo apt-get install -y yade)"; fi
	@if dpkg -s $(SLURM_PACKAGES) >/dev/null 2>&1; then echo "slurm: $$(command -v sbatch)"; \
	elif [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(SLURM_PACKAGES); \
	else echo "$(SLURM_PACKAGES) not installed (run: sudo apt-get update && sudo apt-get install -y $(SLURM_PACKAGES))"; fi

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

# The two commands a newcomer types: `make reproduce` and `make test`.
# Both create .venv/ on first use; later calls reuse it (the stamp file tracks pyproject.toml).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= all

.PHONY: reproduce test lint venv clean-results slurm-packages

venv: $(STAMP)

$(STAMP): pyproject.toml
	@# open3d's wheel links libusb-1.0 but does not ship it (Debian package libusb-1.0-0).
	@if ! ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0; then \
		echo "installing libusb-1.0-0 (needed by open3d)"; \
		(apt-get update -qq && apt-get install -y -qq libusb-1.0-0) || \
		{ echo "error: open3d needs the system library libusb-1.0-0; install it (apt-get install libusb-1.0-0)"; exit 1; }; \
	fi
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake --cores $(CORES)

# `snakemake --lint` runs inside the suite (tests/test_workflow_lint.py), which says which advice is declined.
lint: $(STAMP)
	$(BIN)/ruff check lerojd tests benchmarks

# The SLURM test (tests/test_slurm.py) starts a single-node cluster from Debian's packages: installed if missing.
slurm-packages:
	bash tests/slurm/setup.sh

test: $(STAMP) lint slurm-packages
	$(BIN)/pytest

clean-results:
	rm -rf results/data results/runs results/paper results/logs results/benchmarks results/code results/metrics.csv \
		results/runs.csv results/bootstrap* results/experiments.json results/report.html

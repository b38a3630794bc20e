# The two commands a newcomer types: `make reproduce` and `make test`.
# Both create .venv/ on first use; later calls reuse it (the stamp file tracks pyproject.toml).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= all

.PHONY: reproduce quick test lint venv clean-results slurm-packages

venv: $(STAMP)

$(STAMP): pyproject.toml
	@# open3d's wheel links libusb-1.0 but does not ship it (Debian package libusb-1.0-0).
	@if ! ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0; then \
		echo "installing libusb-1.0-0 (needed by open3d)"; \
		(apt-get update -qq && apt-get install -y -qq libusb-1.0-0) || \
		{ echo "error: open3d needs the system library libusb-1.0-0; install it (apt-get install libusb-1.0-0)"; exit 1; }; \
	fi
	@# Measured: a fresh install peaks at ~11 GB (wheels held while unpacking) and leaves .venv at ~7.2 GB.
	@free_gb=$$(df -Pk . | awk 'NR==2 {print int($$4 / 1048576)}'); \
	if [ "$$free_gb" -lt 11 ]; then \
		echo "warning: installing .venv needs about 11 GB free on the disk of $$(pwd); $$free_gb GB are free"; \
	fi
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@# --no-cache-dir: torch's CUDA wheels are ~3.5 GB; a cached copy beside the installed 7 GB can fill a small disk.
	@# pip's temporary files go to .venv/pip-tmp, on the disk checked above, not to a /tmp that may be small.
	mkdir -p $(VENV)/pip-tmp
	TMPDIR=$(CURDIR)/$(VENV)/pip-tmp $(BIN)/pip install --no-cache-dir --quiet -e '.[test]'
	rm -rf $(VENV)/pip-tmp
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake --cores $(CORES)

# The quick try (config/quick.yaml): the whole study in miniature, in its own working directory quick/, so that
# it never mixes with the default study's results/; then its report, quick/results/report.html.
QUICK := quick
quick: $(STAMP)
	$(BIN)/snakemake --cores $(CORES) --directory $(QUICK) --configfile $(CURDIR)/config/quick.yaml
	$(BIN)/snakemake --directory $(QUICK) --configfile $(CURDIR)/config/quick.yaml --report results/report.html

# `snakemake --lint` runs inside the suite (tests/workflow/test_lint.py), which says which advice is declined.
lint: $(STAMP)
	$(BIN)/ruff check lerojd tests benchmarks

# The SLURM test (tests/workflow/test_slurm.py) starts a single-node cluster from Debian's packages: installed if missing.
slurm-packages:
	bash tests/support/slurm/setup.sh

test: $(STAMP) lint slurm-packages
	$(BIN)/pytest

clean-results:
	rm -rf results/data results/runs results/paper results/logs results/benchmarks results/code results/metrics.csv \
		results/runs.csv results/bootstrap* results/experiments.json results/report.html

# kinesthetic-touch — every command sets up .venv from environment.txt first (idempotent).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PIP    := $(BIN)/python -m pip --quiet --disable-pip-version-check
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
PAPERMILL := $(BIN)/papermill -k python3 --cwd . --execution-timeout 1800 --no-progress-bar
DATASET    = -p raw_dir data/raw/$(1) -p processed_dir data/processed/$(1) -p figures_dir figures/$(1)
# pytest workers (pytest-xdist; "logical" = one per CPU thread) and notebooks run side by side by `make reproduce`
WORKERS ?= logical
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
# one BLAS thread per process: the parallel workers already fill the cores
SERIAL_BLAS := OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root)

.PHONY: setup test reproduce notebooks data lab bench clean

setup: $(STAMP)

# environment.txt is the complete lock: installed as is, then the package itself (editable, no deps)
$(STAMP): environment.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --no-compile -r environment.txt
	$(PIP) install --no-compile --no-deps -e .
	touch $(STAMP)

## test: library unit tests, papermill tests, nbval over the committed notebooks (smoke mode), JupyterLab in
## headless Chromium; test files spread over the CPUs (a notebook's cells stay on one worker, in order)
test: setup
	KINESTHETIC_SMOKE=1 MPLBACKEND=Agg $(SERIAL_BLAS) $(BIN)/python -m pytest -n $(WORKERS) --dist loadfile \
	    --durations=15 -rfEs --nbval-lax --nbval-current-env --nbval-cell-timeout=600 -q tests notebooks

## reproduce: run every notebook on the shipped datasets → figures/ and data/processed/ (runs/ keeps the
## executed copies); independent notebooks run side by side ($(JOBS) at a time), each prints its wall time
# the longest chains first, so that the two slots finish together
FIRST := run-04_ch6_multilink run-05_ch6_multilink run-02_firm_touch_force_control
RUNS  := $(FIRST) $(filter-out $(FIRST),$(NOTEBOOKS:notebooks/%.ipynb=run-%)) run-01_ch4_harvard_ssa

reproduce: setup
	@mkdir -p runs
	@$(MAKE) --no-print-directory -j$(JOBS) $(RUNS)

# notebook 05 tunes the models that notebook 04 writes into the same processed_dir
run-05_root_locus_tuning: run-04_arx_identification
run-05_ch6_multilink: run-04_ch6_multilink

run-%: NB = $*
run-%:
	@mkdir -p runs; s=$$(date +%s); $(SERIAL_BLAS) $(PAPERMILL) notebooks/$(NB).ipynb runs/$*.ipynb $(ARGS) \
	    && echo "reproduce: $* done in $$(( $$(date +%s) - s )) s"

# the same notebooks on the other shipped datasets (the chain a user runs on their own finger)
run-01_ch4_harvard_ssa: NB = 01_static_fits_lyapunov
run-01_ch4_harvard_ssa: ARGS = $(call DATASET,ch4_harvard_ssa)
run-04_ch6_multilink: NB = 04_arx_identification
run-04_ch6_multilink: ARGS = $(call DATASET,ch6_multilink) -p paper_model none
run-05_ch6_multilink: NB = 05_root_locus_tuning
run-05_ch6_multilink: ARGS = $(call DATASET,ch6_multilink)

## notebooks: re-execute the committed notebooks in place (outputs of one clean top-to-bottom run)
notebooks: setup
	for nb in $(NOTEBOOKS); do \
	    $(BIN)/jupyter nbconvert --to notebook --execute --inplace \
	        --ExecutePreprocessor.record_timing=False --ExecutePreprocessor.kernel_name=python3 \
	        --ExecutePreprocessor.timeout=1800 $$nb || exit 1; \
	done

## data: regenerate the simulated datasets under data/raw/ (byte-identical to the committed ones)
data: setup
	$(BIN)/python -m kinesthetic.virtual_lab

## lab: JupyterLab on the repository (--allow-root only when the user is root, as on CI and containers)
lab: setup
	$(BIN)/jupyter lab --notebook-dir=. $(ALLOW_ROOT)

bench: setup
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf runs .pytest_cache

# kinesthetic-touch — every command sets up .venv from environment.txt first (idempotent).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
PAPERMILL := $(BIN)/papermill -k python3 --cwd . --execution-timeout 1800
DATASET    = -p raw_dir data/raw/$(1) -p processed_dir data/processed/$(1) -p figures_dir figures/$(1)

.PHONY: setup test reproduce notebooks data lab bench clean

setup: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r environment.txt
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

## test: library unit tests, papermill tests, nbval over the committed notebooks (smoke mode)
test: setup
	KINESTHETIC_SMOKE=1 MPLBACKEND=Agg $(BIN)/python -m pytest --nbval-lax --nbval-current-env \
	    --nbval-cell-timeout=600 -q tests notebooks

## reproduce: run every notebook on the shipped datasets → figures/ and data/processed/ (runs/ keeps the executed copies)
reproduce: setup
	mkdir -p runs
	for nb in $(NOTEBOOKS); do \
	    $(PAPERMILL) $$nb runs/$$(basename $$nb) || exit 1; \
	done
	# the same notebooks on the other shipped datasets (the chain a user runs on their own finger)
	$(PAPERMILL) notebooks/01_static_fits_lyapunov.ipynb runs/01_ch4_harvard_ssa.ipynb $(call DATASET,ch4_harvard_ssa)
	$(PAPERMILL) notebooks/04_arx_identification.ipynb runs/04_ch6_multilink.ipynb $(call DATASET,ch6_multilink) -p paper_model none
	$(PAPERMILL) notebooks/05_root_locus_tuning.ipynb runs/05_ch6_multilink.ipynb $(call DATASET,ch6_multilink)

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

lab: setup
	$(BIN)/jupyter lab --notebook-dir=.

bench: setup
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf runs .pytest_cache

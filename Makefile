# kinesthetic-touch — every command sets up .venv from environment.txt first (idempotent).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# the installer (PyPI package uv), pinned like environment.txt
UV_VERSION := 0.13.15
PIP    := $(BIN)/python -m pip --quiet --disable-pip-version-check
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
# pytest workers (pytest-xdist; "logical" = one per CPU thread) and notebooks run side by side by `make reproduce`
WORKERS ?= logical
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
# one BLAS thread per process: the parallel workers already fill the cores
SERIAL_BLAS := OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
unexport PYTHONDONTWRITEBYTECODE
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root)

.PHONY: setup test reproduce ledger notebooks data lab bench clean

setup: $(STAMP)

# environment.txt is the complete lock, installed as is by uv (from PyPI; it downloads in parallel,
# which pip does not), then the package itself (editable, no deps). No bytecode is compiled here:
# recipes unexport PYTHONDONTWRITEBYTECODE (set on CI machines), so each module's bytecode is written
# at its first import and read by every later kernel and worker; compiling all of .venv up front
# cost more than the modules the tests import.
$(STAMP): environment.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install uv==$(UV_VERSION)
	$(BIN)/uv pip install --quiet --python $(BIN)/python -r environment.txt
	$(BIN)/uv pip install --quiet --python $(BIN)/python --no-deps -e .
	touch $(STAMP)

## test: ruff (check, format --check), then library unit tests, papermill tests, nbval over the committed notebooks (smoke mode), JupyterLab in
## headless Chromium; test files spread over the CPUs (conftest.py groups each file on one worker, in order)
test: setup
	$(BIN)/ruff check
	$(BIN)/ruff format --check
	KINESTHETIC_SMOKE=1 MPLBACKEND=Agg $(SERIAL_BLAS) $(BIN)/python -m pytest -n $(WORKERS) \
	    --dist loadgroup --no-loadscope-reorder --durations=15 -rfEs --nbval-lax --nbval-cell-timeout=600 -q tests notebooks

## reproduce: the command a user runs on a finger (python -m kinesthetic run), over each shipped dataset →
## runs/<dataset>/ (summary.md, manifest.json, processed/, figures/, notebooks/); $(JOBS) datasets at a time,
## the longest first. ch6_free_errors, ch7_contact and ch7_maps come in as the notebooks' "auto" secondary datasets.
## Order: longest first (each dataset's time is printed by its reproduce-% line): make -j2 starts
## them in this order, so that its two queues end together.
## The datasets' notebooks run in warm kernels: forked from one server that has imported the
## scientific stack (lib/kinesthetic/run/warm_kernel.py, as in `make test` and `python -m kinesthetic run`).
WARM_KERNEL := lib/kinesthetic/run/warm_kernel.py
REPRODUCE := ch6_multilink realistic_finger ch7_free_motion ch7_soft_finger ch4_harvard_ssa \
             ch5_fingers ch5_closed_loop
ARGS_realistic_finger := -p resample_jitter 0.1 -p offsets linear

reproduce: setup
	@mkdir -p runs
	@$(SERIAL_BLAS) $(BIN)/python $(WARM_KERNEL) --with \
	    $(MAKE) --no-print-directory -j$(JOBS) $(REPRODUCE:%=reproduce-%)
	@$(BIN)/python -m kinesthetic ledger $(REPRODUCE:%=runs/%) --csv data/processed/ledger.csv

reproduce-%:
	@s=$$(date +%s); $(SERIAL_BLAS) $(BIN)/python -m kinesthetic run data/raw/$* --out runs/$* --no-progress \
	    $(ARGS_$*) > runs/$*.log 2>&1 || { cat runs/$*.log; exit 1; }; \
	    echo "reproduce: $* done in $$(( $$(date +%s) - s )) s → runs/$*/summary.md"

## ledger: LEDGER.md from the committed notebooks' closing tables (tests/test_ledger.py checks it is current)
ledger: setup
	$(BIN)/python -m kinesthetic ledger --md LEDGER.md

## notebooks: re-execute the committed notebooks in place (outputs of one clean top-to-bottom run)
notebooks: setup
	for nb in $(NOTEBOOKS); do \
	    $(BIN)/jupyter nbconvert --to notebook --execute --inplace \
	        --ExecutePreprocessor.record_timing=False --ExecutePreprocessor.kernel_name=python3 \
	        --ExecutePreprocessor.timeout=1800 $$nb || exit 1; \
	done

## data: regenerate the simulated datasets under data/raw/ (byte-identical to the committed ones)
data: setup
	$(BIN)/python -m kinesthetic.sim.virtual_lab

## lab: JupyterLab on the repository (--allow-root only when the user is root, as on CI and containers)
lab: setup
	$(BIN)/jupyter lab --notebook-dir=. $(ALLOW_ROOT)

bench: setup
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf runs .pytest_cache

"""pytest configuration shared by the unit tests and nbval."""

import functools
import os
import shutil
import tempfile

import papermill
import pytest

from kinesthetic import style
from kinesthetic.run import warm_kernel

# The tests read an executed notebook only once it has finished: papermill need not rewrite it at
# every cell's start and end (1–3 s CPU per execution). It still writes it at the end and when a
# cell fails. The run command asks for the per-cell saves explicitly, so it is unaffected.
papermill.execute_notebook = functools.partial(
    papermill.execute_notebook, request_save_on_cell_execute=False
)

# Every kernel the tests start (papermill, nbval, the run and batch commands, JupyterLab) is forked
# from one server that has already imported numpy, scipy, pandas, matplotlib and python-control
# (kinesthetic.run.warm_kernel; benchmarks/bench_kernels.py prints the saving).
# KINESTHETIC_WARM_KERNELS=0 gives every notebook a fresh kernel instead.


def pytest_configure(config):
    os.environ[style.UNDRAWN_ENV] = "undrawn"  # figures of the tests' own executions: not drawn
    # the controller starts the server; xdist workers, and the processes they start, inherit it
    if hasattr(config, "workerinput") or os.environ.get(warm_kernel.SERVER_ENV) == "0":
        return
    config.warm_kernels_dir = tempfile.mkdtemp(prefix="kinesthetic-kernels-")
    config.warm_kernels, env = warm_kernel.start_server(config.warm_kernels_dir)
    os.environ.update(env)


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """nbval's runs of the committed notebooks draw every figure (smoke drafts,
    kinesthetic.style); the other tests' notebook executions only build theirs. nbval starts a
    notebook's kernel in the set-up of its first cell, which follows this hook."""
    if item.nodeid.startswith("notebooks/"):
        os.environ.pop(style.UNDRAWN_ENV, None)
    else:
        os.environ[style.UNDRAWN_ENV] = "undrawn"


def pytest_unconfigure(config):
    if getattr(config, "warm_kernels", None) is not None:
        warm_kernel.stop_server(config.warm_kernels)
        shutil.rmtree(config.warm_kernels_dir, ignore_errors=True)


# notebook 05 tunes the models notebook 04 writes into the same processed_dir: one worker, in order
CHAINED_NOTEBOOKS = ("04_arx_identification.ipynb", "05_root_locus_tuning.ipynb")

# xdist groups that take longest, longest first (their summed `--durations=0` seconds, which
# `make test` prints the head of): they are handed out first, so that the last group to finish is
# a short one (longest processing time first; `make test` passes --no-loadscope-reorder so the
# queue follows this order). A group not listed keeps its collection order after these. The order
# changes speed only, never results.
LONGEST_FIRST = (
    "test_lab_browser.py",
    "test_any_finger.py",  # the run command on a falling finger and its mirror
    "test_run_command.py",  # the chain 01→04→05→03→06→07 on a generated finger
    "chain_04_05",  # nbval 04 + 05
    "test_nb05_papermill.py",
    "test_nb02_nb03_papermill.py",
    "test_nb06_papermill.py",
    "test_batch.py",
    "test_tuning.py",
    "test_regeneration.py",
    "test_twin.py",
    "test_warm_kernel.py",
    "test_nb09_papermill.py",
    "06_error_distributions_thresholds.ipynb",  # nbval
    "test_chain_ch6.py",
    "02_firm_touch_force_control.ipynb",  # nbval
    "test_nb01_papermill.py",
    "08_workspace_mapping.ipynb",  # nbval
    "test_nb04_papermill.py",
    "01_static_fits_lyapunov.ipynb",  # nbval
    "09_monte_carlo_detection.ipynb",  # nbval
    "test_nb08_your_finger.py",
    "03_touch_detection_curvature_only.ipynb",  # nbval
    "test_nb08_papermill.py",
    "test_nb07_your_finger.py",
    "07_contact_tasks.ipynb",  # nbval
    "test_twin_montecarlo.py",
    "test_nb07_papermill.py",
)


def pytest_collectstart(collector):
    # nbval: never compare stderr (warnings) or HTML reprs (they change between library versions)
    if collector.path is not None and collector.path.suffix == ".ipynb":
        collector.skip_compare += ("stderr", "text/html", "image/png")


def _group(item) -> str:
    name = item.path.name
    return "chain_04_05" if name in CHAINED_NOTEBOOKS else name


def pytest_collection_modifyitems(config, items):
    # pytest-xdist --dist loadgroup: every file's items go to one worker in collection order (an
    # nbval notebook's cells must), and notebooks 04 and 05 share a worker so that 04 runs first
    for item in items:
        item.add_marker(pytest.mark.xdist_group(_group(item)))
    # the longest groups first; a stable sort keeps each group's items in their collection order
    rank = {group: i for i, group in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(_group(item), len(rank)))

"""pytest configuration shared by the unit tests and nbval."""

import pytest

# notebook 05 tunes the models notebook 04 writes into the same processed_dir: one worker, in order
CHAINED_NOTEBOOKS = ("04_arx_identification.ipynb", "05_root_locus_tuning.ipynb")


def pytest_collectstart(collector):
    # nbval: never compare stderr (warnings) or HTML reprs (they change between library versions)
    if collector.path is not None and collector.path.suffix == ".ipynb":
        collector.skip_compare += ("stderr", "text/html", "image/png")


def pytest_collection_modifyitems(config, items):
    # pytest-xdist --dist loadgroup: every file's items go to one worker in collection order (an
    # nbval notebook's cells must), and notebooks 04 and 05 share a worker so that 04 runs first
    for item in items:
        name = item.path.name
        item.add_marker(pytest.mark.xdist_group("chain_04_05" if name in CHAINED_NOTEBOOKS else name))

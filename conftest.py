"""pytest configuration shared by the unit tests and nbval."""


def pytest_collectstart(collector):
    # nbval: never compare stderr (warnings) or HTML reprs (they change between library versions)
    if collector.path is not None and collector.path.suffix == ".ipynb":
        collector.skip_compare += ("stderr", "text/html", "image/png")

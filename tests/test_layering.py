"""The package's layering, read from the imports of every module and notebook (``ast``).

Rules (README, "The library"):
1. the layers are the folders of ``lib/kinesthetic``, in the order of :data:`LAYERS` (the chain:
   data → ledger → sensing → identification → control → touch → simulation → the run command);
   a module imports only its own folder, the folders below it and the two leaves ``paths`` and
   ``style`` — never a folder above it;
2. the loop (``control.loop``) imports no plant and no controller module (it drives whatever it
   is given);
3. only the virtual lab imports the virtual lab; no notebook does;
4. no library module imports a notebook, ``nbformat`` or ``papermill``, except the command that
   runs notebooks (``kinesthetic.run``, ``kinesthetic.ledger.collect`` and ``kinesthetic.__main__``).
"""

from __future__ import annotations

import ast

import nbformat
import pytest

from kinesthetic.paths import ROOT

LIB = ROOT / "lib"
#: the layers, bottom up; the top-level leaves come first and ``__main__`` last
LAYERS = (
    "paths",
    "style",
    "io",
    "ledger",
    "sensing",
    "ident",
    "control",
    "touch",
    "sim",
    "run",
    "__main__",
)
RUNNER = (
    "kinesthetic.run",
    "kinesthetic.ledger.collect",
    "kinesthetic.__main__",
)  # the command that runs notebooks


def imports_of(source: str) -> set[str]:
    """Absolute module names imported by ``source`` (``from a.b import c`` gives a.b and a.b.c)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def _under(name: str, *packages: str) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def layer(name: str) -> int | None:
    """Position of ``kinesthetic.<layer>...`` in :data:`LAYERS`; None outside the package."""
    parts = name.split(".")
    if parts[0] != "kinesthetic" or len(parts) < 2:
        return None
    if parts[1] not in LAYERS:
        raise AssertionError(f"{name}: lib/kinesthetic/{parts[1]} is not a layer of LAYERS")
    return LAYERS.index(parts[1])


def violations(module: str, imported: set[str]) -> list[str]:
    """The layering rules ``module`` breaks by importing ``imported``."""
    k = "kinesthetic."
    plants, lab = k + "sim.plants", k + "sim.virtual_lab"
    own = layer(module) if module.startswith(k) else None
    out = []
    for name in sorted(imported):
        theirs = layer(name)
        if own is not None and theirs is not None and theirs > own:
            out.append(
                f"{module}: imports {name}, a layer above its own ({LAYERS[own]} < {LAYERS[theirs]})"
            )
        if _under(module, k + "control.loop") and _under(name, plants, k + "control.controllers"):
            out.append(f"{module}: the loop imports {name}")
        if _under(name, lab) and not _under(module, lab):
            out.append(f"{module}: imports the virtual lab ({name})")
        if (
            _under(name, "nbformat", "papermill")
            and module.startswith(k)
            and not _under(module, *RUNNER)
        ):
            out.append(f"{module}: a library module imports {name}")
    return out


def library_modules() -> dict[str, str]:
    mods = {}
    for path in sorted((LIB / "kinesthetic").rglob("*.py")):
        rel = path.relative_to(LIB).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        mods[".".join(parts)] = path.read_text(encoding="utf-8")
    return mods


def notebook_sources() -> dict[str, str]:
    out = {}
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        cells = nbformat.read(path, as_version=4).cells
        code = [c.source for c in cells if c.cell_type == "code"]
        # IPython magics are not Python: drop them before parsing
        out[f"notebook {path.name}"] = "\n".join(
            line
            for src in code
            for line in src.splitlines()
            if not line.lstrip().startswith(("%", "!"))
        )
    return out


@pytest.mark.parametrize("module", sorted(library_modules()))
def test_library_module_respects_the_layers(module):
    assert violations(module, imports_of(library_modules()[module])) == []


@pytest.mark.parametrize("name", sorted(notebook_sources()))
def test_notebook_does_not_import_the_virtual_lab(name):
    assert violations(name, imports_of(notebook_sources()[name])) == []


@pytest.mark.parametrize(
    "module, source, rule",
    [
        (
            "kinesthetic.io.runs",
            "from kinesthetic.touch.references import REFERENCE_CLASSES",
            "a layer above its own (io < touch)",
        ),
        (
            "kinesthetic.control.tuning",
            "from kinesthetic.sim.plants.arx import ArxFinger",
            "a layer above its own (control < sim)",
        ),
        (
            "kinesthetic.ident.sysid",
            "import kinesthetic.sim.virtual_lab.ch7_soft_finger",
            "a layer above its own (ident < sim)",
        ),
        (
            "kinesthetic.touch.detection",
            "from kinesthetic.run import batch",
            "a layer above its own (touch < run)",
        ),
        (
            "kinesthetic.paths",
            "from kinesthetic.io import load_setup",
            "a layer above its own (paths < io)",
        ),
        (
            "kinesthetic.control.loop",
            "from kinesthetic.control.controllers import DiscreteController",
            "the loop imports",
        ),
        (
            "notebook 03_x.ipynb",
            "from kinesthetic.sim.virtual_lab import ch5_closed_loop as lab",
            "imports the virtual lab",
        ),
        (
            "kinesthetic.ledger.report",
            "import papermill as pm",
            "a library module imports papermill",
        ),
    ],
)
def test_a_deliberately_broken_import_is_caught(module, source, rule):
    found = violations(module, imports_of(source))
    assert any(rule in v for v in found)


def test_the_runner_may_use_papermill_and_the_lab_may_use_plants():
    assert violations("kinesthetic.run.execute", imports_of("import papermill")) == []
    assert (
        violations(
            "kinesthetic.sim.virtual_lab.ch7_maps",
            imports_of("from kinesthetic.sim.plants.arx import CH7_A"),
        )
        == []
    )


def test_every_folder_of_the_package_is_a_layer():
    folders = {
        p.name
        for p in (LIB / "kinesthetic").iterdir()
        if p.is_dir() and (p / "__init__.py").is_file()
    }
    modules = {p.stem for p in (LIB / "kinesthetic").glob("*.py") if p.stem != "__init__"}
    assert folders | modules == set(LAYERS)

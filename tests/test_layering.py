"""The package's layering, read from the imports of every module and notebook (``ast``).

Rules (README, library map):
1. the data contract (``kinesthetic.io``) imports no control code, plant or virtual lab;
2. control code (controllers, tuning, references, detection, residual detectors, contact tasks,
   codegen, z-plane plots) and identification (sysid, residuals, reduction, conditioning,
   static fits) import no plant and no virtual lab;
3. the loop imports no plant and no controller module (it drives whatever it is given);
4. only the virtual lab imports the virtual lab; no notebook does;
5. no library module imports a notebook, ``nbformat`` or ``papermill``, except the command that
   runs notebooks (``kinesthetic.run`` and ``kinesthetic.__main__``).
"""

from __future__ import annotations

import ast

import nbformat
import pytest

from kinesthetic.paths import ROOT

LIB = ROOT / "lib"
CONTROL = (
    "control.controllers",
    "control.tuning",
    "control.design_checks",
    "touch.references",
    "touch.detection",
    "touch.residual_detectors",
    "touch.contact_tasks",
    "control.codegen",
    "control.zplane",
    "touch.loop",
)
IDENTIFICATION = (
    "ident.sysid",
    "ident.residuals",
    "ident.reduction",
    "ident.conditioning",
    "sensing.static",
    "sensing.lyapunov",
    "ident.structure",
    "ident.model_quality",
    "ident.free_decay",
    "ident.arx_workflow",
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


def violations(module: str, imported: set[str]) -> list[str]:
    """The layering rules ``module`` breaks by importing ``imported``."""
    k = "kinesthetic."
    control = tuple(k + m for m in CONTROL)
    plants, lab = k + "sim.plants", k + "sim.virtual_lab"
    out = []
    for name in sorted(imported):
        if _under(module, k + "io") and _under(name, *control, plants, lab):
            out.append(f"{module}: the data contract imports {name}")
        if _under(module, *control, *(k + m for m in IDENTIFICATION)) and _under(name, plants, lab):
            out.append(f"{module}: control/identification code imports {name}")
        if _under(module, k + "touch.loop") and _under(name, plants, k + "control.controllers"):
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
            "the data contract imports",
        ),
        (
            "kinesthetic.control.tuning",
            "from kinesthetic.sim.plants.arx import ArxFinger",
            "control/identification code imports",
        ),
        (
            "kinesthetic.ident.sysid",
            "import kinesthetic.sim.virtual_lab.ch7_soft_finger",
            "control/identification code imports",
        ),
        (
            "kinesthetic.touch.loop",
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

"""kinesthetic.sim.virtual_lab: the dataset registry and its errors (each generator has its own test file)."""

from __future__ import annotations

import importlib

import pytest

from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import DATASETS, generate


def test_unknown_dataset_names_the_known_ones(tmp_path):
    with pytest.raises(KeyError, match=r"unknown virtual-lab dataset 'ch9_nothing'.*'ch5_fingers'"):
        generate("ch9_nothing", tmp_path)
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize("name", sorted(DATASETS))
def test_every_registered_dataset_has_a_generator_and_a_committed_simulated_readme(name):
    module_name, _, function = DATASETS[name].partition(":")
    module = importlib.import_module(f"kinesthetic.sim.virtual_lab.{module_name}")
    assert callable(getattr(module, function or "generate")), name
    readme = (RAW_DIR / name / "README.md").read_text()
    assert "SIMULATED" in readme, name

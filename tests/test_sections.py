"""The section switch of the two modes (kinesthetic.run.sections), in a real IPython shell."""

from __future__ import annotations

import pytest
from IPython.core.interactiveshell import InteractiveShell

from kinesthetic.run.sections import MARKER, SectionError, Sections


@pytest.fixture
def shell():
    sh = InteractiveShell.instance()
    yield sh
    sh.input_transformers_cleanup[:] = [
        t
        for t in sh.input_transformers_cleanup
        if not isinstance(getattr(t, "__self__", None), Sections)
    ]


def test_selected_section_runs_and_unselected_prints_its_reason(shell, capsys):
    Sections(
        reproduction=(False, "the dataset reproduces no chapter"), loop_model=(True, "no plant")
    ).install()
    shell.run_cell("# section: reproduction — Fig. 6.9\nx_repro = 1\n")
    shell.run_cell("# section: loop_model\nx_loop = 2\n")
    shell.run_cell("x_plain = 3\n")
    out = capsys.readouterr().out
    assert "skipped (reproduction): the dataset reproduces no chapter" in out
    assert "x_repro" not in shell.user_ns
    assert shell.user_ns["x_loop"] == 2 and shell.user_ns["x_plain"] == 3


def test_undeclared_section_is_an_error_naming_it(shell):
    Sections(reproduction=(True, "")).install()
    result = shell.run_cell("# section: reproductoin\ny = 1\n")
    assert isinstance(result.error_before_exec, SectionError)
    assert "reproductoin" in str(result.error_before_exec) and "reproduction" in str(
        result.error_before_exec
    )


def test_install_again_replaces_the_switch(shell, capsys):
    Sections(reproduction=(False, "first")).install()
    Sections(reproduction=(False, "second")).install()
    shell.run_cell("# section: reproduction\nz = 1\n")
    out = capsys.readouterr().out
    assert out.count("skipped (reproduction)") == 1 and "second" in out


def test_marker_is_only_the_first_line_and_an_identifier():
    assert MARKER.match("# section: reproduction — the Ch. 6 suite")["name"] == "reproduction"
    assert MARKER.match("# section: two words") is None
    s = Sections(reproduction=(False, "why"))
    assert s.transform(["x = 1\n", "# section: reproduction\n"]) == [
        "x = 1\n",
        "# section: reproduction\n",
    ]


def test_bad_condition_and_lookup_name_the_section():
    with pytest.raises(TypeError, match="'reproduction'"):
        Sections(reproduction=True)
    s = Sections(reproduction=(True, "x"), truth=(False, "no contact_truth column"))
    assert s["reproduction"] and not s["truth"]
    assert s.summary() == {"reproduction": "runs", "truth": "skipped: no contact_truth column"}
    with pytest.raises(SectionError, match="'nope'"):
        s["nope"]


def test_sections_added_part_way_select_cells_and_cannot_be_declared_twice(shell, capsys):
    s = Sections(reproduction=(True, "x")).install()
    shell.run_cell("# section: gain_demo\nw = 1\n")  # not declared yet: an error, no run
    assert "w" not in shell.user_ns
    s.add(gain_demo=(False, "the relation is not monotonic"))
    shell.run_cell("# section: gain_demo\nw = 1\n")
    assert "skipped (gain_demo): the relation is not monotonic" in capsys.readouterr().out
    assert "w" not in shell.user_ns and not s["gain_demo"]
    with pytest.raises(ValueError, match="'gain_demo'"):
        s.add(gain_demo=(True, ""))
    with pytest.raises(TypeError, match="'late'"):
        s.add(late=True)

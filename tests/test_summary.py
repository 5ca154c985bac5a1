"""summary.md opens with the answers (issue 21 item 7): hand-written results files, no notebook run."""

from __future__ import annotations

import json
import re
from pathlib import Path

from kinesthetic.run.summary import write_summary

CHAIN = ["01_static_fits_lyapunov", "04_arx_identification", "07_contact_tasks"]


def _out(tmp_path: Path, results: dict[str, dict], figures=()) -> tuple[Path, list[dict]]:
    out = tmp_path / "out"
    for sub in ("processed", "figures", "notebooks"):
        (out / sub).mkdir(parents=True)
    for name, data in results.items():
        (out / "processed" / f"{name}.json").write_text(json.dumps(data))
        (out / "notebooks" / f"{name}.ipynb").write_text("{}")
    for f in figures:
        (out / "figures" / f).write_bytes(b"\x89PNG")
    records = [
        {"name": n, "status": "ok" if n in results else "not applicable", "wall_s": 1.0}
        for n in CHAIN
    ]
    return out, records


def _page(out, records) -> str:
    return write_summary(out, Path("/data/my_finger"), "your finger", records).read_text()


def _answers(page: str) -> list[str]:
    return page.split("## Answers\n\n", 1)[1].split("\n\n", 1)[0].splitlines()


def test_without_summary_keys_the_page_still_opens_with_answers(tmp_path):
    out, records = _out(tmp_path, {CHAIN[0]: {"K_max": 1.5}})
    page = _page(out, records)
    assert page.splitlines()[2] == "## Answers"
    assert _answers(page) == [
        "- no notebook of this run states its answers; its key numbers follow."
    ]
    assert "- `K_max` = 1.5" in page  # what existed before follows


def test_entries_appear_in_chain_order_with_their_figures(tmp_path):
    results = {
        CHAIN[1]: {"summary": [{"label": "model", "value": "ARX(2, 2), fit 91 %"}]},
        CHAIN[0]: {
            "summary": [
                {"label": "static map", "value": "quadratic", "figure": "01_fit.png"},
                {"label": "K max", "value": "1.5 kPa/(kΩ·s)", "figure": "01_missing.png"},
            ]
        },
    }
    out, records = _out(tmp_path, results, figures=["01_fit.png"])
    page = _page(out, records)
    assert _answers(page) == [
        "- **static map**: quadratic ([figure](figures/01_fit.png))",
        "- **K max**: 1.5 kPa/(kΩ·s) (figure 01_missing.png not written)",
        "- **model**: ARX(2, 2), fit 91 %",
    ]
    assert "summary.0" not in page and "`summary" not in page  # not repeated as key numbers
    for target in re.findall(r"\]\(([^)]+)\)", page):
        assert (out / target).is_file(), target


def test_the_contact_direction_is_shown_once_and_a_disagreement_is_named(tmp_path):
    sign = {"sign": -1, "source": "setup.json contact_sign"}
    out, records = _out(
        tmp_path, {CHAIN[1]: {"contact_sign": sign}, CHAIN[2]: {"contact_sign": sign}}
    )
    lines = _answers(_page(out, records))
    assert lines == ["- **contact direction**: falling (setup.json contact_sign)"]
    derived = {"sign": 1, "source": "derived from the model gain"}
    out, records = _out(
        tmp_path / "b", {CHAIN[1]: {"contact_sign": sign}, CHAIN[2]: {"contact_sign": derived}}
    )
    (line,) = _answers(_page(out, records))
    assert (
        line.startswith("- **contact direction**: falling") and "notebook 07 found rising" in line
    )


def test_a_malformed_entry_is_named_not_dropped(tmp_path):
    out, records = _out(tmp_path, {CHAIN[0]: {"summary": [{"value": "no label"}]}})
    (line,) = _answers(_page(out, records))
    assert line.startswith("- 01: a summary entry without label and value")

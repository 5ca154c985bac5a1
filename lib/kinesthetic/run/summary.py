"""The one-page ``summary.md`` of a run: the answers first, then per notebook its status, key
numbers and main figures.

The page opens with ``## Answers``: one line per entry of each notebook's results key
``"summary"`` (a list of ``{"label", "value", "figure"}``, the figure a file name in ``figures/``,
optional), in chain order, and once the contact direction when a results file holds
``"contact_sign": {"sign": ±1, "source": ...}`` (a notebook that finds the other direction is
named beside it). A run whose notebooks give neither says so in one line.

The key numbers are the scalar entries of each notebook's results file
``processed/<notebook>.json`` (numbers, booleans, short texts), walked depth first and capped so
that the page stays one page; the full file is linked. For a "your finger" dataset the entries
under a chapter key (``ch6``, ``ch7_stable_gain_ranges``: results on the published models) are
left out, so the numbers shown are the finger's. Figures are the PNGs whose names start
with the notebook's number. Exported C controllers are the ``*.c`` files of ``processed/``.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from kinesthetic.io.results import atomic_path

__all__ = ["answers", "key_numbers", "write_summary"]

MAX_NUMBERS = 10  #: key numbers per notebook
MAX_FIGURES = 4  #: figure links per notebook
_SKIP = {
    "closing_table",
    "order_sweep",
    "simulation",
    "antiwindup_comparison",
    "dataset",
    "published",
    "summary",
    "contact_sign",
}  # tables, inputs, and what the answers show
SIGN_WORDS = {1: "rising", -1: "falling"}  #: contact direction of a contact_sign


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


_CHAPTER_KEY = re.compile(r"ch\d")


def key_numbers(
    results: dict, limit: int = MAX_NUMBERS, chapters: bool = True
) -> tuple[list[tuple[str, str]], int]:
    """``([(dotted key, value text)], total)``: the first ``limit`` scalar leaves and their total count.

    ``chapters=False`` leaves out every entry under a key starting with ``ch<digit>``.
    """
    found: list[tuple[str, str]] = []

    def walk(obj: object, prefix: str) -> None:
        if isinstance(obj, dict):
            for k, v in obj.items():
                if k not in _SKIP and (chapters or not _CHAPTER_KEY.match(str(k))):
                    walk(v, f"{prefix}.{k}" if prefix else str(k))
        elif isinstance(obj, (bool, int, float)) or (isinstance(obj, str) and len(obj) <= 60):
            found.append((prefix, _fmt(obj)))

    walk(results, "")
    return found[:limit], len(found)


def _results(out: Path, records: list[dict]) -> list[tuple[str, dict]]:
    """``[(notebook name, results)]`` of the notebooks that ran, in chain order."""
    found = []
    for r in records:
        path = out / "processed" / f"{r['name']}.json"
        if r["status"] == "ok" and path.is_file():
            data = json.loads(path.read_text(encoding="utf-8"))
            found.append((r["name"], data if isinstance(data, dict) else {}))
    return found


def answers(out: Path, records: list[dict]) -> list[str]:
    """The lines of ``## Answers`` (see the module docstring); links relative to ``out``."""
    lines: list[str] = []
    signs: list[tuple[str, int, str]] = []
    for name, data in _results(out, records):
        for entry in data.get("summary") or []:
            if not (isinstance(entry, dict) and "label" in entry and "value" in entry):
                lines.append(f"- {name[:2]}: a summary entry without label and value: {entry!r}")
                continue
            line = f"- **{entry['label']}**: {entry['value']}"
            figure = entry.get("figure")
            if figure and (out / "figures" / str(figure)).is_file():
                line += f" ([figure](figures/{figure}))"
            elif figure:
                line += f" (figure {figure} not written)"
            lines.append(line)
        sign = data.get("contact_sign")
        if isinstance(sign, dict) and sign.get("sign") in SIGN_WORDS:
            signs.append((name[:2], int(sign["sign"]), str(sign.get("source", "not stated"))))
    if signs:
        first, sign, source = signs[0]
        others = [f"notebook {k} found {SIGN_WORDS[s]} ({src})" for k, s, src in signs if s != sign]
        lines.append(
            f"- **contact direction**: {SIGN_WORDS[sign]} ({source})"
            + (f"; but {'; '.join(others)}" if others else "")
        )
    return lines or ["- no notebook of this run states its answers; its key numbers follow."]


def write_summary(
    out: Path, dataset: Path, setup_line: str, records: list[dict], reproduction: bool = False
) -> Path:
    """Write ``<out>/summary.md`` from the run records (name, status, wall_s, reason).

    ``reproduction``: the dataset reproduces a chapter (its chapter results are the key numbers).

    Links are relative to ``out``, so the page stays valid after the folder is renamed.
    """
    lines = [
        f"# kinesthetic run — {dataset.name}",
        "",
        "## Answers",
        "",
        *answers(out, records),
        "",
        "## Run",
        "",
        f"Dataset: `{dataset}`  ",
        f"Setup: {setup_line}",
        "",
        "| notebook | status | wall time (s) | note |",
        "|---|---|---|---|",
    ]
    for r in records:
        wall = f"{r['wall_s']:.1f}" if r.get("wall_s") is not None else ""
        lines.append(f"| {r['name']} | {r['status']} | {wall} | {r.get('reason', '')} |")
    figures = sorted((out / "figures").glob("*.png"))
    for r in records:
        if r["status"] != "ok":
            continue
        lines += ["", f"## {r['name']}", ""]
        res_path = out / "processed" / f"{r['name']}.json"
        if res_path.is_file():
            shown, total = key_numbers(
                json.loads(res_path.read_text(encoding="utf-8")), chapters=reproduction
            )
            lines += [f"- `{k}` = {v}" for k, v in shown]
            more = f" ({total - len(shown)} more)" if total > len(shown) else ""
            lines.append(
                f"- all results{more}: [processed/{res_path.name}](processed/{res_path.name})"
            )
        else:
            lines.append("- no results file")
        own = [f for f in figures if f.name.startswith(r["name"][:3])]
        links = [f"[{f.stem}](figures/{f.name})" for f in own[:MAX_FIGURES]]
        if own:
            extra = (
                f" and {len(own) - len(links)} more in figures/" if len(own) > len(links) else ""
            )
            lines.append(f"- figures: {', '.join(links)}{extra}")
        lines.append(
            f"- executed notebook: [notebooks/{r['name']}.ipynb](notebooks/{r['name']}.ipynb)"
        )
    c_files = sorted((out / "processed").glob("*.c"))
    lines += ["", "## Controllers exported as C", ""]
    lines += [
        f"- [processed/{c.name}](processed/{c.name}) + `{c.with_suffix('.h').name}`"
        for c in c_files
    ] or ["- none"]
    path = out / "summary.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path

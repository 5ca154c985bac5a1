"""``python -m kinesthetic run`` on a finger this repository never simulated.

The dataset is made here by its own small generator (not the virtual lab), with shapes, units and
names none of the shipped datasets has: a characterization of 6 pressure steps of a sensor with
other coefficients and a blocking "sponge", an identification record of a second-order plant
(poles 0.5 and 0.3, DC gain 10, h = 0.1 s, input 0–3 "bar", output in mV), and closed-loop logs
under a PI controller with a dimensionless command and no ``contact_truth`` column.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import sys

import nbformat
import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.paths import RAW_DIR, ROOT
from kinesthetic.run import chain, manifest

SHIPPED = sorted(p.name for p in RAW_DIR.iterdir() if p.is_dir())


def _names_in(text: str) -> list[str]:
    """Shipped dataset names that ``text`` mentions as names (a parameter such as
    ``raw_dir_ch7_orientations`` contains one but does not name the dataset)."""
    return [name for name in SHIPPED if re.search(rf"(?<![\w]){name}(?![\w])", text)]


H = 0.1  # s: the octo finger's sample time
A1, A2, B1, B2 = (
    0.8,
    -0.15,
    2.5,
    1.0,
)  # y(k) = A1 y(k-1) + A2 y(k-2) + B1 u(k-1) + B2 u(k-2): poles 0.5, 0.3; G(1) = 10
KP, KI, U_MAX = 0.03, 0.025, 3.0  # the on-board PI (velocity form) and the command range
T_CONSTANT, T_TRIANGLE = 0.5, 3.0  # on-board thresholds (mV)
LEAD_IN_S = 6.0  # s: the loop settles from rest before the detector is armed


def _characterization(rng) -> pd.DataFrame:
    rows = []
    for cond, obj, rel in (
        ("free", "", lambda p: 0.9 * p + 0.004 * p**2),
        ("blocked", "sponge", lambda p: 0.55 * p),
    ):
        for p in np.linspace(0.0, 60.0, 6):
            for _ in range(4):
                r = 42.0 + rel(p) + rng.normal(0.0, 0.3)
                rows.append(
                    {
                        "finger": "octo_left",
                        "condition": cond,
                        "object": obj,
                        "pressure_kpa": p,
                        "R_curv_kohm": r,
                    }
                )
    return pd.DataFrame(rows)


def _arx(u, rng, gain=None):
    y = np.zeros(u.size)
    y[:2] = u[0] * 10.0
    for k in range(2, u.size):
        g = 1.0 if gain is None else gain[k]
        y[k] = (
            A1 * y[k - 1]
            + A2 * y[k - 2]
            + g * (B1 * u[k - 1] + B2 * u[k - 2])
            + rng.normal(0.0, 0.02)
        )
    return y


def _identification(rng) -> pd.DataFrame:
    parts = []
    for role, n in (("estimation", 500), ("validation", 250)):
        u = 1.5 + 1.5 * np.sign(
            rng.standard_normal(n).cumsum() % 2 - 1
        )  # random switching between 0 and 3
        u = np.where(rng.random(n) < 0.5, 0.0, 3.0) if role == "validation" else u
        parts.append(
            pd.DataFrame(
                {
                    "experiment": "octo_prbs",
                    "role": role,
                    "t_s": np.arange(n) * H,
                    "p_kpa": u,
                    "y": _arx(u, rng),
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


def _closed_loop(ref, rng, drop_at_s=None, drop_to=0.35):
    """The PI loop from rest; from drop_at_s on an object cuts the plant gain to drop_to.

    The PI is D(z) = ((KP + KI) z − KP)/(z − 1), the clamped command entering its history
    (setup.json antiwindup "clamp"): u(k) = clip(u(k−1) + (KP + KI) e(k) − KP e(k−1), 0, U_MAX).
    """
    n = ref.size
    y, u, e = (
        np.zeros(n + 2),
        np.zeros(n + 2),
        np.zeros(n + 2),
    )  # two leading zeros: at rest before t = 0
    for k in range(2, n + 2):
        g = drop_to if drop_at_s is not None and (k - 2) * H >= drop_at_s else 1.0
        y[k] = (
            A1 * y[k - 1]
            + A2 * y[k - 2]
            + g * (B1 * u[k - 1] + B2 * u[k - 2])
            + rng.normal(0.0, 0.02)
        )
        e[k] = ref[k - 2] - y[k]
        u[k] = min(max(u[k - 1] + (KP + KI) * e[k] - KP * e[k - 1], 0.0), U_MAX)
    return y[2:], u[2:], e[2:]


def _runs(rng) -> tuple[pd.DataFrame, pd.DataFrame]:
    t = np.arange(0.0, 20.0, H)
    tri = 8.0 + 4.0 * (4.0 * np.abs((t / 4.0) % 1.0 - 0.5) - 1.0)
    specs = [
        ("glide_flat_a", "free_motion", "constant", np.full(t.size, 12.0), None, "", 1.0),
        ("glide_flat_b", "free_motion", "constant", np.full(t.size, 9.0), None, "", 1.0),
        ("glide_wave", "free_motion", "triangle", tri, None, 4.0, 1.0),
        ("press_sponge", "firm_touch", "constant", np.full(t.size, 12.0), 10.0, "", 0.35),
        ("poke_sponge", "touch_light", "constant", np.full(t.size, 9.0), 12.0, "", 0.6),
    ]
    logs, meta = [], []
    for seed, (run, task, kind, ref, drop, period, drop_to) in enumerate(specs):
        y, u, e = _closed_loop(ref, rng, drop, drop_to)
        thr = T_CONSTANT if kind == "constant" else T_TRIANGLE
        armed = t >= LEAD_IN_S  # the on-board detector watches after the lead-in
        logs.append(
            pd.DataFrame(
                {
                    "run": run,
                    "t_s": t,
                    "ref": ref,
                    "y": y,
                    "error": ref - y,
                    "p_cmd": u,
                    "p_meas": u,
                    "mode": "track",
                    "touch": (armed & (np.abs(e) > thr)).astype(int),
                }
            )
        )
        meta.append(
            {
                "run": run,
                "task": task,
                "reference_kind": kind,
                "seed": seed,
                "period_s": period,
                "controller": "octo_pi",
                "threshold": thr,
            }
        )
    return pd.concat(logs, ignore_index=True), pd.DataFrame(meta)


def make_octo_finger(folder) -> None:
    """Write the octo finger's dataset into ``folder`` (no setup.json "reproduces": your-finger mode)."""
    rng = np.random.default_rng(7)
    folder.mkdir(parents=True)
    _characterization(rng).to_csv(folder / "characterization.csv", index=False)
    _identification(rng).to_csv(folder / "identification.csv", index=False)
    runs, meta = _runs(rng)
    runs.to_csv(folder / "runs.csv", index=False)
    meta.to_csv(folder / "runs_meta.csv", index=False)
    setup = {
        "description": "octo finger: silicone arm, ink-filled strain sensor (test generator)",
        "units": {"y": "mV", "p": "bar"},
        "h_s": H,
        "actuator": {"p_min": 0.0, "p_max": U_MAX},
        "controllers": {
            "octo_pi": {
                "num": [KP + KI, -KP],
                "den": [1.0, -1.0],
                "h_s": H,
                "limits": [0.0, U_MAX],
                "antiwindup": "clamp",
            }
        },
        "default_controller": "octo_pi",
        "thresholds": {"constant": T_CONSTANT, "triangle": T_TRIANGLE},
    }
    (folder / "setup.json").write_text(json.dumps(setup, indent=1))


def _digests(folder) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def kinesthetic(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "kinesthetic", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )


def _runs_on_user_data(step: chain.Step) -> bool:
    """Converted to run on a user's dataset: its parameters cell checks parameters (params import first,
    tests/test_notebook_parameters.py) and it imports no virtual lab (tests/test_layering.py)."""
    nb = nbformat.read(step.path, as_version=4)
    params_cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    return params_cell.source.startswith("from kinesthetic.run import params") and not any(
        "virtual_lab" in c.source for c in nb.cells if c.cell_type == "code"
    )


EXPECTED = [
    "01",
    "04",
    "05",
    "03",
    "06",
    "07",
]  # the rule of kinesthetic.run.chain for this folder


@pytest.fixture(scope="module")
def octo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("user") / "octo_finger"
    make_octo_finger(folder)
    return folder


@pytest.fixture(scope="module")
def chain_run(octo, tmp_path_factory):
    """The command over the octo finger: every applicable notebook that runs on user data."""
    from kinesthetic.io import load_setup

    steps = [s for s in chain.plan(octo, load_setup(octo)) if s.applies]
    only = [s.key for s in steps if _runs_on_user_data(s)]
    if "05" in only and "04" not in only:
        only.remove("05")
    if not only:
        pytest.skip("no applicable notebook is converted to run on user data yet")
    before = _digests(octo)
    out = tmp_path_factory.mktemp("results") / "octo"
    # published []: notebook 05 tunes the octo plant only (the dissertation's published plants are
    # notebook 05's own tests); it also takes a list parameter through the command's YAML cast
    proc = kinesthetic(
        "run",
        octo,
        "--out",
        out,
        "--no-progress",
        "--only",
        ",".join(only),
        "-p",
        "published",
        "[]",
        cwd=tmp_path_factory.getbasetemp(),
    )
    return {"proc": proc, "out": out, "only": only, "before": before, "steps": steps}


def test_the_rule_picks_the_notebooks_this_folder_allows(octo):
    from kinesthetic.io import load_setup

    steps = chain.plan(octo, load_setup(octo))
    assert [s.key for s in steps if s.applies] == EXPECTED
    reasons = {s.key: s.reason for s in steps}
    assert "reproduces 'ch4'" in reasons["02"] and "raster" in reasons["08"]


def test_a_parameter_typo_stops_before_any_notebook_runs(octo, tmp_path, capsys):
    """The command's checks, called in this process (no interpreter start per case; the chain run
    above goes through ``python -m kinesthetic``): exit status 2 and the message on stderr."""
    from kinesthetic.__main__ import main

    def run(*args) -> tuple[int, str]:
        code = main(["run", *map(str, args)])
        return code, capsys.readouterr().err

    out = tmp_path / "typo"
    code, err = run(octo, "--out", out, "-p", "max_ordr", "3")
    assert code == 2
    assert "unknown parameter 'max_ordr'" in err and "accepted:" in err
    code, err = run(octo, "--out", out, "-p", "confidence", "high")
    assert code == 2 and "parameter 'confidence'" in err and "must be float" in err
    code, err = run(octo, "--out", out, "-p", "raw_dir", "elsewhere")
    assert code == 2 and "'raw_dir' is set by the command" in err
    mine = tmp_path / "my_notes"
    mine.mkdir()
    (mine / "notes.txt").write_text("not a run")
    code, err = run(octo, "--out", mine, "--dry-run")
    assert code == 2 and "notes.txt" in err and "it has no manifest.json" in err
    mine.joinpath("notes.txt").unlink()
    mine.rmdir()
    assert (
        sorted(p.name for p in tmp_path.iterdir()) == []
    )  # no output, no partial folder: nothing ran


def test_every_selected_notebook_ran_and_the_chain_exits_0(chain_run):
    proc, out = chain_run["proc"], chain_run["out"]
    assert proc.returncode == 0, proc.stderr[-3000:]
    manifest = json.loads((out / "manifest.json").read_text())
    status = {r["name"][:2]: r["status"] for r in manifest["notebooks"]}
    assert all(status[k] == "ok" for k in chain_run["only"]), status
    assert {k for k, s in status.items() if s == "not applicable"} == {
        "02",
        "08",
        "09",
    }  # no raster runs; no declared finger model to simulate
    assert all(r["wall_s"] > 0 for r in manifest["notebooks"] if r["status"] == "ok")
    for key in chain_run["only"]:
        name = next(s.name for s in chain_run["steps"] if s.key == key)
        assert (out / "processed" / f"{name}.json").is_file() and (
            out / "notebooks" / f"{name}.ipynb"
        ).is_file()


def test_all_applicable_notebooks_run_on_user_data(octo):
    """The full chain: fails while an applicable notebook is not converted (and is left out of the run)."""
    from kinesthetic.io import load_setup

    missing = [
        s.key for s in chain.plan(octo, load_setup(octo)) if s.applies and not _runs_on_user_data(s)
    ]
    assert not missing, f"notebooks {missing} are not converted to run on user data"


def test_the_manifest_records_inputs_versions_and_commit(chain_run, octo):
    manifest = json.loads((chain_run["out"] / "manifest.json").read_text())
    assert {k: v["sha256"] for k, v in manifest["inputs"].items()} == _digests(octo)
    assert {"numpy", "scipy", "pandas", "control", "papermill", "python"} <= set(
        manifest["packages"]
    )
    assert manifest["git"] is None or re.fullmatch(r"[0-9a-f]{40}", manifest["git"]["commit"])
    ran = [r for r in manifest["notebooks"] if r["status"] == "ok"]
    assert all(r["parameters"]["raw_dir"] == str(octo) for r in ran)
    published = [r["parameters"].get("published") for r in ran if r["name"].startswith("05")]
    assert published == [[]]  # -p published [], cast from YAML


def test_the_user_folder_is_untouched_and_no_shipped_dataset_leaks_into_the_output(chain_run, octo):
    out = chain_run["out"]
    assert _digests(octo) == chain_run["before"]
    assert not (out.parent / "octo.partial").exists() and not (out.parent / "octo.failed").exists()
    leaks = [
        p.relative_to(out).as_posix()
        for p in out.rglob("*")
        if any(name in p.name for name in SHIPPED)
    ]
    for p in [*(out / "processed").glob("*.json"), out / "summary.md"]:
        leaks += [f"{p.name} mentions {name}" for name in _names_in(p.read_text())]
    # what the notebooks printed (their sources name the defaults)
    for p in (out / "notebooks").glob("*.ipynb"):
        text = json.dumps([c.get("outputs", []) for c in nbformat.read(p, as_version=4).cells])
        leaks += [f"{p.name} output mentions {name}" for name in _names_in(text)]
    manifest = json.loads((out / "manifest.json").read_text())
    for r in manifest["notebooks"]:  # a parameter left at a shipped folder would read shipped data
        if r["status"] == "ok":
            defaults = pm.inspect_notebook(str(ROOT / "notebooks" / f"{r['name']}.ipynb"))
            leaks += [
                f"{r['name']}: {k} defaults to {v['default']}"
                for k, v in defaults.items()
                if k not in r["parameters"] and "data/raw/" in str(v["default"])
            ]
    results = {p.name for p in (out / "processed").glob("*.json")}
    leaks += [f"{r} has no notebook in this run" for r in results if r[:2] not in chain_run["only"]]
    assert not leaks, leaks


def test_the_identified_model_and_its_controller(chain_run):
    if "04" not in chain_run["only"]:
        pytest.skip("notebook 04 did not run")
    out = chain_run["out"]
    model = json.loads((out / "processed" / "04_arx_identification.json").read_text())["models"][
        "octo_prbs"
    ]
    assert model["selected_order"] == 2  # the generator's ARX(2, 2)
    assert model["dcgain"] == pytest.approx(
        10.0, rel=0.05
    )  # (B1 + B2) / (1 − A1 − A2) = 3.5 / 0.35
    summary = (out / "summary.md").read_text()
    if "05" in chain_run["only"]:
        assert (
            out / "processed" / "dc_id_octo_prbs.c"
        ).is_file() and "processed/dc_id_octo_prbs.c" in summary
    for target in re.findall(r"\]\(([^)]+)\)", summary):
        assert (out / target).is_file(), target  # every link of the summary resolves


def test_a_failing_notebook_stops_the_chain_and_leaves_the_output_as_it_was(tmp_path, capsys):
    from kinesthetic.__main__ import main

    raw = tmp_path / "broken_finger"
    raw.mkdir()
    df = _characterization(np.random.default_rng(1))
    df.loc[3, "R_curv_kohm"] = np.nan
    df.to_csv(raw / "characterization.csv", index=False)
    out = tmp_path / "out"
    out.mkdir()
    (out / "earlier.txt").write_text("an earlier complete run")
    listing = {"outputs": manifest.output_files(out), "folders": []}
    (out / "manifest.json").write_text(json.dumps({"written_by": manifest.WRITER, **listing}))
    before = _digests(out)
    code = main(["run", str(raw), "--out", str(out), "--no-progress"])  # in this process
    err = capsys.readouterr().err
    assert code == 1
    assert "notebook 01_static_fits_lyapunov failed" in err and "R_curv_kohm" in err
    assert _digests(out) == before  # the earlier output, byte-identical
    failed = tmp_path / "out.failed"
    assert (failed / "notebooks" / "01_static_fits_lyapunov.ipynb").is_file()
    record = json.loads((failed / "manifest.json").read_text())["notebooks"][0]
    assert record["status"] == "failed" and "R_curv_kohm" in record["error"]
    assert not (tmp_path / "out.partial").exists()


def test_nb02_refuses_a_dataset_that_is_not_a_ch4_reproduction(octo, tmp_path):
    with pytest.raises(pm.PapermillExecutionError, match="reproduces 'ch4'"):
        pm.execute_notebook(
            str(ROOT / "notebooks" / "02_firm_touch_force_control.ipynb"),
            str(tmp_path / "02.ipynb"),
            parameters={
                "raw_dir": str(octo),
                "processed_dir": str(tmp_path / "p"),
                "figures_dir": str(tmp_path / "f"),
            },
            kernel_name="python3",
            progress_bar=False,
        )
    assert not (tmp_path / "p").exists()


def test_values_are_cast_as_papermill_casts_them_then_checked_against_the_declared_type():
    from kinesthetic.run.overrides import cast
    from kinesthetic.run.params import ParameterError

    assert cast("max_order", "4", "int", "nb") == 4
    c = cast("confidence", "1", "float", "nb")
    assert c == 1.0 and isinstance(c, float)  # int accepted for float, converted
    assert cast("full_model_spec", "False", "bool", "nb") is False
    assert (
        cast("paper_experiment", "007", "str", "nb") == "007"
    )  # str keeps the text (papermill's -r)
    assert cast("spec", "{zeta_min: 0.8, settling_s: 2}", "dict", "nb") == {
        "zeta_min": 0.8,
        "settling_s": 2,
    }
    assert cast("structures", "[one_zero]", "list", "nb") == ["one_zero"]
    for name, text, kind in (
        ("max_order", "4.5", "int"),
        ("max_order", "True", "int"),
        ("confidence", "True", "float"),
        ("full_model_spec", "1", "bool"),
        ("spec", "[1, 2]", "dict"),
    ):
        with pytest.raises(ParameterError, match=f"parameter '{name}' of nb must be {kind}"):
            cast(name, text, kind, "nb")


@pytest.mark.parametrize(
    "name, expected",
    [
        ("ch4_harvard_ssa", ["01", "02"]),
        ("ch5_fingers", ["01"]),
        ("ch5_closed_loop", ["03"]),
        ("ch7_soft_finger", ["04", "05"]),
        ("ch6_multilink", ["04", "05", "07", "08"]),
        ("ch7_free_motion", ["06", "09"]),
    ],
)
def test_each_shipped_main_dataset_runs_the_notebooks_that_reproduce_it(name, expected):
    """What `make reproduce` runs: every notebook on its shipped default dataset, nothing else."""
    from kinesthetic.io import load_setup

    steps = chain.plan(RAW_DIR / name, load_setup(RAW_DIR / name))
    assert [s.key for s in steps if s.applies] == expected


def test_the_leak_scan_finds_a_dataset_name_but_not_a_parameter_that_contains_one():
    assert _names_in("read data/raw/ch7_orientations/runs.csv") == ["ch7_orientations"]
    assert _names_in("no raw_dir_ch7_orientations given") == []


def test_the_running_notebook_is_saved_at_most_once_a_second_and_at_start_failure_and_end(
    tmp_path, monkeypatch
):
    """kinesthetic.run.checkpoint: papermill's manager saves at every cell's start and end; the
    run command's saves a running notebook only when EVERY_S has passed since the last save, and
    always when it starts, when a cell fails and when it ends. Time is the manager's clock."""
    from datetime import UTC, datetime, timedelta

    import papermill.engines as engines

    from kinesthetic.run import checkpoint

    saves, clock = [], [0.0]
    monkeypatch.setattr(engines, "write_ipynb", lambda nb, path: saves.append(clock[0]))
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    monkeypatch.setattr(checkpoint._Manager, "now", lambda self: t0 + timedelta(seconds=clock[0]))
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1") for _ in range(6)])
    nb.metadata.papermill = {}  # as papermill.execute_notebook prepares it
    man = checkpoint._Manager(nb, output_path=str(tmp_path / "out.ipynb"), progress_bar=False)
    man.notebook_start()
    for k, cell in enumerate(nb.cells):  # each cell takes 0.3 s
        man.cell_start(cell, k)
        clock[0] += 0.3
        if k == 4:
            man.cell_exception(cell, k)
        man.cell_complete(cell, k)
    man.notebook_complete()
    # the start (0 s); cell 3's end (1.2 s, the first start or end ≥ 1 s after 0); the failed
    # cell 4's end (1.5 s); cell 5's end (1.8 s) is within 1 s of it; the notebook's end (1.8 s)
    assert saves == pytest.approx([0.0, 1.2, 1.5, 1.8])
    assert checkpoint.EVERY_S == 1.0

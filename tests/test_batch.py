"""kinesthetic.run.batch on a real LocalCluster of 2 worker processes on loopback (no mocks)."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from kinesthetic.run import batch


@pytest.fixture(scope="module")
def client():
    with batch.cluster(None, workers=2) as c:
        yield c


def test_items_run_on_two_workers_and_write_their_folders(client, tmp_path):
    items = [
        batch.Item(
            f"arl_h{h}", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": float(h), "k": 0.5}
        )
        for h in (3, 4, 5)
    ]
    man = batch.run_items(items, tmp_path, client=client, progress=False)
    assert [m["status"] for m in man] == ["ok"] * 3
    assert json.loads((tmp_path / "arl_h4" / "result.json").read_text()) == pytest.approx(
        168.0, rel=0.01
    )
    assert {p.name for p in tmp_path.iterdir()} == {
        "arl_h3",
        "arl_h4",
        "arl_h5",
    }  # no temporary folders left
    assert len({m["pid"] for m in man}) >= 1 and all(len(m["kwargs_sha256"]) == 64 for m in man)


def test_a_failing_item_is_reported_and_leaves_no_folder(client, tmp_path):
    items = [
        batch.Item("bad", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": -1.0}),
        batch.Item("good", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": 4.0}),
    ]
    man = batch.run_items(items, tmp_path, client=client, progress=False)
    assert (
        man[0]["status"] == "failed"
        and "need h > 0" in man[0]["error"]
        and man[1]["status"] == "ok"
    )
    assert not (tmp_path / "bad").exists() and (tmp_path / "good" / "result.json").exists()


def test_an_existing_scheduler_is_used_by_its_address(client, tmp_path):
    address = client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    man = batch.run_items(
        [batch.Item("one", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": 5.0})],
        tmp_path,
        scheduler=address,
        progress=False,
    )
    assert man[0]["status"] == "ok"


def test_duplicate_names_and_bad_functions_are_refused(client, tmp_path):
    with pytest.raises(ValueError, match="distinct"):
        batch.run_items([batch.Item("a", "x:y"), batch.Item("a", "x:y")], tmp_path, client=client)
    man = batch.run_items(
        [batch.Item("nofn", "kinesthetic.run.montecarlo", {})],
        tmp_path,
        client=client,
        progress=False,
    )
    assert man[0]["status"] == "failed" and "package.module:function" in man[0]["error"]


def _kinesthetic(*args) -> tuple[int, str]:
    """``python -m kinesthetic ARGS`` called in this process (its exit status and stderr): the
    workers already hold the imports, and no interpreter starts per command."""
    from kinesthetic.__main__ import main

    with contextlib.redirect_stderr(io.StringIO()) as err:
        code = main([str(a) for a in args])
    return code, err.getvalue()


def test_the_batch_command_runs_the_chain_over_datasets_on_a_given_scheduler(client, tmp_path):
    import numpy as np
    import pandas as pd

    rng = np.random.default_rng(8)
    for name, slope in (
        ("finger_a", 0.9),
        ("finger_b", 1.3),
    ):  # two fingers of a kind the lab never made
        folder = tmp_path / name
        folder.mkdir()
        rows = [
            {
                "finger": name,
                "condition": "free",
                "object": "",
                "pressure_kpa": p,
                "R_curv_kohm": 40 + slope * p + rng.normal(0, 0.2),
            }
            for p in np.linspace(0, 50, 6)
            for _ in range(3)
        ]
        pd.DataFrame(rows).to_csv(folder / "characterization.csv", index=False)
    out = tmp_path / "out"
    done = _kinesthetic(
        "batch",
        "run",
        tmp_path / "finger_a",
        tmp_path / "finger_b",
        "--out",
        out,
        "--scheduler",
        client.scheduler.address,
    )
    assert done[0] == 0, done[1][-2000:]
    for name, slope in (("finger_a", 0.9), ("finger_b", 1.3)):
        result = json.loads((out / name / "result.json").read_text())
        assert [n["status"] for n in result["notebooks"] if n["name"].startswith("01")] == ["ok"]
        fits = json.loads(
            (out / name / "run" / "processed" / "01_static_fits_lyapunov.json").read_text()
        )["fits"]
        fit = fits[name]["curvature/free"]
        mid_slope = (
            np.polyval(np.polyder(fit["coefficients"]), 25.0) if fit["model"] == "poly" else None
        )
        assert mid_slope == pytest.approx(slope, abs=0.05)  # the slope of the line it was made from


def test_the_montecarlo_command_on_a_given_scheduler(client, tmp_path):
    from kinesthetic.control.controllers import DiscreteController, to_entry

    pi = DiscreteController([0.15, -0.12], [1.0, -1.0], 0.1, u_min=0.0, u_max=3.0)
    setup = {
        "controllers": {"pi": to_entry(pi)},
        "thresholds": {"sinusoid": 9.0},
        "actuator": {"p_min": 0, "p_max": 3},
        "references": {"sinusoid": {"low": 5.0, "high": 20.0, "period_s": 3.0, "lead_in_s": 1.0}},
        "extra": {
            "plant": {"num": [0.8], "den": [1.0, -0.9], "h_s": 0.1},
            "noise": {"noise_std": 0.6, "ripple_inflate_kpa": 0.0, "ripple_deflate_kpa": 0.0},
        },
    }
    (tmp_path / "finger").mkdir()
    (tmp_path / "finger" / "setup.json").write_text(json.dumps(setup))
    done = _kinesthetic(
        "batch",
        "montecarlo",
        tmp_path / "finger",
        "--runs",
        300,
        "--chunk",
        100,
        "--duration",
        12,
        "--settled",
        3,
        "--out",
        tmp_path / "mc",
        "--scheduler",
        client.scheduler.address,
    )
    assert done[0] == 0, done[1][-2000:]
    study = json.loads((tmp_path / "mc" / "montecarlo.json").read_text())["study"]["sinusoid"]
    assert study["runs"] == 300 and study["rate"] == pytest.approx(study["alarms"] / 300)
    assert len(list((tmp_path / "mc" / "items").iterdir())) == 3
    bad = _kinesthetic("batch", "montecarlo", tmp_path, "--runs", 10)  # no setup.json there
    assert bad[0] == 2 and "simulating the declared finger needs" in bad[1]


def test_an_item_folder_is_replaced_only_when_its_manifest_lists_everything(tmp_path):
    """execute_item in this process: the second run replaces the first; a user's file stops it."""
    from kinesthetic.run import manifest as files

    item = batch.Item("arl", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": 3.0, "k": 0.5})
    batch.execute_item(item, str(tmp_path))
    sealed = json.loads((tmp_path / "arl" / "manifest.json").read_text())
    assert set(sealed["outputs"]) == {"result.json"} and files.foreign(tmp_path / "arl") == []
    batch.execute_item(item, str(tmp_path))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arl"]  # the earlier one emptied, gone
    (tmp_path / "arl" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match=r"notes\.txt \(not written by the run\)"):
        batch.execute_item(item, str(tmp_path))
    assert (tmp_path / "arl" / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arl"]  # nothing ran

"""kinesthetic.batch on a real LocalCluster of 2 worker processes on loopback (no mocks)."""

from __future__ import annotations

import json

import pytest

from kinesthetic import batch


@pytest.fixture(scope="module")
def client():
    with batch.cluster(None, workers=2) as c:
        yield c


def test_items_run_on_two_workers_and_write_their_folders(client, tmp_path):
    items = [batch.Item(f"arl_h{h}", "kinesthetic.montecarlo:cusum_arl", {"h": float(h), "k": 0.5}) for h in (3, 4, 5)]
    man = batch.run_items(items, tmp_path, client=client, progress=False)
    assert [m["status"] for m in man] == ["ok"] * 3
    assert json.loads((tmp_path / "arl_h4" / "result.json").read_text()) == pytest.approx(168.0, rel=0.01)
    assert {p.name for p in tmp_path.iterdir()} == {"arl_h3", "arl_h4", "arl_h5"}  # no temporary folders left
    assert len({m["pid"] for m in man}) >= 1 and all(len(m["kwargs_sha256"]) == 64 for m in man)


def test_a_failing_item_is_reported_and_leaves_no_folder(client, tmp_path):
    items = [batch.Item("bad", "kinesthetic.montecarlo:cusum_arl", {"h": -1.0}),
             batch.Item("good", "kinesthetic.montecarlo:cusum_arl", {"h": 4.0})]
    man = batch.run_items(items, tmp_path, client=client, progress=False)
    assert man[0]["status"] == "failed" and "need h > 0" in man[0]["error"] and man[1]["status"] == "ok"
    assert not (tmp_path / "bad").exists() and (tmp_path / "good" / "result.json").exists()


def test_an_existing_scheduler_is_used_by_its_address(client, tmp_path):
    address = client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    man = batch.run_items([batch.Item("one", "kinesthetic.montecarlo:cusum_arl", {"h": 5.0})], tmp_path,
                          scheduler=address, progress=False)
    assert man[0]["status"] == "ok"


def test_duplicate_names_and_bad_functions_are_refused(client, tmp_path):
    with pytest.raises(ValueError, match="distinct"):
        batch.run_items([batch.Item("a", "x:y"), batch.Item("a", "x:y")], tmp_path, client=client)
    man = batch.run_items([batch.Item("nofn", "kinesthetic.montecarlo", {})], tmp_path, client=client, progress=False)
    assert man[0]["status"] == "failed" and "package.module:function" in man[0]["error"]

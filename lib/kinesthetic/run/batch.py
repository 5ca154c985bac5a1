"""Embarrassingly parallel work on a Dask cluster: each item one function call, its own folder.

An :class:`Item` names a function (``"module:function"``) and its keyword arguments: one chunk
of Monte-Carlo runs (:mod:`kinesthetic.run.montecarlo`), or the notebook chain on one dataset
(:func:`dataset_item`, the ``python -m kinesthetic run`` of :mod:`kinesthetic.run`). A
function that takes ``item_dir`` gets the item's (temporary) folder to write files of its own.
:func:`run_items` maps the items over a ``dask.distributed`` client —
a ``LocalCluster`` sized to the machine by default, or an existing scheduler
(``scheduler="tcp://host:port"``) — with a progress bar over the items. Each item writes
``<out>/<name>/result.json`` and ``manifest.json`` (listing every file of the folder) atomically
(a temporary folder renamed at the end; an earlier folder of the item is replaced only when its
manifest lists everything in it); an item that fails is retried once, then reported with its
error, and leaves no folder (what it wrote goes to ``<name>.failed``). The function runs on the
worker, so only the item (a name and JSON-able arguments) crosses the network.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import json
import logging
import os
import platform
import tempfile
import time
import uuid
import warnings
from collections.abc import Iterable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from kinesthetic.io.results import to_jsonable
from kinesthetic.paths import resolve

__all__ = [
    "Item",
    "cluster",
    "run_items",
    "execute_item",
    "dataset_item",
    "run_dataset",
    "read_results",
]


@dataclass(frozen=True)
class Item:
    """One work item: ``function`` ("package.module:name") called with ``kwargs``; ``name`` is its folder."""

    name: str
    function: str
    kwargs: dict = field(default_factory=dict)


def _function(function: str):
    module, _, name = function.partition(":")
    if not name:
        raise ValueError(f"Item.function={function!r}: expected 'package.module:function'")
    return getattr(importlib.import_module(module), name)


def execute_item(item: Item, out_dir: str) -> dict:
    """Run ``item`` and write its folder atomically; return its manifest (runs on a worker).

    The folder's ``manifest.json`` lists every file in it (:func:`kinesthetic.run.manifest.seal`);
    an existing ``<out>/<name>`` is replaced only when its manifest lists everything in it, and
    is then moved aside and emptied of those files only (:func:`kinesthetic.run.manifest.install`).

    Raises:
        ValueError: ``<out>/<name>`` holds files its manifest does not list (before the item runs).
    """
    from kinesthetic.run import manifest as files

    target = Path(out_dir) / item.name
    if target.exists() and (
        not target.is_dir() or (any(target.iterdir()) and files.foreign(target))
    ):
        unknown = files.foreign(target) if target.is_dir() else ["it is a file"]
        raise ValueError(
            f"{target} is not only an earlier item's output ({'; '.join(unknown[:5])}): "
            "it is never replaced; move it away or choose another --out"
        )
    fn = _function(item.function)  # the import is not part of the item's wall time
    tmp = Path(tempfile.mkdtemp(prefix=f".{item.name}.", dir=out_dir))
    kwargs = dict(item.kwargs)
    if (
        "item_dir" in inspect.signature(fn).parameters
    ):  # the function writes files of its own into the item
        kwargs["item_dir"] = str(tmp)
    t0 = time.perf_counter()
    try:
        result = fn(**kwargs)
    except BaseException as exc:
        if any(tmp.iterdir()):  # keep what the item wrote (e.g. the failed notebook) for reading
            files.seal(
                tmp,
                {"name": item.name, "status": "failed", "error": f"{type(exc).__name__}: {exc}"},
                files.BATCH_WRITER,
            )
            files.install(tmp, Path(out_dir) / f"{item.name}.failed")
        else:
            tmp.rmdir()
        raise
    wall = time.perf_counter() - t0
    kwargs_json = json.dumps(to_jsonable(item.kwargs), sort_keys=True)
    manifest = {
        "name": item.name,
        "function": item.function,
        "kwargs_sha256": hashlib.sha256(kwargs_json.encode()).hexdigest(),
        "wall_s": wall,
        "host": platform.node(),
        "pid": os.getpid(),
        "status": "ok",
    }
    try:
        (tmp / "result.json").write_text(
            json.dumps(to_jsonable(result), allow_nan=False) + "\n", encoding="utf-8"
        )
        files.seal(tmp, manifest, files.BATCH_WRITER)
        aside, left = files.install(tmp, target)
        if left:
            warnings.warn(
                f"the previous {target} was moved to {aside} and kept there: it holds "
                f"{', '.join(left[:5])}, which its manifest does not list",
                stacklevel=2,
            )
    finally:
        if tmp.exists():
            files.remove_written(tmp)
    return manifest


def dataset_item(
    name: str,
    dataset: str,
    parameters: Sequence[Sequence[str]] = (),
    only: Sequence[str] | None = None,
) -> Item:
    """An item that runs ``python -m kinesthetic run`` on ``dataset`` (its whole chain, or ``only``
    some notebooks) with ``-p`` ``parameters``; the run's output folder is the item's ``run/``."""
    return Item(
        name,
        "kinesthetic.run.batch:run_dataset",
        {
            "dataset": str(dataset),
            "parameters": [list(p) for p in parameters],
            "only": list(only) if only else None,
        },
    )


def run_dataset(
    dataset: str, parameters: Sequence[Sequence[str]], only: Sequence[str] | None, item_dir: str
) -> dict:
    """Run the chain on ``dataset`` into ``<item_dir>/run`` (:mod:`kinesthetic.run`); its notebooks' statuses."""
    from kinesthetic.run.execute import execute, prepare

    out = execute(prepare(dataset, Path(item_dir) / "run", parameters, only), progress=False)
    record = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    return {
        "dataset": str(dataset),
        "output": "run",
        "notebooks": [{k: n[k] for k in ("name", "status", "wall_s")} for n in record["notebooks"]],
    }


@contextmanager
def cluster(scheduler: str | None = None, workers: int | None = None, *, processes: bool = True):
    """A ``dask.distributed`` client: connected to ``scheduler`` ("tcp://host:port"), or to a new
    ``LocalCluster`` of ``workers`` processes (default: the machine's cores), one thread each, on
    loopback, closed on exit; ``processes=False``: the workers are threads of this process,
    reached in-process (no interpreters to start: for items that are short numpy calls)."""
    from dask.distributed import Client, LocalCluster

    local = None
    if scheduler is None:
        local = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=processes,
            dashboard_address=":0",
            **({"host": "127.0.0.1"} if processes else {}),
            silence_logs=logging.ERROR,
        )
    client = Client(local if local is not None else scheduler)
    try:
        yield client
    finally:
        client.close()
        if local is not None:
            local.close()


def run_items(
    items: Sequence[Item],
    out_dir: str | os.PathLike,
    *,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    retries: int = 1,
    progress: bool = True,
) -> list[dict]:
    """Map ``items`` over a Dask cluster; return one manifest per item (``status`` ok or failed).

    Args:
        items: the work items (distinct names).
        out_dir: the folder that receives one sub-folder per successful item.
        client: a client of :func:`cluster` to reuse; None opens ``cluster(scheduler, workers)``
            for this call.
        retries: how often a failed item is tried again (on any worker) before it is reported.
        progress: a tqdm bar over the items.

    Raises:
        ValueError: duplicate item names.
    """
    names = [it.name for it in items]
    if len(set(names)) != len(names):
        raise ValueError(
            f"run_items: item names must be distinct; repeated: {sorted({n for n in names if names.count(n) > 1})}"
        )
    if client is None:
        with cluster(scheduler, workers) as own:
            return run_items(items, out_dir, client=own, retries=retries, progress=progress)
    from dask.distributed import as_completed
    from tqdm import tqdm

    out = resolve(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    futures = {
        client.submit(
            execute_item,
            it,
            str(out),
            key=f"item-{it.name}-{uuid.uuid4().hex[:8]}",
            retries=retries,
            pure=False,
        ): it
        for it in items
    }
    manifests = {}
    for fut in tqdm(as_completed(futures), total=len(futures), disable=not progress, desc="items"):
        it = futures[fut]
        if fut.status == "error":
            manifests[it.name] = {
                "name": it.name,
                "function": it.function,
                "status": "failed",
                "error": f"{type(fut.exception()).__name__}: {fut.exception()}",
            }
        else:
            manifests[it.name] = fut.result()
    return [manifests[n] for n in names]


def read_results(out_dir: str | os.PathLike, names: Iterable[str]) -> list[dict]:
    """The ``result.json`` of each named item folder under ``out_dir``."""
    base = resolve(out_dir)
    return [json.loads((base / n / "result.json").read_text(encoding="utf-8")) for n in names]

"""Warm kernels (kinesthetic.run.warm_kernel) behave as fresh ones.

Each test starts the "python3" kernel through jupyter_client, as papermill and nbval do, and asks
it about itself: pre-imported third-party modules but no kinesthetic, the requester's working
folder, environment and arguments, its own random state, interrupts and shutdown; a request whose
import-time settings differ gets a fresh kernel; ``--with`` gives a command warm kernels.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest
from jupyter_client.manager import start_new_kernel

from kinesthetic.paths import ROOT

WARM_KERNEL = ROOT / "lib" / "kinesthetic" / "run" / "warm_kernel.py"

pytestmark = pytest.mark.skipif(
    os.environ.get("KINESTHETIC_WARM_KERNELS", "0") == "0",
    reason="warm kernels are off (KINESTHETIC_WARM_KERNELS=0): nothing to check",
)

REPORT = """
import json, os, sys
import numpy as np
print(json.dumps({
    "pid": os.getpid(), "cwd": os.getcwd(), "marker": os.environ.get("WARM_KERNEL_MARKER"),
    "warm": "control" in sys.modules, "kinesthetic": any(m.startswith("kinesthetic") for m in sys.modules),
    "argv": sys.argv[1:], "draw": np.random.rand(),
}))
"""


def _stdout(client, code: str, timeout: float = 30) -> tuple[str, dict]:
    text = []

    def hook(msg):
        if msg["msg_type"] == "stream" and msg["content"]["name"] == "stdout":
            text.append(msg["content"]["text"])

    reply = client.execute_interactive(code, output_hook=hook, timeout=timeout)
    return "".join(text), reply["content"]


def _server_env() -> dict:
    """This environment with the import-time settings the server started with: libraries that
    other tests run in this process may have changed them (distributed's Nanny sets the BLAS
    thread counts), and a request must match them to be served."""
    started = json.loads(Path(os.environ["KINESTHETIC_WARM_KERNELS"] + ".env").read_text())
    kept = {k: v for k, v in os.environ.items() if k not in started}
    return kept | {k: v for k, v in started.items() if v is not None}


def _report(cwd: Path, **env) -> dict:
    manager, client = start_new_kernel(
        kernel_name="python3", cwd=str(cwd), env={**_server_env(), **env}
    )
    launcher = manager.provisioner.process
    try:
        report = json.loads(_stdout(client, REPORT)[0])
    finally:
        client.stop_channels()
        manager.shutdown_kernel()  # a shutdown request: the kernel exits, then its launcher
    return {**report, "launcher_pid": launcher.pid, "launcher_status": launcher.returncode}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"  # a zombie has exited


def _skip_if_not_serving(report: dict) -> None:
    note = Path(os.environ["KINESTHETIC_WARM_KERNELS"] + ".not-serving")
    if not report["warm"] and note.exists():
        pytest.skip(note.read_text())


def test_a_warm_kernel_has_the_stack_but_not_the_code_under_test(tmp_path):
    report = _report(tmp_path, WARM_KERNEL_MARKER="seen")
    _skip_if_not_serving(report)
    assert report["warm"] is True
    assert report["kinesthetic"] is False
    assert report["cwd"] == str(tmp_path)
    assert report["marker"] == "seen"
    assert report["argv"][0] == "-f" and report["argv"][1].endswith(".json")
    assert report["pid"] != report["launcher_pid"]  # forked by the server, relayed by the launcher
    assert report["launcher_status"] == 0  # the kernel's own exit status, not a kill


def test_two_warm_kernels_draw_different_random_numbers(tmp_path):
    draws = {_report(tmp_path)["draw"] for _ in range(2)}
    assert len(draws) == 2


def test_other_import_time_settings_get_a_fresh_kernel(tmp_path):
    threads = "3" if _server_env().get("OPENBLAS_NUM_THREADS") != "3" else "2"
    report = _report(tmp_path, OPENBLAS_NUM_THREADS=threads)
    assert report["warm"] is False
    assert report["pid"] == report["launcher_pid"]  # ipykernel_launcher exec'd in place


def _wait_for_output(client, msg_id: str, text: str, timeout: float = 60) -> None:
    """Read iopub until the cell ``msg_id`` prints ``text``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = client.get_iopub_msg(timeout=timeout)
        if (
            msg["parent_header"].get("msg_id") == msg_id
            and msg["msg_type"] == "stream"
            and text in msg["content"]["text"]
        ):
            return
    raise TimeoutError(f"the kernel did not print {text!r} within {timeout} s")


def test_interrupt_reaches_the_kernel_and_shutdown_leaves_no_process(tmp_path):
    manager, client = start_new_kernel(kernel_name="python3", cwd=str(tmp_path), env=_server_env())
    try:
        pid = int(_stdout(client, "import os; print(os.getpid())")[0])
        # a minute of short sleeps, not one long one: a SIGINT landing after "sleeping" is printed
        # but before the sleep's system call starts (the print's hand-off to the iopub thread,
        # the GIL's) is only recorded by Python, which acts on it when that call returns (CPython's
        # time.sleep, not the relay): a 60 s sleep swallows the interrupt, a 0.1 s one delays it
        sleeping = client.execute(
            "import time\nprint('sleeping', flush=True)\nfor _ in range(600):\n    time.sleep(0.1)"
        )
        _wait_for_output(client, sleeping, "sleeping")  # interrupt the cell, not its set-up
        started = time.monotonic()
        manager.interrupt_kernel()
        reply = client.get_shell_msg(timeout=20)["content"]
        assert reply["status"] == "error" and reply["ename"] == "KeyboardInterrupt"
        assert time.monotonic() - started < 20
        assert _stdout(client, "print(6 * 7)")[0].strip() == "42"  # still alive after it
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    deadline = time.monotonic() + 10
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(pid)


def _child(args: list[str], cwd: Path, env: dict) -> subprocess.CompletedProcess:
    """``python ARGS`` in ``cwd``; it must succeed."""
    done = subprocess.run(
        [sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done


def test_with_runs_a_command_whose_notebooks_get_warm_kernels(tmp_path):
    """``warm_kernel.py --with COMMAND``, as ``make reproduce`` runs its datasets: a server of its
    own (this session's is hidden from it), the command's notebook kernels forked from it."""
    nb = nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_code_cell("import sys\nprint('control' in sys.modules)")]
    )
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, tmp_path / "in.ipynb")
    env = {
        k: v
        for k, v in _server_env().items()
        if k not in ("KINESTHETIC_WARM_KERNELS", "JUPYTER_PATH")
    }
    papermill = [sys.executable, "-m", "papermill", "in.ipynb", "out.ipynb", "-k", "python3"]
    _child([str(WARM_KERNEL), "--with", *papermill], tmp_path, env)
    out = nbformat.read(tmp_path / "out.ipynb", as_version=4)
    assert out.cells[0].outputs[0]["text"].strip() == "True"


ASK_WARM = """
import nbformat, papermill, sys
from kinesthetic.run import warm_kernel
print("server", warm_kernel.ensure_server())
nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import sys; print('control' in sys.modules)")])
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nbformat.write(nb, "in.ipynb")
papermill.execute_notebook("in.ipynb", "out.ipynb", kernel_name="python3", progress_bar=False)
print("warm", nbformat.read("out.ipynb", as_version=4).cells[0].outputs[0]["text"].strip())
"""


@pytest.mark.parametrize("setting", [None, "0"], ids=["on", "off"])
def test_ensure_server_gives_the_process_warm_kernels_unless_turned_off(tmp_path, setting):
    """The run command's chains (``ensure_server``): with no server set, one of its own, reached
    through the python3 kernelspec's provisioner; ``KINESTHETIC_WARM_KERNELS=0``: fresh kernels."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("KINESTHETIC_WARM_KERNELS", "JUPYTER_PATH")
        and not k.endswith("_NUM_THREADS")  # unset: ensure_server makes them 1
    }
    if setting is not None:
        env["KINESTHETIC_WARM_KERNELS"] = setting
    done = _child(["-c", ASK_WARM], tmp_path, env)
    expected = "True" if setting is None else "False"
    assert f"server {expected}" in done.stdout and f"warm {expected}" in done.stdout, done.stdout

"""Every committed notebook opens in JupyterLab in a real (headless) Chromium.

One JupyterLab server (this interpreter's, on a free loopback port with a random token, no
network: no news, no update check) and one browser serve the whole module. Per notebook: the
rendered cell count equals the notebook's, the committed figures are <img> elements that loaded,
no error dialog, the kernel starts and executes the first code cell. A screenshot (the title, and
the first figure below it) lands in figures/lab/<notebook>.png. The notebook files are never
saved (autosave off; checked by hash).

Needs the Debian packages chromium and chromium-driver (.ci/run installs them as root); without
them the test skips and says so when not root, and fails when root (CI must not skip it).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import nbformat
import pytest

from kinesthetic.paths import FIGURES_DIR, ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
SHOTS = FIGURES_DIR / "lab"
TIMEOUT_S = 90

# JupyterLab user settings for the test profile: every cell attached to the DOM, no autosave,
# no news / update check (both would reach the network).
SETTINGS = {
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
    "@jupyterlab/apputils-extension/notification": {"fetchNews": "false", "checkForUpdates": False},
}
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--window-size=1400,1000",
]


def _browser() -> tuple[str, str]:
    chromium = next(
        filter(None, map(shutil.which, ("chromium", "chromium-browser", "google-chrome"))), None
    )
    driver = shutil.which("chromedriver")
    if chromium and driver:
        return chromium, driver
    missing = ", ".join(n for n, p in (("chromium", chromium), ("chromedriver", driver)) if not p)
    reason = f"JupyterLab browser test needs {missing} (Debian: apt-get install chromium chromium-driver)"
    if os.geteuid() == 0:
        pytest.fail(reason + "; running as root, so .ci/run should have installed them")
    pytest.skip(reason + "; not root, so not installed here")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_server(proc: subprocess.Popen, url: str, log) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            log.seek(0)
            raise RuntimeError(
                f"jupyter lab exited with {proc.returncode}:\n{log.read().decode()[-3000:]}"
            )
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f"jupyter lab did not answer {url} within {TIMEOUT_S} s")


# _wait's loop, run in the page: the JS expression is evaluated every 50 ms until it returns a
# truthy value (an object: with a truthy ok) or the time is up; the last value is returned, and an
# exception ends the loop at once (as a value with its message)
POLL = """
const done = arguments[arguments.length - 1];
const [check, args, deadline] = [new Function(arguments[0]), arguments[1], Date.now() + arguments[2]];
const step = () => {
  let value;
  try { value = check.apply(null, args); } catch (e) { done({ok: false, error: String(e)}); return; }
  const ok = !!value && (typeof value !== 'object' || !!value.ok);
  if (ok || Date.now() > deadline) done(value); else setTimeout(step, 50);
};
step();
"""


def _wait(driver, script: str, what: str, *args):
    """Wait in the page until a JS expression returns a truthy value; fail with its last value."""
    value = driver.execute_async_script(POLL, script, list(args), (TIMEOUT_S - 5) * 1000)
    if value and (not isinstance(value, dict) or value.get("ok")):
        return value
    raise AssertionError(f"{what}: not reached within {TIMEOUT_S} s (last state {value!r})")


RESTORED = """
const done = arguments[arguments.length - 1];
window.jupyterapp.restored.then(() => { window.jupyterapp.shell.collapseLeft(); done(true); });
"""
OPEN = """
const done = arguments[arguments.length - 1];
window.jupyterapp.commands.execute('docmanager:open', {path: arguments[0]})
  .then(w => w.context.ready.then(() => done(w.id)), e => done('error: ' + e));
"""
RENDERED = """
const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
if (!panel) return {ok: false, state: 'no notebook panel'};
const cells = panel.querySelectorAll('.jp-Notebook .jp-Cell');
const imgs = [...panel.querySelectorAll('.jp-OutputArea-output img')];
const loaded = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
return {ok: cells.length === arguments[0] && loaded >= arguments[1], cells: cells.length,
        imgs: imgs.length, loaded: loaded};
"""
TITLE = """
const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
const cell = panel && panel.querySelector('.jp-MarkdownCell .jp-RenderedMarkdown');
const text = cell ? cell.innerText : '';
return {ok: text.includes(arguments[0]), text: text.slice(0, 200)};
"""
FRAMES = "const done = arguments[0]; requestAnimationFrame(() => requestAnimationFrame(() => done(true)));"
DIALOGS = "return [...document.querySelectorAll('.jp-Dialog')].map(d => d.innerText.slice(0, 300));"
# The panel is found by the id docmanager:open returned, and the commands are given it
# (widgetId): headless Chromium may leave nothing focused, so shell.currentWidget can be null.
PANEL = "[...window.jupyterapp.shell.widgets('main')].find(w => w.id === arguments[0])"
RUN_FIRST_CODE_CELL = f"""
const done = arguments[arguments.length - 1];
(async () => {{
  const app = window.jupyterapp;
  const panel = {PANEL};
  const target = {{widgetId: panel.id}};
  await panel.sessionContext.ready;
  const nb = panel.content;
  const index = nb.widgets.findIndex(c => c.model.type === 'code');
  nb.activeCellIndex = index;
  nb.deselectAll();
  await app.commands.execute('notebook:clear-cell-output', target);  // execution count back to none
  const before = nb.widgets[index].model.executionCount;
  await app.commands.execute('notebook:run-cell', target);
  done({{index: index, before: before, kernel: panel.sessionContext.session.kernel.name}});
}})().catch(e => done({{error: String(e)}}));
"""
FIRST_CELL_STATE = f"""
const panel = {PANEL};
const cell = panel.content.widgets[arguments[1]];
const kernel = panel.sessionContext.session.kernel;
const outputs = cell.model.outputs.toJSON();
return {{ok: cell.model.executionCount === 1 && kernel.status === 'idle', count: cell.model.executionCount,
        status: kernel.status,
        errors: outputs.filter(o => o.output_type === 'error').map(o => o.ename + ': ' + o.evalue),
        prompt: cell.node.querySelector('.jp-InputPrompt').innerText}};
"""
CLOSE = f"""
const done = arguments[arguments.length - 1];
const panel = {PANEL};
panel.sessionContext.shutdown().then(() => {{
  panel.context.model.dirty = false;  // the cleared output is never saved: the file stays as committed
  panel.dispose();  // closed without the save prompt
  done(true);
}}, e => done(String(e)));
"""


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    chromium, chromedriver = _browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    tmp = tmp_path_factory.mktemp("lab")
    for plugin, values in SETTINGS.items():
        f = tmp / "settings" / f"{plugin}.jupyterlab-settings"
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(json.dumps(values))
    (tmp / "config").mkdir()
    (tmp / "config" / "jupyter_server_config.json").write_text(
        json.dumps(
            {
                "LabApp": {
                    "news_url": None,
                    "check_for_updates_class": "jupyterlab.NeverCheckForUpdate",
                    "expose_app_in_browser": True,
                },
                "LanguageServerManager": {"autodetect": False},
            }
        )
    )
    env = dict(
        os.environ,
        JUPYTER_CONFIG_DIR=str(tmp / "config"),
        JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
        JUPYTERLAB_SETTINGS_DIR=str(tmp / "settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
    )
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [
        sys.executable,
        "-m",
        "jupyterlab",
        "--no-browser",
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0",
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={ROOT}",
        "--ServerApp.terminals_enabled=False",
    ]
    if os.geteuid() == 0:
        cmd.append("--allow-root")
    log = open(tmp / "server.log", "w+b")
    proc = subprocess.Popen(
        cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
    )
    driver = None
    try:
        base = f"http://127.0.0.1:{port}"
        options = webdriver.ChromeOptions()
        options.binary_location = chromium
        for flag in CHROMIUM_FLAGS + [f"--user-data-dir={tmp / 'chromium'}"]:
            options.add_argument(flag)
        # the browser starts while the server does; the page is asked for once the server answers
        driver = webdriver.Chrome(options=options, service=Service(executable_path=chromedriver))
        driver.set_script_timeout(TIMEOUT_S)
        _wait_for_server(proc, f"{base}/api/status?token={token}", log)
        driver.get(
            f"{base}/lab/workspaces/browser-test?reset&token={token}"
        )  # one page for every notebook
        _wait(
            driver,
            "return !!(window.jupyterapp && document.querySelector('#jp-main-dock-panel'));",
            "JupyterLab's page loaded",
        )
        driver.execute_async_script(RESTORED)
        yield driver
    finally:
        if driver is not None:
            driver.quit()
        if proc.poll() is None:
            os.killpg(
                proc.pid, signal.SIGTERM
            )  # the server's own process group: the server and its kernels
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.close()


def _screenshot(driver, stem: str) -> None:
    """The top of the notebook (its title) above the first figure scrolled into view."""
    from PIL import Image

    driver.execute_script(
        "document.querySelector('.jp-NotebookPanel .jp-WindowedPanel-outer').scrollTop = 0;"
    )
    top = Image.open(io.BytesIO(driver.get_screenshot_as_png()))
    driver.execute_script(
        "document.querySelector('.jp-NotebookPanel .jp-OutputArea-output img')"
        ".scrollIntoView({block: 'center'});"
    )
    driver.execute_async_script(FRAMES)  # the scrolled page painted
    fig = Image.open(io.BytesIO(driver.get_screenshot_as_png()))
    top = top.crop((0, 0, top.width, top.height // 2))
    sheet = Image.new("RGB", (top.width, top.height + 6 + fig.height), "gray")
    sheet.paste(top, (0, 0))
    sheet.paste(fig, (0, top.height + 6))
    SHOTS.mkdir(parents=True, exist_ok=True)
    tmp = SHOTS / f".{stem}.png.tmp"
    sheet.save(tmp, format="PNG")
    tmp.replace(SHOTS / f"{stem}.png")


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_renders_and_runs_in_jupyterlab(lab, nb_path):
    driver = lab
    nb = nbformat.read(nb_path, as_version=4)
    digest = hashlib.sha256(nb_path.read_bytes()).hexdigest()
    rel = nb_path.relative_to(ROOT).as_posix()
    opened = driver.execute_async_script(OPEN, rel)
    assert not opened.startswith("error"), f"{rel}: {opened}"
    try:
        _check_rendered_and_run(driver, nb, rel, nb_path.stem, opened)
    finally:  # closed even when a check failed, so that the next notebook's panel is the one shown
        closed = driver.execute_async_script(CLOSE, opened)
    assert closed is True, f"{rel}: closing it: {closed}"
    assert hashlib.sha256(nb_path.read_bytes()).hexdigest() == digest, (
        f"{rel} was modified by JupyterLab"
    )


def _check_rendered_and_run(driver, nb, rel: str, stem: str, panel_id: str) -> None:
    """The checks of one open notebook (the docstring's list), and its screenshot."""
    n_png = sum(
        "image/png" in o.get("data", {})
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.outputs
    )
    state = _wait(
        driver,
        RENDERED,
        f"{rel}: {len(nb.cells)} cells and ≥ {max(n_png, 1)} loaded figures",
        len(nb.cells),
        max(n_png, 1),
    )
    assert state["cells"] == len(nb.cells)
    assert state["imgs"] >= n_png >= 1, state
    assert (dialogs := driver.execute_script(DIALOGS)) == [], f"{rel}: a dialog opened: {dialogs}"
    title = nb.cells[0].source.splitlines()[0].lstrip("# ").strip()
    _wait(driver, TITLE, f"{rel}: the title {title!r} rendered", title)  # markdown renders async
    _screenshot(driver, stem)

    started = driver.execute_async_script(RUN_FIRST_CODE_CELL, panel_id)
    assert "error" not in started, started
    assert started["kernel"] == "python3" and started["before"] is None, started
    done = _wait(
        driver,
        FIRST_CELL_STATE,
        f"{rel}: kernel idle after executing the first code cell",
        panel_id,
        started["index"],
    )
    assert done["errors"] == [] and done["prompt"].strip() == "[1]:", done
    assert (dialogs := driver.execute_script(DIALOGS)) == [], (
        f"{rel}: a dialog opened while running: {dialogs}"
    )

"""Warm kernels: ipykernel, forked from a server that has already imported the scientific stack.

A fresh kernel starts ipykernel and imports numpy, scipy, pandas, matplotlib and python-control
before its first cell does any work (benchmarks/bench_kernels.py prints how long, fresh and warm).
The run command, ``make test`` and ``make reproduce`` execute many notebooks, so they ask for
warm ones:

- ``python warm_kernel.py --serve SOCKET`` (:func:`start_server`) imports the stack once, then
  forks a kernel for each request and reports its exit status;
- the ``python3`` kernelspec of ``jupyter/kernels/`` beside this file (put first on
  ``JUPYTER_PATH`` by :func:`start_server`) is ipykernel's, with the kernel provisioner
  :class:`kinesthetic.run.kernel_provisioner.WarmKernelProvisioner`: while a server is set
  (``KINESTHETIC_WARM_KERNELS``) it launches ``python warm_kernel.py -f CONNECTION_FILE``
  (:func:`launch`) instead of ``ipykernel_launcher``: a relay that sends its arguments, working
  folder, environment and standard streams to the server, relays every signal it receives to the
  forked kernel's process group, and exits with the kernel's status;
- :func:`ensure_server` starts one server for the process and its children (the run command);
  ``python warm_kernel.py --with COMMAND ...`` runs a command under one (``make reproduce``).

The forked kernel is ipykernel's ``IPKernelApp`` in a session of its own, with the requester's
arguments, folder, environment and streams. Only third-party modules are pre-imported, never
kinesthetic (this file imports the standard library only): the code under test is imported by
each kernel. A request whose import-time settings differ from the server's (``IMPORT_TIME_ENV``),
or no server, gets a fresh ``ipykernel_launcher`` in the same process (``execv``);
``KINESTHETIC_WARM_KERNELS=0`` turns warm kernels off. Written by hand: jupyter_client has no
forking kernel, and multiprocessing's forkserver serves only the process that started it.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import struct
import sys
import threading

SERVER_ENV = "KINESTHETIC_WARM_KERNELS"  # the server's socket path ("0": warm kernels off)
KERNELS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "jupyter")  # on JUPYTER_PATH
# read by these modules when they are imported: a kernel asked for with other values is started fresh
IMPORT_TIME_ENV = (
    "PYTHONPATH",
    "PYTHONHOME",
    "PYTHONWARNINGS",
    "PYTHONNOUSERSITE",
    "OPENBLAS_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "MPLBACKEND",
    "MPLCONFIGDIR",
    "HOME",
    "XDG_CONFIG_HOME",
    "XDG_CACHE_HOME",
    "SCIPY_ARRAY_API",
)
PRELOAD = (
    "numpy",
    "pandas",
    "scipy.interpolate",
    "scipy.ndimage",
    "scipy.optimize",
    "scipy.signal",
    "scipy.stats",
    "matplotlib.pyplot",
    "control",
    "IPython",
    "ipykernel.ipkernel",
    "ipykernel.kernelapp",
    "ipykernel.debugger",  # debugpy: imported by every kernel's init (kernel.json "debugger")
)
RELAYED = (
    signal.SIGINT,
    signal.SIGTERM,
    signal.SIGHUP,
    signal.SIGQUIT,
    signal.SIGUSR1,
    signal.SIGUSR2,
)
INT = struct.Struct("!i")


def _fingerprint(env: dict) -> dict:
    return {"executable": sys.executable, **{k: env.get(k) for k in IMPORT_TIME_ENV}}


def _signal_group(pid: int, signum: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, signum)


def _read_exactly(sock: socket.socket, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            raise EOFError
        data += chunk
    return data


# --- the kernel as jupyter_client launches it -----------------------------------------------


def _fresh_kernel(argv: list[str]) -> None:
    os.execv(sys.executable, [sys.executable, "-m", "ipykernel_launcher", *argv])


def launch(argv: list[str]) -> None:
    """Ask the server for a kernel with ``argv``; relay signals to it; exit with its status."""
    path = os.environ.get(SERVER_ENV)
    if not path:
        _fresh_kernel(argv)
    body = json.dumps({"argv": argv, "cwd": os.getcwd(), "env": dict(os.environ)}).encode()
    message = INT.pack(len(body)) + body
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(path)
        sent = socket.send_fds(sock, [message], [0, 1, 2])
        if sent < len(message):  # not sendall(b""): it sends, and may meet a server that answered
            sock.sendall(message[sent:])
        pid = INT.unpack(_read_exactly(sock, INT.size))[0]
    except (OSError, EOFError):  # no server, or one that does not serve (see serve)
        pid = 0
    if pid == 0:  # 0 also when the server cannot serve this environment
        sock.close()
        _fresh_kernel(argv)
    for signum in RELAYED:
        signal.signal(signum, lambda s, _frame: _signal_group(pid, s))
    try:
        status = INT.unpack(_read_exactly(sock, INT.size))[0]
    except (OSError, EOFError):  # the server died: so does its kernel (ipykernel's parent poller)
        status = 1
    if status < 0:  # killed by a signal: die of the same one, as the kernel did
        signal.signal(-status, signal.SIG_DFL)
        os.kill(os.getpid(), -status)
    sys.exit(status)


# --- the server --------------------------------------------------------------------------------


def _become_kernel(request: dict, fds: list[int], inherited: list, sys_path: list[str]) -> None:
    """In the forked child: turn into ``python -m ipykernel_launcher ARGV``; never returns."""
    import atexit

    import numpy as np

    signal.set_wakeup_fd(-1)
    for obj in inherited:  # sockets and the selector, or the wake-up pipe's file descriptors
        if isinstance(obj, int):
            os.close(obj)
        else:
            obj.close()
    for signum in (signal.SIGCHLD, signal.SIGTERM):
        signal.signal(signum, signal.SIG_DFL)
    os.setsid()
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    import ipykernel_launcher

    sys.argv = [ipykernel_launcher.__file__, *request["argv"]]
    sys.path[:] = sys_path
    np.random.seed()  # numpy's legacy global generator is not reseeded at fork (random's is)
    code = 0
    try:
        from ipykernel import kernelapp

        # its default was read from the server's environment at import: set it from the requester's
        parent = int(os.environ.get("JPY_PARENT_PID") or 0)
        kernelapp.IPKernelApp.launch_instance(parent_handle=parent)
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (stop.code is not None)
    except BaseException:
        import traceback

        traceback.print_exc()
        code = 1
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _receive(conn: socket.socket) -> tuple[dict, list[int]]:
    conn.settimeout(10)
    data, fds, _flags, _addr = socket.recv_fds(conn, 1 << 16, 3)
    if len(data) < INT.size:
        data += _read_exactly(conn, INT.size - len(data))
    size = INT.unpack(data[: INT.size])[0]
    body = data[INT.size :]
    body += _read_exactly(conn, size - len(body))
    conn.settimeout(None)
    return json.loads(body), fds


def serve(path: str) -> None:
    """Listen on ``path`` at once (requesters queue while the imports run), import ``PRELOAD``,
    then fork a kernel per request and report each kernel's exit status to its requester. The
    import-time settings it was started with are in ``path.env``. A
    server left with more than one thread after the imports writes why to ``path.not-serving``
    and stops: its queued and later requesters start fresh kernels."""
    import importlib
    import selectors

    sys_path = sys.path[1:]  # without this script's folder, as ipykernel_launcher's
    fingerprint = _fingerprint(os.environ)
    with open(path + ".env", "w") as f:  # the settings a request must match (for the tests)
        json.dump({k: os.environ.get(k) for k in IMPORT_TIME_ENV}, f)
    # what a fresh kernel has when its notebook imports matplotlib (IPKernelApp.init_gui_pylab)
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    # debugpy's import-time note that Python 3.11's frozen modules may hide breakpoints goes to the
    # server's stderr (the terminal of make reproduce); a forked kernel keeps its requester's setting
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path)
    listener.listen(128)
    for name in PRELOAD:
        importlib.import_module(name)
    threads = len(os.listdir("/proc/self/task"))
    if threads != 1:  # forking a threaded process is unsafe: every request starts fresh
        why = f"{threads} threads after the imports (BLAS threads?): the warm-kernel server does not serve"
        with open(path + ".not-serving", "w") as note:
            note.write(why)
        listener.close()
        os.unlink(path)
        return
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    selector = selectors.DefaultSelector()
    selector.register(listener, selectors.EVENT_READ)
    selector.register(wake_r, selectors.EVENT_READ)
    kernels: dict[int, socket.socket] = {}
    try:
        while True:
            for key, _ in selector.select():
                if key.fileobj is listener:
                    conn, _ = listener.accept()
                    try:
                        request, fds = _receive(conn)
                    except (OSError, EOFError, ValueError):
                        conn.close()
                        continue
                    if _fingerprint(request["env"]) != fingerprint:
                        conn.sendall(INT.pack(0))
                        conn.close()
                        for fd in fds:
                            os.close(fd)
                        continue
                    sys.stdout.flush()
                    sys.stderr.flush()
                    pid = os.fork()
                    if pid == 0:
                        inherited = [listener, selector, wake_r, wake_w, conn, *kernels.values()]
                        _become_kernel(request, fds, inherited, sys_path)
                    for fd in fds:
                        os.close(fd)
                    with contextlib.suppress(
                        OSError
                    ):  # if gone, it is handled as any requester gone
                        conn.sendall(INT.pack(pid))
                    kernels[pid] = conn
                    selector.register(conn, selectors.EVENT_READ, pid)
                elif key.fileobj == wake_r:
                    os.read(wake_r, 4096)
                    for pid, status in _reaped():
                        conn = kernels.pop(pid, None)
                        if conn is not None:
                            selector.unregister(conn)
                            with contextlib.suppress(OSError):
                                conn.sendall(INT.pack(os.waitstatus_to_exitcode(status)))
                            conn.close()
                else:  # the requester went away (SIGKILLed): so does its kernel
                    selector.unregister(key.fileobj)
                    kernels.pop(key.data).close()
                    _signal_group(key.data, signal.SIGKILL)
    finally:
        for pid in kernels:
            _signal_group(pid, signal.SIGKILL)
        os.unlink(path)


def _reaped():
    """The (pid, status) of every child that has exited, without waiting."""
    while True:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:  # no child at all
            return
        if pid == 0:
            return
        yield pid, status


# --- starting and stopping a server ----------------------------------------------------------


def start_server(folder: str):
    """Start a server listening in ``folder``; return it (a ``subprocess.Popen``) and the
    environment variables that send this kernelspec's kernels to it."""
    import subprocess
    import time

    path = os.path.join(folder, "server")
    server = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--serve", path])
    deadline = time.monotonic() + 30
    while not os.path.exists(path) and server.poll() is None:
        if time.monotonic() > deadline:
            server.kill()
            raise TimeoutError(f"warm_kernel: no server listening on {path} within 30 s")
        time.sleep(0.02)
    jupyter_path = os.pathsep.join(filter(None, (KERNELS_DIR, os.environ.get("JUPYTER_PATH"))))
    return server, {SERVER_ENV: path, "JUPYTER_PATH": jupyter_path}


def stop_server(server) -> None:
    server.terminate()
    server.wait(30)


_ENSURE = threading.Lock()  # threaded batch workers may run two chains at once


def ensure_server() -> bool:
    """Warm kernels for this process and its children: start a server unless one is set, or warm
    kernels are off (``KINESTHETIC_WARM_KERNELS=0``); stopped when the process exits. Unset BLAS
    thread counts become 1 (a process with BLAS threads cannot fork safely; the server would not
    serve). Whether kernels asked for from now on are warm."""
    with _ENSURE:
        return _ensure_server()


def _ensure_server() -> bool:
    import atexit
    import shutil
    import tempfile

    if os.environ.get(SERVER_ENV) == "0":
        return False
    if os.environ.get(SERVER_ENV) and os.path.exists(os.environ[SERVER_ENV]):
        return True
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    folder = tempfile.mkdtemp(prefix="kinesthetic-kernels-")
    server, env = start_server(folder)
    os.environ.update(env)

    def stop() -> None:
        stop_server(server)
        shutil.rmtree(folder, ignore_errors=True)

    atexit.register(stop)
    return True


def run_with_server(command: list[str]) -> int:
    """``--with COMMAND ...``: run COMMAND with warm kernels (``make reproduce``); its status."""
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory(prefix="kinesthetic-kernels-") as folder:
        server, env = start_server(folder)
        try:
            return subprocess.call(command, env={**os.environ, **env})
        finally:
            stop_server(server)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--serve"]:
        serve(sys.argv[2])
    elif sys.argv[1:2] == ["--with"]:
        sys.exit(run_with_server(sys.argv[2:]))
    else:
        launch(sys.argv[1:])

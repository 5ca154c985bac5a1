"""The kernel provisioner of the warm ``python3`` kernelspec (:mod:`kinesthetic.run.warm_kernel`).

jupyter_client asks a kernelspec's provisioner to launch each kernel (``kernel.json``
``metadata.kernel_provisioner``; registered under the entry point group
``jupyter_client.kernel_provisioners`` in pyproject.toml). This one is jupyter_client's
``LocalProvisioner`` — a local process managed through ``subprocess.Popen`` — that, while a
warm-kernel server is set in the kernel's environment, launches the server's relay in place of
``python -m ipykernel_launcher``. Without a server it launches the plain kernel.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from jupyter_client.connect import KernelConnectionInfo
from jupyter_client.provisioning import LocalProvisioner

from kinesthetic.run import warm_kernel

__all__ = ["WarmKernelProvisioner", "NAME"]

NAME = "kinesthetic-warm-kernel"  # the entry point's name, as kernel.json gives it
_IPYKERNEL = ["-m", "ipykernel_launcher"]


class WarmKernelProvisioner(LocalProvisioner):
    """``LocalProvisioner`` that forks the kernel from the warm-kernel server when one is set."""

    async def launch_kernel(self, cmd: list[str], **kwargs: Any) -> KernelConnectionInfo:
        env = kwargs.get("env") or os.environ
        server = env.get(warm_kernel.SERVER_ENV)
        if server and server != "0" and cmd[1:3] == _IPYKERNEL:
            cmd = [sys.executable, warm_kernel.__file__, *cmd[3:]]
        return await super().launch_kernel(cmd, **kwargs)

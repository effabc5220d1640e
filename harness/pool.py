"""The local process pool of `harness compare` and `harness sweep`."""

from __future__ import annotations

import os


def _worker_init(parent: int) -> None:
    """Workers die with their parent: a killed sweep leaves no orphans
    (Linux). A parent that died while this worker was still starting is
    caught by the pid check after the death signal is armed."""
    import ctypes
    import signal

    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass
    if os.getppid() != parent:
        os._exit(1)


def process_pool(workers: int):
    """A pool of spawned workers: Drake and the Rust extension are not fork-safe."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"), initializer=_worker_init, initargs=(os.getpid(),))

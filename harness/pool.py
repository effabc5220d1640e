"""The local process pool of `harness compare` and `harness sweep`."""

from __future__ import annotations

import contextlib
import os
import signal
from concurrent.futures import ProcessPoolExecutor

from harness.spec import SpecError

#: Memory one co-simulation process may take, bytes. Measured peaks (max
#: RSS, `paper`): 230 MB for a run without recordings (a sweep's), 350 MB
#: for a corrected run writing its recording and its browser replay (a
#: comparison's).
RUN_MEMORY = 400 * 2**20


def available_memory() -> int | None:
    """The memory the kernel says new processes can have (Linux's
    MemAvailable), bytes; None where it does not say."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_workers(workers: int, runs: int) -> None:
    """Refuse a worker count that cannot run: below one, or more processes
    at once than the memory holds (a pool only starts as many as there are
    runs), which would end in the kernel killing them mid-sweep."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise SpecError("workers", workers, "must be at least 1")
    at_once, free = min(workers, runs), available_memory()
    if free is not None and at_once * RUN_MEMORY > free:
        fit = max(1, free // RUN_MEMORY)
        raise SpecError(
            "workers",
            workers,
            f"{at_once} runs at once need about {at_once * RUN_MEMORY / 2**30:.1f} GB "
            f"({RUN_MEMORY // 2**20} MB each), and this machine has {free / 2**30:.1f} GB available: at most {fit}",
        )


def _worker_init(parent: int, pids) -> None:
    """Workers die with their parent: a killed sweep leaves no orphans
    (Linux). A parent that died while this worker was still starting is
    caught by the pid check after the death signal is armed. Ctrl-C reaches
    the terminal's whole process group: the parent alone acts on it (it
    stops the pool), so a worker does not die mid-run of its own. Each
    worker tells the parent its pid, for `WorkerPool.stop`."""
    import ctypes
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:
        os._exit(1)
    pids.put(os.getpid())


class WorkerPool(ProcessPoolExecutor):
    """A pool of spawned workers for `runs` runs: Drake and the Rust
    extension are not fork-safe. It is sized to the runs it has: its call
    queue holds one slot per worker."""

    def __init__(self, workers: int, runs: int):
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self._worker_pids = ctx.SimpleQueue()
        super().__init__(
            max_workers=max(1, min(workers, runs)),
            mp_context=ctx,
            initializer=_worker_init,
            initargs=(os.getpid(), self._worker_pids),
        )

    def stop(self) -> None:
        """Drop the queued runs and kill the running ones: `shutdown` alone
        would finish every queued run before it let go."""
        pids = []
        while not self._worker_pids.empty():
            pids.append(self._worker_pids.get())
        self.shutdown(wait=False, cancel_futures=True)
        for pid in pids:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)

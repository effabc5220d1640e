"""Where runs are spread: in this process, over local worker processes, or
on Ray. `harness compare`, `harness sweep` and the Python API all come
through `execute`, so a worker count, an interruption and a crashed worker
are handled once.

Drake and the Rust extension are not fork-safe, so local workers are spawned;
they die with their parent. Ctrl-C stops the workers, keeps what finished
(each result was handed to `on_result` as it came) and raises `Interrupted`.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
from collections.abc import Callable, Sequence
from enum import StrEnum
from pathlib import Path

from harness.pool import WorkerPool, check_workers
from harness.spec import SpecError

#: Seconds to reach a Ray cluster's address before giving up.
RAY_CONNECT_TIMEOUT_S = 5.0


class Engine(StrEnum):
    LOCAL = "local"  #: a process pool on this machine
    RAY = "ray"  #: Ray tasks, on a local instance or a cluster (the `ray` extra)


class Interrupted(Exception):
    """Ctrl-C during `execute`: `done` runs finished (and were handed to
    `on_result`), `pending` had not."""

    def __init__(self, done: int, pending: int):
        self.done, self.pending = done, pending
        super().__init__(f"interrupted: {done} runs finished, {pending} not run")


#: Seconds the last Ray engine run spent starting or joining Ray (for `bench sweep`).
last_ray_init_s = 0.0


def default_workers() -> int:
    return os.cpu_count() or 1


def check_engine(engine: Engine | str, workers: int | None, address: str | None, runs: int) -> tuple[Engine, int]:
    """The engine and the worker count for `runs` runs, checked before
    anything runs or is written: None workers are the machine's cores."""
    try:
        engine = Engine(engine)
    except ValueError:
        raise SpecError("engine", engine, f"must be one of {', '.join(e.value for e in Engine)}") from None
    if address and engine is not Engine.RAY:
        raise SpecError("address", address, "needs the ray engine")
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise SpecError("workers", workers, "must be a whole number")
    if engine is Engine.LOCAL or not address:
        # A local Ray instance starts as many worker processes; a cluster sizes itself.
        check_workers(workers, runs)
    return engine, workers


def execute[J, R](
    jobs: Sequence[J],
    fn: Callable[[J], R],
    *,
    workers: int | None = None,
    engine: Engine | str = Engine.LOCAL,
    address: str | None = None,
    on_result: Callable[[J, R], None] | None = None,
    ship: Callable[[list[J], Path], list[J]] | None = None,
) -> list[R]:
    """`fn` over `jobs`, results in the jobs' order. `fn` must be a module
    function (it is pickled to the workers). One worker runs in this
    process. On a Ray cluster (`address`), `ship(jobs, stage)` copies what
    the nodes need into `stage` and returns the jobs as they see it."""
    engine, workers = check_engine(engine, workers, address, len(jobs))
    results: dict[int, R] = {}

    def done(i: int, r: R) -> None:
        results[i] = r
        if on_result is not None:
            on_result(jobs[i], r)

    try:
        if not jobs:
            pass
        elif engine is Engine.RAY:
            _ray(jobs, fn, workers, address, done, ship)
        elif min(workers, len(jobs)) == 1:
            for i, job in enumerate(jobs):
                done(i, fn(job))
        else:
            _local(jobs, fn, workers, done)
    except KeyboardInterrupt:
        raise Interrupted(len(results), len(jobs) - len(results)) from None
    return [results[i] for i in range(len(jobs))]


def _local(jobs, fn, workers, done) -> None:
    from concurrent.futures import FIRST_COMPLETED, wait

    pool = WorkerPool(workers, len(jobs))
    try:
        futures = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                done(futures[f], f.result())
    except BaseException:
        pool.stop()
        raise
    pool.shutdown(wait=True)


def check_ray_address(address: str) -> None:
    """A dead address would make ray.init wait for minutes: try it first."""
    if address == "auto":
        return
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise SpecError("address", address, "must be HOST:PORT (or ray://HOST:PORT, or auto)")
    try:
        with socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT_S) as s:
            speaks = _speaks_grpc(s)
    except OSError as e:
        reason = f"no Ray cluster answers there within {RAY_CONNECT_TIMEOUT_S:g} s ({e})"
        raise SpecError("address", address, reason) from None
    if not speaks:
        # ray.init would wait for minutes on a port that is open but not Ray's.
        reason = "the port is open but does not answer as Ray's gRPC server does"
        raise SpecError("address", address, reason)


#: HTTP/2's client preface, then an empty SETTINGS frame (RFC 9113 §3.4).
_H2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"


def _speaks_grpc(s: socket.socket) -> bool:
    """Whether the server on `s` answers HTTP/2's preface with a SETTINGS
    frame, as Ray's GCS and client servers (gRPC) do."""
    s.sendall(_H2_PREFACE)
    head = b""
    while len(head) < 9:
        chunk = s.recv(9 - len(head))
        if not chunk:
            return False
        head += chunk
    return head[3] == 0x04  # the frame type byte


def _ray(jobs, fn, workers, address, done, ship) -> None:
    global last_ray_init_s
    try:
        import ray
    except ImportError:
        raise SpecError("engine", "ray", "needs the ray extra: .tools/bin/uv sync --extra ray") from None
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="harness-ship-") as stage:
        shipped = list(jobs)
        try:
            if address:
                check_ray_address(address)
                # The cluster's nodes need not have the project: it travels
                # with the job, so every worker runs this very code.
                if ship is not None:
                    shipped = ship(shipped, Path(stage))
                ray.init(
                    address=address, runtime_env={"working_dir": stage}, ignore_reinit_error=True, log_to_driver=False
                )
            else:
                ray.init(
                    num_cpus=min(workers, len(jobs)),
                    include_dashboard=False,
                    ignore_reinit_error=True,
                    log_to_driver=False,
                )
        except (ConnectionError, RuntimeError) as e:
            raise SpecError("address", address or "a local instance", f"Ray could not start or join: {e}") from None
        last_ray_init_s = time.perf_counter() - t0
        try:
            remote = ray.remote(num_cpus=1)(fn)
            index = {remote.remote(job): i for i, job in enumerate(shipped)}
            pending = list(index)
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                for r in ready:
                    done(index[r], ray.get(r))
        finally:
            ray.shutdown()

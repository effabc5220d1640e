"""Output directories, checked before any simulation runs, and claimed by
one command at a time."""

from __future__ import annotations

import fcntl
import os
import shutil
from pathlib import Path

from harness.spec import SpecError

#: Names the directory's command; the lock is held on it while the command runs.
MARKER = ".harness"
#: What each command writes at a directory's top, to tell an unmarked one.
WRITES = {
    "run": ("metrics.json", "corrections.jsonl", "drift.png", "path.png", "run.rrd", "run.html"),
    "compare": ("comparison.json", "comparison.md", "drift_compare.png", "path_compare.png"),
    "sweep": ("sweep.json", "runs.jsonl", "runs.csv", "summary.md", "summary.json", "error_distribution.png"),
    "check": ("check.txt", "junit.xml"),
}
#: The directories this process holds, with their command; the locks are
#: released when it exits.
_held: dict[Path, str] = {}


def prepare_out(out: Path) -> Path:
    """Creates `out` (and its parents) as a writable directory, or raises
    SpecError naming the problem: a file in the way, no permission, a name
    the file system refuses."""
    out = Path(out)
    try:
        for p in [out, *out.parents]:
            if p.exists() and not p.is_dir():
                raise SpecError("out", str(out), f"{p} is a file, not a directory")
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise SpecError("out", str(out), f"cannot be written: {e.strerror}") from None
    return out


def claim_out(out: Path, command: str) -> Path:
    """`out` prepared for `command` alone: refused while another command
    writes into it (a lock held until this process exits), or if it holds
    another command's results; an earlier result of the same command is
    the caller's to replace or resume."""
    out = prepare_out(out)
    key = out.resolve()
    if key in _held:
        if _held[key] != command:
            raise SpecError("out", str(out), f"holds a `harness {_held[key]}` result: choose another directory")
        return out
    fd = os.open(out / MARKER, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise SpecError(
            "out", str(out), "another harness command is writing into it: wait, or choose another"
        ) from None
    was = os.read(fd, 64).decode(errors="replace").split()
    previous = was[0] if was else holder_files(out)
    if previous is not None and previous != command:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
        raise SpecError("out", str(out), f"holds a `harness {previous}` result: choose another directory")
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{command} {os.getpid()}\n".encode(), 0)
    _held[key] = command  # the descriptor stays open: it holds the lock
    return out


def holder_files(out: Path) -> str | None:
    """The command whose files an unmarked `out` holds, if any."""
    for command, names in WRITES.items():
        if any((out / n).exists() for n in names):
            return command
    return None


def clear(out: Path, names, dirs=()) -> None:
    """Removes an earlier result's files `names` and folders `dirs` from
    `out`, so that none is left beside the new one."""
    for n in names:
        (out / n).unlink(missing_ok=True)
    for d in dirs:
        shutil.rmtree(out / d, ignore_errors=True)

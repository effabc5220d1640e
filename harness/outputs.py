"""Output directories, checked before any simulation runs."""

from __future__ import annotations

from pathlib import Path


def prepare_out(out: Path, flag: str = "--out") -> Path:
    """Creates `out` (and its parents) as a writable directory, or raises
    ValueError naming the problem: a file in the way, no permission."""
    out = Path(out)
    for p in [out, *out.parents]:
        if p.exists() and not p.is_dir():
            raise ValueError(f"{flag} {out}: {p} is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise ValueError(f"{flag} {out} cannot be written: {e.strerror}") from None
    return out

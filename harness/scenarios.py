"""Scenario lookup: a shipped name (models/scenarios/NAME.toml) or a file path."""

from __future__ import annotations

from pathlib import Path

from harness import HRP2_HALF_SITTING, SCENARIOS_DIR
from harness._core import Model, Scenario


def shipped_names() -> list[str]:
    return sorted(p.stem for p in SCENARIOS_DIR.glob("*.toml"))


def resolve(name_or_path: str) -> Path:
    """A scenario file path; raises ValueError naming the choices if unknown."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise FileNotFoundError(f"scenario file {p} does not exist")
        return p
    candidate = SCENARIOS_DIR / f"{name_or_path}.toml"
    if not candidate.exists():
        raise ValueError(f"unknown scenario '{name_or_path}' (shipped: {', '.join(shipped_names())})")
    return candidate


def load(name_or_path: str, model: Model) -> Scenario:
    return Scenario(str(resolve(name_or_path)), model, str(HRP2_HALF_SITTING))

"""Scenario lookup: a shipped name (models/scenarios/NAME.toml) or a file path."""

from __future__ import annotations

from pathlib import Path

from harness import SCENARIOS_DIR
from harness._core import Model, Scenario


def shipped_names() -> list[str]:
    return sorted(p.stem for p in SCENARIOS_DIR.glob("*.toml"))


def resolve(name_or_path: str | Path) -> Path:
    """A scenario file path. An argument that looks like a path (it has a
    `/` or ends in `.toml`) is a file; anything else is a shipped name, so a
    file of the same name in the working directory never shadows one.
    Raises ValueError naming the choices, or FileNotFoundError."""
    text = str(name_or_path)
    if "/" in text or text.endswith(".toml"):
        p = Path(text)
        if not p.is_file():
            raise FileNotFoundError(
                f"scenario file {p} does not exist" if not p.exists() else f"scenario {p} is not a file"
            )
        return p.resolve()
    candidate = SCENARIOS_DIR / f"{text}.toml"
    if not candidate.is_file():
        raise ValueError(
            f"unknown scenario '{text}' (shipped: {', '.join(shipped_names())}; a file needs a "
            f"path such as ./{text}.toml)"
        )
    return candidate


def load(path: Path, model: Model, overrides: dict | None = None) -> Scenario:
    """The scenario parsed once, in Rust, as `model`'s robot walks it, with
    `overrides` (dotted keys) applied."""
    return Scenario(str(path), model, overrides or None)

"""Seed lists written A-B or A,B,C, checked before any list is built."""

from __future__ import annotations

from harness.spec import SpecError

#: More runs than any study here needs; a typo like 0-10000000000 is an error, not a list.
MAX_SEEDS = 100_000


def parse_seeds(text: str) -> list[int]:
    def bad(reason: str) -> SpecError:
        return SpecError("seeds", text, reason)

    try:
        if "-" in text:
            a, b = (int(x) for x in text.split("-", 1))
            if b < a:
                raise bad("the range ends before it starts")
            if b - a + 1 > MAX_SEEDS:
                raise bad(f"names {b - a + 1} seeds; at most {MAX_SEEDS}")
            seeds = list(range(a, b + 1))
        else:
            seeds = [int(x) for x in text.split(",")]
            if len(seeds) > MAX_SEEDS:
                raise bad(f"names {len(seeds)} seeds; at most {MAX_SEEDS}")
    except SpecError:
        raise
    except ValueError:
        raise bad("must be A-B or A,B,C with non-negative integers") from None
    if not seeds or min(seeds) < 0:
        raise bad("must name at least one non-negative seed")
    if len(set(seeds)) != len(seeds):
        raise bad("names a seed twice")
    return seeds

"""run.html in a real browser: headless Chromium (Debian's `chromium`,
driven by Playwright) loads the Meshcat replay offline, with no script
error, draws the robot and shows it moving."""

from __future__ import annotations

import io

import numpy as np
import pytest

from harness.report import replay
from harness.sim import cosim
from harness.spec import RunSpec

pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (the dev group has it: uv sync)")
pytestmark = pytest.mark.skipif(
    replay.chromium() is None,
    reason="no chromium on PATH (Debian: apt-get install chromium; .ci/run installs it when it runs as root)",
)


def _rgb(png: bytes) -> np.ndarray:
    from matplotlib.image import imread

    return imread(io.BytesIO(png), format="png")[..., :3]


@pytest.mark.walk
def test_the_replay_draws_the_walk_and_moves_the_robot(tmp_path):
    rec = cosim.simulate(cosim.prepare(RunSpec("paper", "corrected", "scenario", 0)), cosim.SimOptions(until_s=18.0))
    assert rec.plan_footsteps, "the run must have applied corrections for the replay to show them"
    path = tmp_path / "run.html"
    replay.write(rec, path)
    shots, errors = replay.screenshots(path, [(3.0, True), (11.0, True), (3.0, False)])
    for name, png in zip(("early", "late", "empty"), shots):
        (tmp_path / f"{name}.png").write_bytes(png)
    assert not errors, errors
    early, late, empty = (_rgb(s) for s in shots)
    # The robot is drawn: hiding it changes a body-sized patch of pixels ...
    drawn = np.abs(early - empty).sum(axis=2) > 0.1
    assert drawn.sum() > 2000, drawn.sum()
    rows, cols = np.nonzero(drawn)
    assert np.ptp(rows) > 60 and np.ptp(cols) > 20, (np.ptp(rows), np.ptp(cols))
    # ... and it moves between 3 s and 11 s of the replay.
    moved = np.abs(late - early).sum(axis=2) > 0.1
    assert moved.sum() > 1000, moved.sum()

"""The examples run as a user runs them, and print what they say they do."""

import re
import subprocess
import sys

import pytest

from harness import REPO_ROOT


def _run(name: str) -> str:
    out = subprocess.run(
        [sys.executable, str(REPO_ROOT / "examples" / name)], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.mark.walk
def test_the_quickstart_walks_and_prints_its_headline_numbers():
    text = _run("quickstart.py")
    m = re.search(
        r"fell: False; final error ([\d.]+) cm.*\nZMP margin p01 ([\d.]+) cm; corrections applied (\d+)", text
    )
    assert m, text
    assert float(m[1]) < 2.0 and float(m[2]) > 1.0 and int(m[3]) > 0


@pytest.mark.walk
def test_the_sweep_in_code_walks_each_mode_once_per_value_it_reads():
    lines = _run("sweep_in_code.py").strip().splitlines()
    assert len(lines) == 3, lines  # open loop once, corrected per noise level
    assert sum("no motion capture" in line for line in lines) == 1
    assert sum("'mocap.sigma_xy'" in line for line in lines) == 2

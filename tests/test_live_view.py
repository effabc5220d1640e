"""`harness run --meshcat`: the live view is served at the URL printed,
and the command stops cleanly on Ctrl-C."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import urllib.request

import pytest


@pytest.mark.walk
def test_the_live_view_serves_the_walk_until_interrupted(tmp_path):
    cmd = [
        sys.executable,
        "-m",
        "harness",
        "run",
        "--scenario",
        "lateral",
        "--meshcat",
        "--no-recording",
        "--quiet",
        "--out",
        str(tmp_path / "out"),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        lines = []
        url = None
        for line in proc.stdout:
            lines.append(line)
            m = re.search(r"Meshcat live view: (http://\S+)", line)
            if m:
                url = m.group(1)
                # The page is up while the robot walks.
                with urllib.request.urlopen(url, timeout=10) as page:
                    assert page.status == 200 and b"meshcat" in page.read().lower()
            if "Ctrl-C to stop" in line:
                break
        assert url is not None, "".join(lines)
        assert proc.poll() is None, "the replay must stay served"
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0, "".join(lines)
        assert (tmp_path / "out" / "metrics.json").exists()
    finally:
        if proc.poll() is None:
            proc.kill()

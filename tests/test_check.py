"""`harness check` and `harness.check`: a scenario's [expect] bounds, held
to in a user's CI."""

from __future__ import annotations

import math
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

from harness import scenarios
from harness._core import EXPECT_KEYS
from harness.cli import main as cli_main
from harness.expectations import MEASURES, CheckReport, Line, junit_xml

SCHEMA = Path(__file__).parent / "data" / "junit.xsd"
#: `straight` without its own [expect] tables.
BASE = scenarios.resolve("straight").read_text().split("[expect")[0]


def _report(failing: bool) -> CheckReport:
    measured = 0.0492 if not failing else 0.0491
    bound = 0.005 if not failing else 0.10
    return CheckReport(
        "paper",
        (
            Line("corrected", 0, "zmp_margin_p01_m", True, bound, measured, Path("out/corrected/seed_0")),
            Line("corrected", 0, "falls", False, 0.0, 0.0, Path("out/corrected/seed_0")),
            Line("open-loop", 1, "final_error_m", False, 0.02, None, Path("out/open-loop/seed_1")),
        ),
    )


def test_a_line_passes_on_its_bound_and_fails_past_it():
    floor = Line("corrected", 3, "zmp_margin_p01_m", True, 0.01, 0.01, None)
    assert floor.passed and floor.margin == 0.0
    assert not Line("corrected", 3, "zmp_margin_p01_m", True, 0.01, 0.0099, None).passed
    ceiling = Line("corrected", 3, "falls", False, 0.0, 1.0, None)
    assert not ceiling.passed and ceiling.margin == -1.0
    missing = Line("corrected", 3, "zmp_margin_min_m", True, -1.0, None, None)
    assert not missing.passed and missing.margin == -math.inf, "a figure the run lacks fails its bound"
    assert sorted(MEASURES) == sorted(EXPECT_KEYS), "every key the core takes has its measure"
    report = _report(failing=True)
    table = report.table()
    assert "FAIL zmp_margin_p01_m = 0.0491 on corrected seed 0, the bound is ≥ 0.1" in table
    assert "out/corrected/seed_0/run.html and out/corrected/seed_0/run.rrd" in table
    assert "FAIL final_error_m = none on open-loop seed 1" in table


def test_the_junit_file_is_what_ci_systems_read():
    import xmlschema

    schema = xmlschema.XMLSchema(str(SCHEMA))
    for failing in (False, True):
        xml = junit_xml(_report(failing), 12.5)
        schema.validate(xml.decode())
        suite = ET.fromstring(xml).find("testsuite")
        assert suite.get("tests") == "3" and suite.get("failures") == ("2" if failing else "1")
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert set(cases) == {
        "corrected.seed_0.zmp_margin_p01_m",
        "corrected.seed_0.falls",
        "open-loop.seed_1.final_error_m",
    }
    failure = cases["corrected.seed_0.zmp_margin_p01_m"].find("failure")
    assert failure.get("message") == "zmp_margin_p01_m = 0.0491 on corrected seed 0, the bound is ≥ 0.1"
    assert "out/corrected/seed_0" in failure.text
    assert cases["corrected.seed_0.falls"].find("failure") is None
    # The schema is a real check: a case without its classname is refused.
    broken = xml.decode().replace(' classname="paper.corrected"', "", 1)
    with pytest.raises(xmlschema.XMLSchemaValidationError):
        schema.validate(broken)


@pytest.mark.parametrize(
    "table, named",
    [
        ("[expect]\nfinal_error = 0.02\n", ["unknown key expect.final_error", "allowed: zmp_margin_p01_m"]),
        ("[expect]\nfalls = 0.5\n", ["expect.falls = 0.5 must be a whole number"]),
        ("[expect.corrected]\nfinal_error_m = -0.01\n", ["expect.corrected.final_error_m = -0.01 must be 0 or more"]),
        ("[expect]\nzmp_margin_p01_m = 'wide'\n", ['expect.zmp_margin_p01_m = "wide" must be a finite number']),
        ("[expect.walking]\nfalls = 0\n", ["unknown key expect.walking"]),
    ],
)
def test_a_bad_expectation_exits_2_before_any_run(tmp_path, capsys, table, named):
    f = tmp_path / "s.toml"
    f.write_text(BASE + "\n" + table)
    code = cli_main(["check", "--scenario", str(f), "--seeds", "0", "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and str(f) in err and all(n in err for n in named), err
    assert not (tmp_path / "o").exists(), "nothing ran"


@pytest.mark.parametrize(
    "flag, named",
    [
        ("final_error_m", "--expect 'final_error_m': must be [MODE.]KEY=BOUND"),
        ("final_error_m=small", "the bound 'small' is not a number"),
        ("bogus_m=1", "unknown key expect.bogus_m"),
        ("corrected.falls=-1", "expect.corrected.falls = -1 must be a whole number"),
    ],
)
def test_a_bad_expect_flag_exits_2(tmp_path, capsys, flag, named):
    code = cli_main(["check", "--scenario", "straight", "--seeds", "0", "--expect", flag, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and named in err, err


def test_a_junit_path_that_cannot_be_written_exits_2(tmp_path, capsys):
    afile = tmp_path / "f"
    afile.write_text("")
    for junit, named in [(tmp_path, "is a directory: give a file"), (afile / "j.xml", "is a file, not a directory")]:
        argv = ["check", "--scenario", "straight", "--seeds", "0", "--junit", str(junit), "--out", str(tmp_path / "o")]
        assert cli_main(argv) == 2
        assert named in capsys.readouterr().err
    assert not (tmp_path / "o").exists(), "nothing ran"


def test_a_mode_without_bounds_is_refused(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(BASE)
    code = cli_main(["check", "--scenario", str(f), "--seeds", "0", "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 2 and "holds no bound for" in capsys.readouterr().err


@pytest.mark.walk
def test_check_passes_on_the_shipped_bounds_and_fails_past_one(tmp_path, capsys):
    """`straight`, open loop, seed 0: its [expect] holds (exit 0); the same
    walk held to a 10 cm ZMP margin fails (exit 1), naming the bound, the
    value, the seed and the run's replay, in the table and the JUnit file."""
    out = tmp_path / "ok"
    assert (
        cli_main(
            ["check", "--scenario", "straight", "--modes", "open-loop", "--seeds", "0", "--out", str(out), "--quiet"]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "every bound holds" in text and "zmp_margin_p01_m" in text
    assert (out / "open-loop" / "seed_0" / "run.html").is_file() and (out / "check.txt").is_file()
    junit = tmp_path / "junit.xml"
    argv = ["check", "--scenario", "straight", "--modes", "open-loop", "--seeds", "0", "--quiet"]
    code = cli_main([*argv, "--expect", "zmp_margin_p01_m=0.10", "--junit", str(junit), "--out", str(tmp_path / "bad")])
    text = capsys.readouterr().out
    assert code == 1, text
    assert "FAIL zmp_margin_p01_m = 0.0" in text and "the bound is ≥ 0.1" in text and "open-loop seed 0" in text, text
    assert f"{tmp_path / 'bad' / 'open-loop' / 'seed_0'}/run.html" in text
    failures = [c for c in ET.parse(junit).iter("testcase") if c.find("failure") is not None]
    assert [c.get("name") for c in failures] == ["open-loop.seed_0.zmp_margin_p01_m"]


@pytest.mark.walk
def test_the_readme_workflow_runs_and_passes_on_the_shipped_bounds(tmp_path, capsys, monkeypatch):
    """The `harness check` line of the README's GitHub Actions job, as
    written, from a scratch working directory: `paper`, open loop and
    corrected, seeds 0–1, on the shipped bounds, with its JUnit file."""
    import re
    import shlex

    from harness import REPO_ROOT

    readme = (REPO_ROOT / "README.md").read_text()
    block = readme[readme.index("<!-- ci:workflow -->") : readme.index("<!-- /ci:workflow -->")]
    (line,) = re.findall(r"run: (\.venv/bin/harness check .*)", block)
    argv = shlex.split(line)[1:]
    monkeypatch.chdir(tmp_path)
    code = cli_main([*argv, "--quiet"])
    text = capsys.readouterr().out
    assert code == 0, text
    cases = list(ET.parse(tmp_path / "out" / "check" / "junit.xml").iter("testcase"))
    assert len(cases) == 2 * 2 * 3 + 2, [c.get("name") for c in cases]  # 3 bounds each, corrected's final error
    assert not any(c.find("failure") is not None for c in cases)

"""The bad inputs a new user tries, each refused before any simulation:
exit code 2 and one line on stderr that names the thing at fault. (The
issue that asked for this counted 160 clear errors, 11 tracebacks, 27
silent wrong results and 5 crashes or hangs in 249 such inputs.)"""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.cli import main as cli_main


def _cases(tmp: Path) -> list:
    BASE = "name = 't'\n[path]\nwaypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\n"
    afile = tmp / "afile"
    afile.write_text("x")

    def sc(text, name="s.toml"):
        p = tmp / f"{abs(hash(text))}_{name}"
        p.write_text(text)
        return str(p)

    cases = []

    def run(label, *args, expect="refuse"):
        cases.append((label, ["run", *args], expect))

    def cmp(label, *args):
        cases.append((label, ["compare", *args], "refuse"))

    def swp(label, *args):
        cases.append((label, ["sweep", *args], "refuse"))

    OUT = ["--out", str(tmp / "o"), "--quiet", "--no-recording"]
    run("unknown scenario", "--scenario", "nosuch", *OUT)
    run("missing file", "--scenario", "./nosuch.toml", *OUT)
    for dt in ["0", "-1", "1e-9", "0.003", "nan", "inf", "0.01"]:
        run(f"--dt {dt}", "--scenario", "straight", "--dt", dt, *OUT)
    run("--seed -1", "--scenario", "straight", "--seed", "-1", *OUT)
    run("--mode bogus", "--scenario", "straight", "--mode", "bogus", *OUT)
    run("--validator with open-loop", "--scenario", "straight", "--validator", "paper", *OUT)
    run("--out is a file", "--scenario", "straight", "--out", str(afile), "--quiet")
    run("--out under a file", "--scenario", "straight", "--out", str(afile / "x"), "--quiet")
    # An empty --out is the working directory to pathlib: a script's unset variable.
    run("--out empty", "--scenario", "straight", "--out", "", "--quiet")
    cmp("--out empty", "--scenario", "straight", "--out", "", "--quiet")
    run("--plant bogus", "--scenario", "straight", "--plant", "bogus", *OUT)
    for s in ["", "3-1", "a", "0-10000000000", "1,1", "-1"]:
        cmp(f"--seeds {s!r}", "--scenario", "straight", "--seeds", s, "--out", str(tmp / "c"), "--quiet")
    SW = ["--scenario", "straight", "--seeds", "0", "--quiet", "--out", str(tmp / "w")]
    swp("--workers 0", *SW, "--workers", "0")
    swp("--modes teleport", *SW, "--modes", "teleport")
    swp("--modes twice", *SW, "--modes", "open-loop,open-loop")
    swp("--vary no =", *SW, "--vary", "mocap.sigma_xy")
    swp("--vary empty", *SW, "--vary", "mocap.sigma_xy=")
    swp("--vary repeated value", *SW, "--vary", "mocap.sigma_xy=1,1")
    swp("--vary unknown section", *SW, "--vary", "nowhere.x=1")
    swp("--vary bad value", *SW, "--vary", "plant.friction=-1")
    swp("--vary string for number", *SW, "--vary", "controller.correction.max_yaw=fast")
    swp("--vary old flat key", *SW, "--vary", "controller.max_yaw=0.1")
    swp("--address dead", *SW, "--modes", "open-loop", "--engine", "ray", "--address", "127.0.0.1:9")
    swp("--address without ray", *SW, "--address", "127.0.0.1:9")
    # ray.init's own ConnectionError was a traceback.
    swp("--address auto, no cluster", "--scenario", "straight", "--seeds", "0", "--quiet", "--out", str(tmp / "w4"),
        "--modes", "open-loop", "--engine", "ray", "--address", "auto")  # fmt: skip
    swp("--resume and --force", *SW, "--resume", "--force")
    swp("--out empty", "--scenario", "straight", "--seeds", "0", "--quiet", "--out", "")
    # Each was checked against the first mode only, which does not read it:
    # the sweep ran and wrote error rows.
    TWO = ["--scenario", "straight", "--seeds", "0", "--quiet"]
    swp("max_age for corrected, listed second", *TWO, "--modes", "open-loop,corrected",
        "--vary", "controller.correction.max_age=0.01", "--out", str(tmp / "w1"))  # fmt: skip
    swp("mocap.rate for corrected, listed second", *TWO, "--modes", "open-loop,corrected",
        "--vary", "mocap.rate=1", "--out", str(tmp / "w2"))  # fmt: skip
    swp("naive gain for naive, listed second", *TWO, "--modes", "open-loop,naive",
        "--vary", "controller.naive.rate_gain=1000", "--out", str(tmp / "w3"))  # fmt: skip
    # A plant variant that throws the varied key away walked every value the same.
    swp("friction on the nominal plant", *SW, "--plant", "nominal", "--vary", "plant.friction=0.5,0.9")
    swp("bush on rigid ankles", *SW, "--plant", "rigid", "--vary", "plant.ankle_compliance.stiffness_z=1e4,2e4")
    swp("one value spelt twice", *SW, "--vary", "plant.friction=1,1.0")
    # A path component longer than the file system's 255 bytes.
    run("--out name too long", "--scenario", "straight", "--out", str(tmp / ("x" * 300)), "--quiet")
    # A sweep's directory is not a run's, nor a run's a sweep's.
    swept = tmp / "swept"
    swept.mkdir()
    (swept / "sweep.json").write_text("{}")
    run("--out holds a sweep", "--scenario", "straight", "--out", str(swept), "--quiet")
    ran = tmp / "ran"
    ran.mkdir()
    (ran / "metrics.json").write_text("{}")
    swp("--out holds a run", "--scenario", "straight", "--seeds", "0", "--quiet", "--out", str(ran))
    # A cut or foreign sweep.json and a runs.jsonl row without its fields, on resume.
    for name, manifest, log in [
        ("corrupt sweep.json", "{not json", '{"key": "k"}\n'),
        ("partial sweep.json", '{"scenario": "straight"}', '{"key": "k"}\n'),
    ]:
        d = tmp / name.replace(" ", "_")
        d.mkdir()
        (d / "sweep.json").write_text(manifest)
        (d / "runs.jsonl").write_text(log)
        swp(name, "--scenario", "straight", "--seeds", "0", "--quiet", "--out", str(d))

    def bad(label, text):
        run(label, "--scenario", sc(text), *OUT)

    for g in [
        "step_duration = 0",
        "step_duration = -1",
        "step_duration = 0.01",
        "step_duration = nan",
        "step_duration = 1e9",
        "dt = 0.001",
        "swing_height = 2.0",
        "swing_height = -0.1",
        "com_height = 0.95",
        "double_support_ratio = 0",
        "double_support_ratio = 1",
        "double_support_ratio = 1.5",
        "standing_start = -1",
        "standing_end = 1e7",
        "zmp_offset = [1.0, 0.0]",
        "zmp_offset = [0.0]",
        "speed = 3",
        "com_height = true",
        "com_height = 0",
    ]:
        bad(f"gait {g}", f"name = 't'\n[gait]\n{g}\n[path]\nwaypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\n")
    for p in [
        "waypoints = [[0.0, 0.0]]\nstep_length = 0.2",
        "waypoints = [[0.0, 0.0], [0.0, 0.0]]\nstep_length = 0.2",
        "waypoints = [[0.0, 0.0], [nan, 0.0]]\nstep_length = 0.2",
        "waypoints = [[0.5, 0.0], [1.0, 0.0]]\nstep_length = 0.2",
        "waypoints = [[0.0, 0.0], [1e9, 0.0]]\nstep_length = 0.2",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 1e-6",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.5",
        "waypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]\nstep_length = 0.2\nturn_step = 3",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\nturn_step = 0",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\nstep_over_height = 0",
        "waypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\nstep_over_clearance = -1",
    ]:
        bad(
            f"path {p.splitlines()[-1] if 'step_length = 0.2' not in p.splitlines()[-1] else p.splitlines()[0]}",
            f"name = 't'\n[path]\n{p}\n",
        )
    STEP = "[[steps]]\nside = '{s}'\npose = [{x}, {y}, {th}]\n{extra}"

    def steps(label, *st):
        bad(label, "name = 't'\n" + "".join(STEP.format(s=s, x=x, y=y, th=th, extra=e) for s, x, y, th, e in st))

    bad("steps empty", "name = 't'\nsteps = []\n")
    steps("steps not alternating", ("right", 0.1, -0.095, 0, ""), ("right", 0.2, -0.095, 0, ""))
    steps("steps too far", ("right", 0.9, -0.095, 0, ""))
    steps("steps crossed", ("right", 0.1, 0.2, 0, ""))
    steps("steps too close", ("right", 0.1, 0.03, 0, ""))
    steps("steps nan", ("right", "nan", -0.095, 0, ""))
    steps("steps swing 0", ("right", 0.1, -0.095, 0, "swing_height = 0\n"))
    steps("steps side up", ("up", 0.1, -0.095, 0, ""))
    bad(
        "3000 steps",
        "name = 't'\n"
        + "".join(
            STEP.format(
                s="right" if i % 2 == 0 else "left",
                x=0.1 * (i // 2 + 1),
                y=-0.095 if i % 2 == 0 else 0.095,
                th=0,
                extra="",
            )
            for i in range(3000)
        ),
    )
    OB = "[[obstacles]]\nname = '{n}'\ncenter = [{cx}, {cy}]\nsize = [{sx}, {sy}, {sz}]\n{extra}"

    def obst(label, *obs):
        bad(
            label,
            BASE
            + "".join(OB.format(n=n, cx=cx, cy=cy, sx=sx, sy=sy, sz=sz, extra=e) for n, cx, cy, sx, sy, sz, e in obs),
        )

    obst("obstacles duplicate names", ("b", 3, 3, 0.1, 0.1, 0.1, ""), ("b", 4, 3, 0.1, 0.1, 0.1, ""))
    # Drake trims names: these two became one.
    obst("obstacle names apart by a blank", ("a", 3, 3, 0.1, 0.1, 0.1, ""), ("a ", 4, 3, 0.1, 0.1, 0.1, ""))
    bad("name with an escape sequence", BASE.replace("name = 't'", 'name = "t\\u001b[2J"'))
    obst("obstacle negative size", ("b", 3, 3, -0.1, 0.1, 0.1, ""))
    obst("wall across the path", ("w", 0.5, 0, 0.05, 1.0, 0.5, ""))
    obst("bar taller than step_over_height", ("b", 0.5, 0, 0.02, 1.0, 0.15, "step_over = true\n"))
    obst("obstacle empty name", ("", 3, 3, 0.1, 0.1, 0.1, ""))
    obst("foot on obstacle", ("m", 0.0, 0.095, 0.1, 0.1, 0.01, ""))
    obst("step_over bar below apex but above the sole's path", ("b", 0.5, 0, 0.02, 1.0, 0.11, "step_over = true\n"))
    for pl in [
        "[plant]\nfrobnicate = 1",
        "[plant]\nfriction = -0.3",
        "[plant]\nfriction = 0",
        "[plant]\nfriction = 2",
        "[plant]\nslope_deg = [1.0]",
        "[plant]\nslope_deg = [20.0, 0.0]",
        "[plant.ankle_compliance]\nstiffness_z = 0",
        "[plant.joint_offsets]\nNOPE = 0.01",
        "[plant.joint_offsets]\nRLEG_JOINT0 = 1.0",
        "[plant.joint_scale_errors]\nRLEG_JOINT0 = 0.9",
        "[plant.mass_errors.NOWHERE]\nscale = 1.1",
        "[plant.mass_errors.WAIST]\nscale = 0",
        "[plant.mass_errors.WAIST]\ncom_shift = [1.0, 0.0, 0.0]",
        "[[plant.pushes]]\ntime = 1.0\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.003\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 100.0\nduration = 0.1\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 1.0\nduration = 1e-12\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 1e308\nduration = 0.1\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 1.0\nduration = 1e308\nforce = [0, 1, 0]",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 1, 0]\nlink = 'TAIL'",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [1e6, 0, 0]",
        "[plant]\nfriction = true",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 0, 0]\ntorque = [0, 0, 1e4]",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [0, 0, 0]\ntorque = [0, 0]",
        "[plant]\nrigid_ankles = 'yes'",
        "[plant]\nrigid_ankles = true\n[plant.ankle_compliance]\nstiffness_z = 1e5",
        "[plant.random]\njoint_offset_sigma = -0.001",
        "[plant.random]\njoint_offset_sigma = 0.5",
        "[plant.random]\nmass_links = ['TAIL']",
        "[plant.random]\nmass_links = ['WAIST', 'WAIST']",
        "[plant.random]\nmass_links = 'WAIST'",
        "[plant.random]\nfriction = [0.9, 0.5]",
        "[plant.random]\nfriction = [0.0, 0.5]",
        "[plant.random]\nfriction = 0.7",
        "[plant]\nfriction = 0.7\n[plant.random]\nfriction = [0.5, 0.9]",
        "[plant.random]\nslope_sigma_deg = 10.0",
        "[plant.random]\nsigma = 0.01",
    ]:
        bad(f"plant {pl.splitlines()[-1]}", BASE + pl + "\n")
    for mc in [
        "frobnicate = 1",
        "sigma_xy = -0.01",
        "dropout = 1.5",
        "latency_jitter = 0.05",
        "latency = 2.0",
        "rate = 0",
        "correlation_time = 0",
        "synchronized = 1",
        "bias_xy = -0.001",
        "blackout = [5.0, 4.0]",
        "enabled = 'yes'",
        "sigma_xy = true",
        "dropout = 1.0",
        "sigma_yaw = 0.6",
        "bias_yaw = 0.6",
        "correlated_sigma_xy = 1.5",
        "outlier_magnitude = 4.0",
    ]:
        cases.append(
            (
                f"mocap {mc}",
                ["run", "--scenario", sc(BASE + "[mocap]\n" + mc + "\n"), "--mode", "corrected", *OUT],
                "refuse",
            )
        )
    for ct in [
        "[controller]\nmax_yaw = 0.1",
        "[controller.correction]\nmax_forward = true",
        "[controller.correction]\nmax_yaw = -0.1",
        "[controller.correction]\nvalidator = 'strict'",
        "[controller.correction]\nmin_samples = 0",
        "[controller.naive]\ngain = 'big'",
        "[controller.correction]\nmin_samples = 2.5",
        "[controller.naive]\ntime_constant = 0",
        "[controller.correction]\nfilter = 'mean'",
        "[controller.correction]\ncom_blend = 'spline'",
        "[controller.correction]\nwindow_steps = 0",
        "[controller.correction]\nobstacle_margin = -0.01",
        "[controller.naive]\nlaw = 'integral'",
        "[controller.naive]\nrate_gain = -1",
        "[controller.stabilizer.dcm]\ngain_p = -1.0",
        "[controller.stabilizer.cop]\nadmittance = 'soft'",
        "[controller.stabilizer.cop]\nleak_time = 0",
        "[controller.stabilizer.foot_force]\nlimit = 1.0",
        "[controller.stabilizer.com]\nadmittance = [0.1]",
        "[controller.stabilizer]\nzmp_margin = 0.5",
        "[controller.stabilizer.dcm]\nenabled = 'yes'",
        "[controller.stabilizer]\nankle = 1",
        "[controller.estimator]\ntilt_time_constant = 0",
        "[controller.estimator]\nvelocity_cutoff = 1e9",
        "[controller.correction]\nmax_age = 0.01",
        "[controller.correction]\nwindow_steps = 0.01",
        "[controller.correction]\nzmp_margin = 0.08",
        "[controller.correction]\nvalidator = 1",
        "[controller.naive]\nlaw = {}",
        "[controller.stabilizer.dcm]\nintegral_time = 0.001",
        "[controller.stabilizer.foot_force]\ntime_constant = 0.002",
        "[controller.stabilizer.cop]\nswing_leak_time = 0.001",
        "[controller.estimator]\ntilt_time_constant = 0.001",
        "[controller.estimator]\nbush_shear = 1",
        "[controller.bush]\nstiffness_x = 0",
        "[controller.bush]\nstiffness_roll = 700",
        "[controller.bush]\ndamping_x = -1",
        "[controller.stabilizer.feedforward]\nshear = 1",
        "[controller.stabilizer.feedforward]\nstiffness_z = 4e4",
    ]:
        cases.append(
            (
                f"controller {ct.splitlines()[-1]}",
                ["run", "--scenario", sc(BASE + ct + "\n"), "--mode", "corrected", *OUT],
                "refuse",
            )
        )
    # A longer array than a field's fixed length once read its first values and dropped the rest.
    bad(
        "waypoint with a yaw", "name = 't'\n[path]\nwaypoints = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]]\nstep_length = 0.2\n"
    )
    steps("step pose of four", ("right", 0.1, -0.095, "0.0, 7.0", ""))
    obst("obstacle size of four", ("b", 3, 3, 0.1, 0.1, "0.1, 0.2", ""))
    bad("start stance of four", BASE + "[start]\nstance = [0.0, 0.0, 0.0, 1.0]\n")
    bad("gait zmp_offset of three", BASE + "[gait]\nzmp_offset = [0.0, 0.0, 0.01]\n")
    cases.append(
        (
            "controller com admittance of three",
            ["run", "--scenario", sc(BASE + "[controller.stabilizer.com]\nadmittance = [0.1, 0.1, 0.1]\n"), *OUT],
            "refuse",
        )
    )
    bad("malformed TOML", "name = 'x'\n[gait\n")
    bad("no name", "[path]\nwaypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\n")
    bad("unknown top-level key", BASE + "speed = 3\n")
    bad("path and steps", BASE + STEP.format(s="right", x=0.1, y=-0.095, th=0, extra=""))
    bad("no footsteps", "name = 't'\n")

    return cases


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    return _cases(tmp_path_factory.mktemp("bad"))


def test_every_bad_input_is_a_clear_error(cases, capsys):
    assert len(cases) >= 100
    failures = []
    for label, args, _ in cases:
        usage = False
        try:
            code = cli_main(args)
        except SystemExit as e:  # argparse's own refusals: a usage line, then the error
            code, usage = e.code, True
        except Exception as e:  # noqa: BLE001 - a traceback is what this test catches
            failures.append(f"{label}: traceback {type(e).__name__}: {e}")
            continue
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        one_line = len(lines) == 1 or (usage and lines[0].startswith("usage:"))
        if code != 2 or not lines or not one_line or "error:" not in lines[-1]:
            failures.append(f"{label}: exit {code}, stderr {lines!r}")
        elif any(not c.isprintable() for line in lines for c in line) or len(lines[-1]) > 1000:
            failures.append(f"{label}: a control character or {len(lines[-1])} characters reached the terminal")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize(
    "setting, named",
    [
        # Accepted once: each left the corrected walk waiting for ever, open loop in all but name.
        (
            "[controller.correction]\nmax_age = 0.015",
            ["controller.correction.max_age = 0.015 s", "mocap.latency = 0.02 s"],
        ),
        (
            "[controller.correction]\nwindow_steps = 0.1",
            ["window_steps = 0.1 (0.08 s", "at most 9 frames at mocap.rate = 100 Hz", "min_samples = 10"],
        ),
        (
            "[controller.correction]\nzmp_margin = 0.08",
            ["controller.correction.zmp_margin = 0.08 m must be less than 0.06"],
        ),
        # serde's "wanted string or table" named no word.
        (
            "[controller.correction]\nvalidator = 1",
            ["integer `1`, expected one of `paper` or `full`", "[controller.correction]"],
        ),
        ("[controller.correction]\nfilter = {}", ["expected one of `paper` or `median`"]),
        # Accepted once: the DCM integral, stepped at 5 ms with a 1 ms leak, grew 4x a tick into NaN targets.
        (
            "[controller.stabilizer.dcm]\nintegral_time = 0.001",
            ["controller.stabilizer.dcm.integral_time = 0.001 s must be in [0.005, 1000]"],
        ),
        # Accepted once: the offset jumped by 1e7 times the error each frame,
        # the inverse geometry missed every tick and the robot stood still.
        (
            "[controller.naive]\nrate_gain = 1e9",
            ["controller.naive.rate_gain = 1e9 1/s must be below mocap.rate = 100 Hz"],
        ),
        # Accepted once: no frame ever arrived, and the corrected walk was open loop in all but name.
        ("[mocap]\ndropout = 1.0", ["mocap.dropout = 1 drops every frame", "mocap.enabled = false"]),
    ],
)
def test_settings_that_could_never_work_name_the_key_and_the_limit(tmp_path, setting, named):
    from harness.sim import cosim
    from harness.spec import RunSpec

    f = tmp_path / "s.toml"
    f.write_text("name = 't'\n[path]\nwaypoints = [[0.0, 0.0], [1.0, 0.0]]\nstep_length = 0.2\n" + setting + "\n")
    mode = "naive" if "controller.naive" in setting else "corrected"
    with pytest.raises(ValueError) as e:
        cosim.prepare(RunSpec(str(f), mode), check_reach=False)
    assert all(n in str(e.value) for n in named), str(e.value)
    # The limit is where it says: just inside it, the same walk is accepted.
    inside = {
        "rate_gain = 1e9": "rate_gain = 99",
        "max_age = 0.015": "max_age = 0.025",
        "window_steps = 0.1": "window_steps = 0.12",
        "zmp_margin = 0.08": "zmp_margin = 0.05",
        "integral_time = 0.001": "integral_time = 0.005",
        "dropout = 1.0": "dropout = 0.99",
    }
    for was, now in inside.items():
        if was in setting:
            f.write_text(f.read_text().replace(was, now))
            cosim.prepare(RunSpec(str(f), mode), check_reach=False)


def test_an_error_reaches_the_terminal_escaped_and_cut():
    from harness.cli import MAX_MESSAGE, printable

    assert printable("a\x1b[2Jb\nc\x07") == "a\\x1b[2Jb\\nc\\x07"
    cut = printable("x" * 5000)
    assert cut == "x" * MAX_MESSAGE + f"… ({5000 - MAX_MESSAGE} more characters)"


def test_an_out_directory_is_written_by_one_command_at_a_time(tmp_path, capsys):
    import subprocess
    import sys

    out = tmp_path / "d"
    hold = (
        "import sys, time\nfrom harness import outputs\n"
        "outputs.claim_out(sys.argv[1], 'sweep')\nprint('held', flush=True)\ntime.sleep(120)"
    )
    holder = subprocess.Popen([sys.executable, "-c", hold, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        args = ["sweep", "--scenario", "straight", "--seeds", "0", "--modes", "open-loop", "--quiet", "--out", str(out)]
        assert cli_main(args) == 2
        assert "another harness command is writing into it" in capsys.readouterr().err
    finally:
        holder.kill()
        holder.wait()
    assert not (out / "runs.jsonl").exists()


def test_bench_ik_without_its_peers_says_how_to_install_them(capsys, monkeypatch):
    from harness.bench import ik

    monkeypatch.setattr(ik, "PEERS", ("scipy", "no_such_peer_module"))
    assert cli_main(["bench", "ik"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "no_such_peer_module" in lines[0] and "make bench" in lines[0]


def test_a_directory_this_process_holds_for_one_command_is_refused_to_another(tmp_path):
    from harness import outputs
    from harness.spec import SpecError

    d = tmp_path / "held"
    outputs.claim_out(d, "run")
    outputs.claim_out(d, "run")  # the same command again: its own directory
    with pytest.raises(SpecError, match="holds a `harness run` result"):
        outputs.claim_out(d, "sweep")

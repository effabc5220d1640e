"""Co-simulation in Drake: the CI stability assertions of the open-loop walk.

Every run here is a real Drake plant driven by the Rust controller through
`harness.cosim`, the same path `harness run` takes.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from harness import cosim, metrics, scenarios
from harness.cli import main as cli_main

REQUIRED_KEYS = [
    "scenario", "mode", "seed", "sim_time_s", "wall_time_s", "real_time_factor", "fell", "steps_planned",
    "steps_taken", "final_error", "max_error_xy_m", "footstep_error_m", "zmp", "obstacle_contacts", "tick_us",
    "corrections",
]


def run(scenario, plant="nominal", dt=0.005, **kw):
    model, sc, setup = cosim.prepare(scenario, "open-loop", plant, 0, dt)
    rec = cosim.simulate(model, sc, setup, record_bodies=False, **kw)
    return rec, metrics.compute(rec)


@pytest.fixture(scope="module")
def nominal_runs():
    return {name: run(name) for name in scenarios.shipped_names()}


@pytest.mark.parametrize("name", scenarios.shipped_names())
def test_nominal_open_loop_walks_every_scenario(nominal_runs, name):
    _, m = nominal_runs[name]
    assert not m["fell"]
    assert m["steps_taken"] == m["steps_planned"]
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    assert m["final_error"]["xy_m"] <= 0.01, m["final_error"]
    assert m["footstep_error_m"]["max"] <= 0.01, m["footstep_error_m"]
    assert m["obstacle_contacts"] == 0
    assert m["inverse_geometry"]["unreachable"] == 0 and m["inverse_geometry"]["solver_failed"] == 0


def test_paper_drift_set_drifts_without_falling():
    _, m = run("paper", plant="scenario")
    assert not m["fell"]
    assert m["final_error"]["xy_m"] >= 0.20, m["final_error"]
    assert m["zmp"]["p01_margin_m"] >= 0.005, m["zmp"]
    assert m["drift_sources"] != ["none (nominal plant)"]


def test_paper_nominal_holds_at_one_millisecond():
    _, m = run("paper", dt=0.001)
    assert not m["fell"]
    assert m["final_error"]["xy_m"] <= 0.01, m["final_error"]
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    assert m["plant_dt_s"] == 0.001


def test_metrics_json_and_outputs(tmp_path):
    out = tmp_path / "run"
    assert cli_main(["run", "--scenario", "lateral", "--plant", "nominal", "--out", str(out), "--quiet"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    for k in REQUIRED_KEYS:
        assert k in m, k
    assert set(m["final_error"]) >= {"x_m", "y_m", "yaw_rad", "xy_m"}
    assert set(m["zmp"]) >= {"min_margin_m", "p01_margin_m", "frac_ticks_outside", "filter"}
    assert m["mode"] == "open-loop" and m["seed"] == 0 and m["scenario"] == "lateral"
    assert m["corrections"]["applied"] == 0 and m["corrections"]["rejected"] == 0
    assert math.isclose(m["final_error"]["xy_m"], math.hypot(m["final_error"]["x_m"], m["final_error"]["y_m"]))
    assert 0 < m["sim_time_s"] and 0 < m["wall_time_s"] and m["real_time_factor"] > 0
    assert m["zmp"]["min_margin_m"] <= m["zmp"]["p01_margin_m"] <= m["zmp"]["median_margin_m"]
    assert 0.0 <= m["zmp"]["frac_ticks_outside"] <= 1.0
    assert 0 < m["tick_us"]["median"] <= m["tick_us"]["p99"]
    for f in ("drift.png", "path.png", "run.rrd"):
        assert (out / f).stat().st_size > 1000, f
    assert (out / "drift.png").read_bytes()[:4] == b"\x89PNG"
    _check_recording(out / "run.rrd")


def _check_recording(path):
    """The recording loads in rerun's own reader and holds every entity the issue lists."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    exe = shutil.which("rerun", path=str(Path(sys.executable).parent))
    assert exe, "the rerun CLI ships with rerun-sdk"
    assert subprocess.run([exe, "rrd", "verify", str(path)], capture_output=True, timeout=120).returncode == 0
    dump = subprocess.run([exe, "rrd", "print", str(path)], capture_output=True, text=True, timeout=120).stdout
    for entity in ["/robot/WAIST", "/robot/LLEG_LINK5", "/plan/footsteps", "/actual/footprints", "/reference/com",
                   "/reference/zmp", "/measured/zmp", "/measured/support_polygon", "/series/drift_xy_m",
                   "/series/zmp_margin_m"]:
        assert entity in dump, entity


def test_measured_zmp_of_a_standing_robot_is_its_com_projection(model, half_sitting):
    """Standing still there is no acceleration, so the centre of pressure
    from the contact forces must sit under the plant's own CoM."""
    from harness.measure import Probe
    from harness.plant import build_robot_plant, set_configuration

    rp = build_robot_plant()
    set_configuration(rp.plant, rp.plant_context, half_sitting, model.joint_names)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    rp.command(half_sitting[7:][order], np.zeros(len(order)))
    rp.simulator.AdvanceTo(1.0)
    s = Probe(rp).read()
    com = rp.plant.CalcCenterOfMassPositionInWorld(rp.plant_context)
    assert np.linalg.norm(s.cop - com[:2]) < 1e-3
    assert s.foot_forces[:, 2].sum() == pytest.approx(model.total_mass * 9.81, rel=1e-3)
    span = s.hull.max(axis=0) - s.hull.min(axis=0)
    np.testing.assert_allclose(span, [0.23, 2 * (0.095 + 0.074)], atol=1e-3)  # outer contact spheres of both soles


def test_controller_gets_no_true_state():
    """A push moves the plant but not the controller: without force sensors
    the commands are bit-identical; with them, only the legs' targets change,
    through the foot force control's offset."""
    model, sc, setup = cosim.prepare("straight", "open-loop", "nominal", 0, 0.005)
    from harness.disturbances import PlantDrift, Push

    pushed = cosim.RunSetup(**{**setup.__dict__, "drift": PlantDrift(pushes=(Push(time=3.5, duration=0.2, force=(0.0, 60.0, 0.0)),))})
    kw = dict(record_bodies=False, keep_commands=True, until_s=6.0)
    base = cosim.simulate(model, sc, setup, force_sensing=False, **kw)
    hit = cosim.simulate(model, sc, pushed, force_sensing=False, **kw)
    assert np.max(np.abs(hit.waist[:, 1] - base.waist[:, 1])) > 2e-3, "the push must move the plant"
    np.testing.assert_array_equal(hit.commands, base.commands)

    base_f = cosim.simulate(model, sc, setup, **kw)
    hit_f = cosim.simulate(model, sc, pushed, **kw)
    legs = np.array(["LEG" in n for n in base_f.actuated_joints])
    np.testing.assert_array_equal(hit_f.commands[:, :, ~legs], base_f.commands[:, :, ~legs])
    assert np.max(np.abs(hit_f.foot_dz - base_f.foot_dz)) > 1e-5
    assert np.max(np.abs(hit_f.commands[:, 0, legs] - base_f.commands[:, 0, legs])) > 1e-6


def _scenario_with(tmp_path, extra: str):
    text = (scenarios.resolve("lateral")).read_text() + "\n" + extra
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "extra, expected",
    [
        ("[plant]\nfrobnicate = 1\n", "plant.frobnicate"),
        ("[plant]\nfriction = -0.3\n", "plant.friction"),
        ("[plant.joint_offsets]\nNOT_A_JOINT = 0.01\n", "NOT_A_JOINT"),
        ("[plant]\nslope_deg = [1.0]\n", "plant.slope_deg"),
        ("[[plant.pushes]]\ntime = 1.0\nforce = [0, 1, 0]\n", "plant.pushes[0].duration"),
        ("[plant.mass_errors.NOWHERE]\nscale = 1.1\n", "NOWHERE"),
    ],
)
def test_bad_plant_tables_exit_2_naming_the_key(tmp_path, capsys, extra, expected):
    p = _scenario_with(tmp_path, extra)
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1, err


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--scenario", "no_such_scenario"], "unknown scenario 'no_such_scenario'"),
        (["--scenario", "straight", "--dt", "0.003"], "--dt 0.003"),
        (["--scenario", "straight", "--dt", "0"], "--dt 0.0"),
        (["--scenario", "straight", "--seed", "-1"], "--seed -1"),
        (["--scenario", "/nonexistent/x.toml"], "does not exist"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, args, expected):
    assert cli_main(["run", *args, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert expected in capsys.readouterr().err


def test_malformed_scenario_exits_2(tmp_path, capsys):
    p = tmp_path / "broken.toml"
    p.write_text('name = "x"\n[gait\n')
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "broken.toml" in capsys.readouterr().err


def test_every_drift_source_builds_and_stands(tmp_path):
    """Each [plant] source on its own: the plant builds, and 2 s of standing
    and shifting neither crashes nor falls."""
    extras = [
        "[plant]\nfriction = 0.5\nslope_deg = [0.5, -0.5]\n",
        "[plant.ankle_compliance]\nstiffness_z = 1.0e5\nstiffness_tilt = 5000.0\n",
        "[plant.joint_offsets]\nRLEG_JOINT2 = 0.005\n[plant.joint_scale_errors]\nLLEG_JOINT0 = -0.1\n",
        "[plant.mass_errors.CHEST_LINK1]\nscale = 1.1\ncom_shift = [0.01, 0.0, 0.0]\n",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [20.0, 0.0, 0.0]\n",
    ]
    for extra in extras:
        p = _scenario_with(tmp_path, extra)
        model, sc, setup = cosim.prepare(str(p), "open-loop", "scenario", 0, 0.005)
        assert not setup.drift.is_nominal
        rec = cosim.simulate(model, sc, setup, record_bodies=False, until_s=2.0)
        assert not rec.fell, extra

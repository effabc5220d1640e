"""The Rust pattern generator as seen from Python, cross-checked with Drake."""

import numpy as np
import pytest
from pydrake.planning import ZmpPlanner
from pydrake.trajectories import PiecewisePolynomial

from harness import scenarios


@pytest.fixture(scope="module")
def paper_plan(model):
    return scenarios.load(scenarios.resolve("paper"), model).plan()


def test_every_shipped_scenario_plans(model):
    names = scenarios.shipped_names()
    assert {"straight", "turn", "lateral", "paper"} <= set(names)
    for name in names:
        plan = scenarios.load(scenarios.resolve(name), model).plan()
        a = plan.arrays()
        assert a["t"].shape == (plan.n_ticks,)
        assert np.all(np.isfinite(a["com"])) and np.all(np.isfinite(a["feet"]))
        assert a["feet"].shape == (plan.n_ticks, 2, 4)


def test_com_agrees_with_drake_zmp_planner(paper_plan):
    """Drake's ZmpPlanner solves the cart-table as an LQR whose cost tracks
    the ZMP (Qy = I) with a small CoM-jerk weight (R = 1e-6·I); ours is the
    exact LIPM solution of Eq. 5 for the same piecewise-linear ZMP. As R → 0
    the LQR tends to the exact solution, so the two should nearly coincide.
    Measured: 1.6e-6 m RMS, 2.9e-6 m max on `paper`. We assert 1e-4 m, well
    inside the issue's 1 cm, so that a real disagreement (a wrong ω, a shifted
    knot, a different end condition, each worth millimetres) fails."""
    times, points = paper_plan.zmp_knots()
    zmp = PiecewisePolynomial.FirstOrderHold(times, points.T)
    a = paper_plan.arrays()
    x0 = np.concatenate([a["com"][0, :2], a["com_vel"][0, :2]])
    zp = ZmpPlanner()
    zp.Plan(zmp, x0, paper_plan.com_height, 9.81, np.eye(2), 1e-6 * np.eye(2))
    drake_com = np.array([zp.get_nominal_com(t) for t in a["t"]]).reshape(-1, 2)
    err = np.linalg.norm(drake_com - a["com"][:, :2], axis=1)
    rms = float(np.sqrt(np.mean(err**2)))
    print(f"CoM vs Drake ZmpPlanner: RMS {rms:.2e} m, max {err.max():.2e} m")
    assert rms <= 1e-4


def test_bad_scenarios_raise_named_errors(model, tmp_path):
    with pytest.raises(ValueError, match="unknown scenario 'nowhere'"):
        scenarios.resolve("nowhere")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\nspeed = 3\n[path]\nwaypoints=[[0,0],[1,0]]\nstep_length=0.2\n")
    with pytest.raises(ValueError, match="unknown field `speed`"):
        scenarios.load(scenarios.resolve(str(bad)), model)
    bad.write_text("name = 'x'\n[[steps]]\nside='right'\npose=[0.9,-0.095,0]\n")
    with pytest.raises(ValueError, match="footstep 2: forward step"):
        scenarios.load(scenarios.resolve(str(bad)), model).plan()
    with pytest.raises(FileNotFoundError):
        scenarios.resolve(str(tmp_path / "missing.toml"))


def test_shipped_names_win_over_files_in_the_working_directory(tmp_path, monkeypatch):
    """A file or folder named like a shipped scenario in the working
    directory does not shadow it; a path-like argument is a file."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper").mkdir()
    (tmp_path / "straight").write_text("not a scenario")
    assert scenarios.resolve("paper") == scenarios.SCENARIOS_DIR / "paper.toml"
    assert scenarios.resolve("straight") == scenarios.SCENARIOS_DIR / "straight.toml"
    (tmp_path / "mine.toml").write_text("name = 'm'\n")
    assert scenarios.resolve("mine.toml") == tmp_path / "mine.toml"
    assert scenarios.resolve("./straight") == tmp_path / "straight"
    with pytest.raises(ValueError, match="unknown scenario 'mine'.*./mine.toml"):
        scenarios.resolve("mine")
    with pytest.raises(FileNotFoundError, match="is not a file"):
        scenarios.resolve("./paper")

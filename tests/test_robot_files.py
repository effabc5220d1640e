"""The robot files: everything robot-specific comes from
`models/<robot>/robot.toml`, and no code outside a robot's folder names
its joints or links."""

from __future__ import annotations

import re

import pytest

from harness import REPO_ROOT, robots
from harness._core import Model


def _code() -> dict[str, str]:
    """Every non-test source the controller and the harness run, and the
    shipped scenarios: Rust up to its first `#[cfg(test)]` (the test
    modules close each file)."""
    out = {}
    for path in sorted((REPO_ROOT / "harness").rglob("*.py")) + [REPO_ROOT / "harness" / "_core.pyi"]:
        out[str(path.relative_to(REPO_ROOT))] = path.read_text()
    for crate in ("humanoid-core", "humanoid-py"):
        for path in sorted((REPO_ROOT / "rust" / crate / "src").rglob("*.rs")):
            out[str(path.relative_to(REPO_ROOT))] = path.read_text().split("#[cfg(test)]")[0]
    for path in sorted((REPO_ROOT / "models" / "scenarios").glob("*.toml")):
        out[str(path.relative_to(REPO_ROOT))] = path.read_text()
    return out


def _names(robot: str) -> set[str]:
    model = robots.load(robot)
    return set(model.joint_names) | set(model.body_names)


def leaks(code: dict[str, str], names: set[str]) -> list[str]:
    pattern = re.compile(r"(?<![A-Za-z0-9_])(" + "|".join(sorted(map(re.escape, names))) + r")(?![A-Za-z0-9_])")
    return [f"{file}: {m.group(1)}" for file, text in code.items() for m in pattern.finditer(text)]


@pytest.mark.parametrize("robot", robots.names())
def test_no_code_outside_a_robots_folder_names_its_joints_or_links(robot):
    assert leaks(_code(), _names(robot)) == []


def test_the_leak_check_finds_a_name():
    # The check itself: a name written into code is found.
    code = {"harness/x.py": 'ankle = plant.GetBodyByName("RLEG_LINK5")\nR_KNEE_S2 = 1'}
    assert leaks(code, _names("hrp2")) == ["harness/x.py: RLEG_LINK5"]
    assert leaks(code, _names("jvrc1")) == []


def test_both_robots_load_with_their_roles():
    for robot in robots.names():
        info = robots.load(robot).robot
        assert info.name == robot and len(info.leg_joints) == 2 and all(len(leg) == 6 for leg in info.leg_joints)
        assert info.joint_by_role("right_knee") in info.leg_joints[0]
    with pytest.raises(ValueError, match="unknown robot 'asimo'"):
        robots.robot_file("asimo")


def test_a_bare_urdf_has_no_robot_file():
    model = Model(str(REPO_ROOT / "models" / "hrp2" / "hrp2.urdf"))
    with pytest.raises(ValueError, match="loaded from its URDF alone"):
        _ = model.robot


@pytest.mark.parametrize("robot", robots.names())
def test_every_shipped_scenario_plans_on_either_robot(robot):
    from harness import scenarios

    model = robots.load(robot)
    for name in scenarios.shipped_names():
        sc = scenarios.load(scenarios.resolve(name), model)
        assert sc.plan().n_ticks > 0, name


def test_a_scenarios_table_for_a_robot_applies_to_that_robot_alone(tmp_path):
    from harness import scenarios

    path = tmp_path / "s.toml"
    path.write_text(
        'name = "s"\n[gait]\nstep_duration = 0.8\n[robots.jvrc1.gait]\nstep_duration = 1.2\n'
        "[path]\nwaypoints = [[0.0, 0.0], [0.6, 0.0]]\nstep_length = 0.2\n"
    )
    assert scenarios.load(path, robots.load("hrp2")).plan().step_duration == pytest.approx(0.8)
    assert scenarios.load(path, robots.load("jvrc1")).plan().step_duration == pytest.approx(1.2)


def test_the_robot_defaults_lie_under_the_file(tmp_path):
    from harness import scenarios

    path = tmp_path / "s.toml"
    path.write_text('name = "s"\n[path]\nwaypoints = [[0.0, 0.0], [0.6, 0.0]]\nstep_length = 0.2\n')
    jvrc, hrp2 = robots.load("jvrc1"), robots.load("hrp2")
    # JVRC-1's robot file walks at 0.85 m, 1.0 s a step, and has no bush.
    plan = scenarios.load(path, jvrc).plan()
    assert plan.com_height == pytest.approx(0.85) and plan.step_duration == pytest.approx(1.0)
    assert scenarios.load(path, jvrc).plant.ankle_compliance is None
    assert scenarios.load(path, hrp2).plant.ankle_compliance is not None
    path.write_text(path.read_text() + "[gait]\nstep_duration = 0.9\n")
    assert scenarios.load(path, jvrc).plan().step_duration == pytest.approx(0.9)

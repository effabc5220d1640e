import numpy as np
import pytest

from harness import robots


@pytest.fixture(scope="session")
def model():
    return robots.load("hrp2")


@pytest.fixture(scope="session")
def half_sitting(model):
    return model.load_posture(model.robot.half_sitting)


STAND = """name = "stand"
description = "Standing on both feet for 6 s, then two short steps."
[gait]
standing_start = 6.0
standing_end = 1.0
[path]
waypoints = [[0.0, 0.0], [0.2, 0.0]]
step_length = 0.1
"""


@pytest.fixture
def stand_scenario(tmp_path):
    """A scenario file that stands still long enough to push or twist the robot."""
    path = tmp_path / "stand.toml"
    path.write_text(STAND)
    return path


def random_configuration(model, rng):
    """Random floating-base pose and joints inside their limits, Rust layout."""
    from pydrake.all import RollPitchYaw

    rpy = rng.uniform([-0.6, -0.6, -np.pi], [0.6, 0.6, np.pi])
    quat = RollPitchYaw(rpy).ToQuaternion()
    q = np.empty(model.nq)
    q[0:3] = rng.uniform([-2, -2, 0.2], [2, 2, 1.2])
    q[3:7] = [quat.w(), quat.x(), quat.y(), quat.z()]
    q[7:] = rng.uniform(model.lower_limits, model.upper_limits)
    return q

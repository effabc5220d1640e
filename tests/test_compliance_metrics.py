"""`metrics.compliance` on a made-up record: the stance bush's shear at each
touchdown, and the stance sole's yaw slip over the steps that turn."""

from types import SimpleNamespace

import numpy as np
import pytest

from harness.report.metrics import compliance
from harness.sim.plant import BUSH_JOINT_AXES


def _record(bush: bool = True):
    n = 12
    t = np.arange(n) * 0.1
    # Footsteps 0 (right) and 1 (left) stand side by side, 2 (right) turns by 0.3 rad.
    footsteps = np.array([[0, 0.0, -0.1, 0.0], [1, 0.0, 0.1, 0.0], [0, 0.1, -0.1, 0.3]])
    # Left lands on step 1 at tick 2, holds through step 2's swing (the right
    # foot swinging: single support on the left, ticks 5-8), then lifts at 9.
    support = np.array([-1, -1, -1, -1, -1, 1, 1, 1, 1, 0, 0, 0])
    soles = np.zeros((n, 2, 3))
    soles[:, 1, 2] = [0.0, 0.0, 0.0, 0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.04, 0.04, 0.04]
    deflection = np.zeros((n, 2, 6))
    deflection[:, 0, BUSH_JOINT_AXES.index("X")] = 0.004  # the right foot's, the stance one at tick 2
    deflection[:, 1, BUSH_JOINT_AXES.index("X")] = -0.5
    return SimpleNamespace(
        t=t,
        landing_times=[t[2]],
        landings=[(1, 1, footsteps[1, 1:], footsteps[1, 1:])],
        soles=soles,
        support=support,
        bush=deflection if bush else None,
        footsteps=footsteps,
    )


def test_the_stance_bush_and_sole_are_read_between_touchdown_and_lift_off():
    c = compliance(_record())
    # The stance foot's (right) shear, not the landing foot's.
    assert c["touchdown_shear_x_mean_m"] == pytest.approx(0.004) and c["touchdowns"] == 1
    # From the touchdown (tick 2, yaw 0) to the last tick before the right
    # foot's single support ends it (tick 8, 0.006 rad): not tick 9's 0.04.
    assert c["turn_yaw_slip_mean_rad"] == pytest.approx(0.006) and c["turning_steps"] == 1


def test_a_straight_step_and_a_rigid_ankle_give_no_figure():
    r = _record(bush=False)
    r.footsteps[2, 3] = 0.0
    c = compliance(r)
    assert c == {"touchdown_shear_x_mean_m": None, "touchdowns": 0, "turn_yaw_slip_mean_rad": None, "turning_steps": 0}

"""What the loop measures, one observer per concern. After each plant step
an observer sees the tick's controller output and the plant's true state;
it owns its preallocated arrays and, at the end, returns its part of the
`RunRecord` as keyword fields. None of them reaches the controller.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from harness import _core
from harness._core import Verdict, se2_moved

if TYPE_CHECKING:
    from harness._core import PlantSample, Tick

#: The measured CoP is a moving average over this many ticks (`CopWindow`): impacts make it jumpy.
ZMP_FILTER_TICKS = 5
#: How often body poses are kept for the recording (ticks).
RECORD_EVERY = 10


class Observer:
    """Sees tick `k` (time `t`, the controller's output `out`, the plant's
    state `s` after the step) and gives its record fields up to tick `last`."""

    def observe(self, k: int, t: float, out: Tick, s: PlantSample) -> None:
        raise NotImplementedError

    def fields(self, last: int) -> dict:
        raise NotImplementedError


class TickLog(Observer):
    """The controller's references and the plant's waist, tick by tick
    (`_core.TickLog`, which reads both in Rust)."""

    def __init__(self, n: int, n_joints: int, keep_commands: bool, bush: bool):
        self._log = _core.TickLog(n, n_joints, keep_commands, bush)
        self.observe = self._log.observe

    def fields(self, last):
        return self._log.fields(last)


class ZmpScore(Observer):
    """The measured CoP averaged over `ZMP_FILTER_TICKS` and scored against
    the support of those ticks; it and the plant's DCM are also moved into
    the plan's frame as the controller's estimator anchors its own, to be
    set beside the stabilizer's references (`_core.ZmpScore`)."""

    def __init__(self, n: int, omega: float, min_contact_force: float):
        self._score = _core.ZmpScore(n, ZMP_FILTER_TICKS, omega, min_contact_force)
        self.observe = self._score.observe

    def fields(self, last):
        return self._score.fields(last)


class Contacts(Observer):
    """Each obstacle contact, at its start."""

    def __init__(self):
        self.contacts: list = []
        self._touching: frozenset = frozenset()

    def observe(self, k, t, out, s):
        for name in s.obstacle_contacts - self._touching:
            self.contacts.append((t, name))
        self._touching = s.obstacle_contacts

    def fields(self, last):
        return {"obstacle_contacts": self.contacts}


class Landings(Observer):
    """Touchdowns in the plant, from each foot's true normal force with
    hysteresis, each paired with the footstep that foot was last swinging
    to in the controller's plan and its footprint read 10 ticks later,
    mid double support (`_core.Landings`)."""

    def __init__(self, footsteps: np.ndarray, dt: float):
        self._landings = _core.Landings(footsteps, dt)
        self.observe = self._landings.observe

    def read(self) -> None:
        """The footprints still due, where the soles are now (at the walk's end)."""
        self._landings.read()

    def fields(self, last):
        return self._landings.fields(last)


class BodyPoses(Observer):
    """Every body's pose every `RECORD_EVERY` ticks, for the recordings;
    `on_bodies(t, names, poses)` sees each set as it is taken (a live view)."""

    def __init__(self, rp, dt: float, on_bodies=None):
        self.rp, self.dt, self.on_bodies = rp, dt, on_bodies
        self.bodies = [rp.plant.get_body(i) for i in rp.plant.GetBodyIndices(rp.robot)]
        self.names = [b.name() for b in self.bodies]
        self.poses: list = []

    def observe(self, k, t, out, s):
        if k % RECORD_EVERY:
            return
        plant, ctx = self.rp.plant, self.rp.plant_context
        self.poses.append(
            ((k + 1) * self.dt, np.array([plant.EvalBodyPoseInWorld(ctx, b).GetAsMatrix4() for b in self.bodies]))
        )
        if self.on_bodies is not None:
            self.on_bodies(self.poses[-1][0], self.names, self.poses[-1][1])

    def fields(self, last):
        return {"body_poses": self.poses}


class PlanHistory(Observer):
    """The footsteps of the plan in force after each applied correction,
    where they fall in the world (for display)."""

    def __init__(self, ctrl, start: PlantSample):
        self.ctrl = ctrl
        self.before = start  # the plant's state the tick was decided on
        self.plans: list = []

    def observe(self, k, t, out, s):
        if out.decision is not None and out.decision.verdict == Verdict.APPLIED:
            # The plan, in the controller's frame, moved by its drift: the true
            # waist against the controller's own.
            steps = se2_moved(self.ctrl.plan().footsteps, tuple(self.before.waist), self.ctrl.configuration())
            self.plans.append(((k + 1) * self.ctrl.dt, steps))
        self.before = s

    def fields(self, last):
        return {"plan_footsteps": self.plans}

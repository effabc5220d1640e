"""Pushes on the plant's own clock: a Drake source whose output, the
external forces active at the context's time, the plant reads at each of
its steps. So a push lasts exactly its duration, whatever the control
period, as long as its start and duration are whole plant steps (a
discrete plant samples its input at step starts; `PlantSettings.check_pushes`
refuses the rest).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


class PushSchedule(LeafSystem):
    def __init__(self, plant, pushes, time_step: float):
        super().__init__()
        self._forces = []
        for p in pushes:
            f = ExternallyAppliedSpatialForce()
            f.body_index = plant.GetBodyByName(p.link).index()
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(np.asarray(p.torque, dtype=float), np.asarray(p.force, dtype=float))
            # Whole plant steps: [first, last) step indices of the push.
            first = round(p.time / time_step)
            self._forces.append((first, first + round(p.duration / time_step), f))
        self._dt = time_step
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._output
        )

    def _output(self, context, out) -> None:
        # The plant samples at step starts t = k·dt: index by the step.
        k = round(context.get_time() / self._dt)
        out.set_value([f for first, last, f in self._forces if first <= k < last])

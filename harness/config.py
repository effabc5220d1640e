"""Settings the harness sets itself: the stabilizer on rigid ankles. Every
scenario table ([plant], [mocap], [controller], [expect]) is the Rust
core's (serde), checked there."""

from __future__ import annotations

#: The controller on rigid ankles (the rigid plant, or `rigid_ankles = true`):
#: foot force difference control alone, at the point contacts' gain. On
#: point contacts the CoP loop and the bush feedforward, which the defaults
#: switch on for HRP-2's bush, rock the robot off its feet.
RIGID_STABILIZER = {
    "controller.stabilizer.dcm.enabled": False,
    "controller.stabilizer.cop.enabled": False,
    "controller.stabilizer.feedforward.enabled": False,
    "controller.stabilizer.foot_force.gain": 3e-5,
}

"""The simulated world and what the controller may know of it.

- `plant`: the Drake robot among the scenario's obstacles, with its drift
  sources (`drift`) and pushes (`pushes`) applied to the plant only;
- `sensors`, `mocap`: the sensor models, the controller's only inputs;
- `truth`: the plant's true state, for scoring only;
- `cosim`: the loop, sense → tick → actuate → step → record.
"""

"""`harness bench sim`: what the co-simulation costs, measured in one run.

1. The `paper` walk (its drift set) with the Rust controller, sensors and
   probe in the loop, as `harness run` does it (no recording).
2. The same plant replaying the recorded joint targets with no controller:
   one FixValue and one AdvanceTo per tick, i.e. bare Drake.
The overhead ratio is the wall time of (1) over (2).
"""

from __future__ import annotations

import time

import numpy as np

from harness import HRP2_URDF, cosim
from harness.plant import PlantOptions, build_robot_plant, set_configuration


def replay(model, sc, setup, record) -> tuple[float, np.ndarray]:
    rp = build_robot_plant(HRP2_URDF, PlantOptions(time_step=setup.plant_dt), setup.drift, sc.obstacles)
    set_configuration(rp.plant, rp.plant_context, record.initial_q, model.joint_names)
    dt = 0.005
    step_us = np.empty(len(record.commands))
    t0 = time.perf_counter()
    for k, (q_d, v_d) in enumerate(record.commands):
        s = time.perf_counter_ns()
        rp.command(q_d, v_d)
        rp.simulator.AdvanceTo((k + 1) * dt)
        step_us[k] = (time.perf_counter_ns() - s) / 1e3
    return time.perf_counter() - t0, step_us


def main(scenario: str = "paper") -> int:
    model, sc, setup = cosim.prepare(scenario, "open-loop", "scenario", 0, 0.005)
    rec = cosim.simulate(model, sc, setup, record_bodies=False, keep_commands=True)
    bare_wall, step_us = replay(model, sc, setup, rec)
    sim_t = float(rec.t[-1])
    loop_us = rec.wall_time_s / len(rec.t) * 1e6
    print(f"{scenario} walk, {len(rec.t)} ticks of 5 ms ({sim_t:.1f} s simulated), plant time step 5 ms")
    print(f"{'run':<46} {'wall s':>8} {'RTF':>6} {'per tick µs':>12}")
    print(f"{'controller + sensors + probe in the loop':<46} {rec.wall_time_s:>8.2f} {sim_t / rec.wall_time_s:>6.1f} {loop_us:>12.0f}")
    print(f"{'bare Drake replaying the recorded targets':<46} {bare_wall:>8.2f} {sim_t / bare_wall:>6.1f} {bare_wall / len(rec.t) * 1e6:>12.0f}")
    print(f"overhead ratio (loop / bare): {rec.wall_time_s / bare_wall:.2f}")
    print(f"Rust controller tick: median {np.median(rec.tick_us):.1f} µs, p99 {np.percentile(rec.tick_us, 99):.1f} µs")
    print(f"bare physics step:    median {np.median(step_us):.1f} µs, p99 {np.percentile(step_us, 99):.1f} µs")
    return 0

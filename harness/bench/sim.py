"""`harness bench sim`: what the co-simulation costs, measured in one run.

Each row is a walk of `paper` (its drift set) with the Rust controller,
sensors and probe in the loop, as `harness run` does it (no recording), and
the same plant with no controller replaying that walk's joint targets: one
FixValue and one AdvanceTo per tick, i.e. bare Drake. The rows: open loop
on HRP-2's bush (on its corner soles, and on its grid soles: what the
distributed contact costs), the corrected mode (the correction and the
motion capture in the tick), and open loop on rigid ankles (the rigid
plant, the stabilizer as tuned for them).

This machine's speed drifts by a quarter within a minute, so the loop and
its bare replay run in lockstep, in chunks of `CHUNK` ticks (a second of
walk, a fraction of a second of wall time): the loop pauses off its clock
while the replay catches up, and both see the machine as it is then. The
walk is deterministic: the paired loop's waist path is checked to be the
recorded one whose targets the replay plays. The ratio per row is the
median over the repetitions of loop wall time over bare wall time. The
per-part table splits a loop tick as `cosim.LOOP_PARTS` times it: median
and p99 per tick of each part, and the mean, whose sum is the loop's wall
time but for the loop statement itself ("other").
"""

from __future__ import annotations

import time

import numpy as np

from harness.sim import cosim
from harness.sim.plant import PlantOptions, build_robot_plant, set_configuration
from harness.spec import RunSpec

#: Ticks of the walk between the loop and its replay taking turns.
CHUNK = 200

#: (label, mode, plant, overrides): the robot's default soles unless named.
ROWS = (
    ("open loop, bush", "open-loop", "scenario", {}),
    ("open loop, bush, grid", "open-loop", "scenario", {"plant.sole_contact": "grid"}),
    ("corrected, bush", "corrected", "scenario", {}),
    ("open loop, rigid", "open-loop", "rigid", {}),
)


class Replay:
    """A fresh plant replaying a record's joint targets with no controller,
    as far as it is asked to; its wall time and per-tick cost add up."""

    def __init__(self, world: cosim.World, record: cosim.RunRecord):
        setup = world.setup
        self.rp = build_robot_plant(
            world.model, PlantOptions(time_step=setup.plant_dt), setup.drift, world.scenario.obstacles
        )
        set_configuration(self.rp.plant, self.rp.plant_context, record.initial_q, world.model)
        self.commands, self.dt = record.commands, setup.control_dt
        self.k, self.wall = 0, 0.0
        self.step_us = np.empty(len(self.commands))

    def advance(self, until: int) -> None:
        t0 = time.perf_counter()
        for k in range(self.k, min(until, len(self.commands))):
            s = time.perf_counter_ns()
            self.rp.command(*self.commands[k])
            self.rp.simulator.AdvanceTo((k + 1) * self.dt)
            self.step_us[k] = (time.perf_counter_ns() - s) / 1e3
        self.k = max(self.k, min(until, len(self.commands)))
        self.wall += time.perf_counter() - t0


def paired(world: cosim.World, record: cosim.RunRecord) -> tuple[cosim.RunRecord, Replay]:
    """The loop again, as far as `record` went, with its replay in lockstep:
    each runs `CHUNK` ticks in turn, on its own clock."""
    bare = Replay(world, record)
    sim = cosim.CoSimulation(world, cosim.SimOptions(record_bodies=False, until_s=float(record.t[-1])))
    while not sim.done:
        sim.run(sim.k + CHUNK)
        bare.advance(sim.k)
    rec = sim.record()
    bare.advance(len(record.commands))
    if not np.array_equal(rec.waist, record.waist):
        raise RuntimeError(
            f"{world.setup.mode} on {world.setup.plant_label}: the walk changed between two runs; "
            "the replay would be another walk"
        )
    return rec, bare


def main(scenario: str = "paper", repeats: int = 3) -> int:
    med = lambda xs: float(np.median(xs))  # noqa: E731
    results = {}
    for name, mode, plant, overrides in ROWS:
        world = cosim.prepare(RunSpec(scenario, mode, plant, 0, overrides=overrides))
        record = cosim.simulate(world, cosim.SimOptions(record_bodies=False, keep_commands=True))
        results[name] = [paired(world, record) for _ in range(repeats)]
    rec = results[ROWS[0][0]][0][0]
    n, dt = len(rec.t), rec.setup.control_dt
    print(
        f"{scenario} walk, {n} ticks of {dt * 1e3:g} ms ({float(rec.t[-1]):.1f} s simulated), "
        f"plant time step {rec.setup.plant_dt * 1e3:g} ms"
    )
    print(
        f"each row: the loop and bare Drake replaying its targets, in lockstep by {CHUNK} "
        f"ticks; median of {repeats} runs"
    )
    print(f"{'row':<22} {'loop s':>8} {'RTF':>6} {'bare s':>8} {'RTF':>6} {'loop/bare':>10}")
    for name, runs in results.items():
        sim_t = float(runs[0][0].t[-1])
        loop, bare = med([r.wall_time_s for r, _ in runs]), med([b.wall for _, b in runs])
        ratio = med([r.wall_time_s / b.wall for r, b in runs])
        print(f"{name:<22} {loop:>8.2f} {sim_t / loop:>6.1f} {bare:>8.2f} {sim_t / bare:>6.1f} {ratio:>10.2f}")
    print(f"{'per-tick cost':<34} {'median µs':>10} {'p99 µs':>10}")
    for name, runs in results.items():
        for what, xs in (
            (f"Rust tick, {name}", [r.tick_us for r, _ in runs]),
            (f"bare physics step, {name}", [b.step_us for _, b in runs]),
        ):
            allx = np.concatenate(xs)
            print(f"{what:<34} {np.median(allx):>10.1f} {np.percentile(allx, 99):>10.1f}")
    print("where a loop tick goes, µs: median / p99 / mean per tick")
    print(f"{'part':<10}" + "".join(f" {name:>24}" for name in results))
    for part in (*cosim.LOOP_PARTS, "other", "total"):
        cells = []
        for runs in results.values():
            recs = [r for r, _ in runs]
            ticks_all = sum(len(r.t) for r in recs)
            if part in ("other", "total"):
                total = sum(r.wall_time_s for r in recs) * 1e6 / ticks_all
                mean = (
                    total - sum(np.concatenate([r.part_us[p] for r in recs]).mean() for p in cosim.LOOP_PARTS)
                    if part == "other"
                    else total
                )
                cells.append(f"{'':>15}{mean:>9.1f}")
            else:
                x = np.concatenate([r.part_us[part] for r in recs])
                cells.append(f"{np.median(x):>7.1f} /{np.percentile(x, 99):>7.1f} /{x.mean():>7.1f}")
        print(f"{part:<10}" + "".join(f" {c:>24}" for c in cells))
    return 0

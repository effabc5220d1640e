"""Command line of the harness: `harness <command> --help` documents each."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="harness",
        description="Closed-loop humanoid trajectory following: Rust controller, Drake plant.",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    sub.add_parser("model-check", help="load the HRP-2 model in Rust and in Drake and print its summary")
    r = sub.add_parser(
        "run",
        help="co-simulate one walk in Drake and write metrics.json, run.rrd, drift.png, path.png",
        description="Co-simulate one walk: the Rust controller drives the Drake plant at 200 Hz. "
        "Writes DIR/metrics.json, DIR/run.rrd (view with `rerun DIR/run.rrd`), DIR/drift.png and DIR/path.png. "
        "Exit code 0 on a completed run (a fall is a result, reported in metrics.json), 2 on bad input.",
    )
    r.add_argument("--scenario", required=True, metavar="NAME|FILE", help="a shipped scenario name (models/scenarios) or a TOML file")
    r.add_argument(
        "--mode",
        default="open-loop",
        choices=["open-loop", "naive", "corrected"],
        help="open-loop: the plan as planned; naive: proportional CoM/waist correction from motion capture (paper Fig. 2); "
        "corrected: the paper's footstep correction (default: open-loop)",
    )
    r.add_argument("--validator", choices=["full", "paper"], default=None, help="corrected mode's step validator (default: the scenario's, else full)")
    r.add_argument("--plant", default="scenario", choices=["scenario", "nominal"], help="'scenario': the scenario's [plant] drift sources; 'nominal': none (default: scenario)")
    r.add_argument("--seed", type=int, default=0, help="random seed of the run's noise sources (default: 0)")
    r.add_argument("--dt", type=float, default=0.005, help="plant time step in s; must divide the 5 ms control period (default: 0.005)")
    r.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory (created)")
    r.add_argument("--no-recording", action="store_true", help="skip run.rrd")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    c = sub.add_parser(
        "compare",
        help="run open-loop, naive and corrected on the same plant, disturbances and seeds; write comparison.json/.md and plots",
        description="Runs the three modes on identical plant, disturbances, motion-capture noise and seeds. "
        "Writes DIR/comparison.json, DIR/comparison.md, DIR/drift_compare.png, DIR/path_compare.png and "
        "DIR/MODE/seed_N/ (everything `harness run` writes, with run.rrd). Exit code 2 on bad input.",
    )
    c.add_argument("--scenario", required=True, metavar="NAME|FILE", help="a shipped scenario name or a TOML file")
    c.add_argument("--seeds", default="0-4", help="seeds as A-B or A,B,C (default: 0-4)")
    c.add_argument("--plant", default="scenario", choices=["scenario", "nominal"], help="drift sources (default: scenario)")
    c.add_argument("--validator", choices=["full", "paper"], default=None, help="corrected mode's step validator")
    c.add_argument("--dt", type=float, default=0.005, help="plant time step in s (default: 0.005)")
    c.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory (created)")
    c.add_argument("--no-recording", action="store_true", help="skip the run.rrd files")
    b = sub.add_parser("bench", help="benchmarks that print figures (median, p99)")
    b.add_argument(
        "what",
        choices=["ik", "sim"],
        help="ik: every tick of the paper plan through our IK, Drake's and Pink's; "
        "sim: real-time factor of the paper walk with the controller in the loop vs the plant replaying its targets",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "model-check":
        from harness import model_check

        return model_check.main()
    if args.command == "run":
        return _run(args)
    if args.command == "compare":
        from harness import compare

        try:
            seeds = compare.parse_seeds(args.seeds)
            compare.main(args.scenario, seeds, args.plant, args.validator, args.dt, args.out, record=not args.no_recording)
        except (ValueError, FileNotFoundError) as e:
            print(f"harness compare: error: {e}", file=sys.stderr)
            return 2
        return 0
    if args.command == "bench":
        if args.what == "sim":
            from harness import bench_sim

            return bench_sim.main()
        from harness import bench

        return bench.main(args.what)
    return 2


def _run(args) -> int:
    from harness.run import run_to_dir, summary_line

    try:
        m, _ = run_to_dir(args.scenario, args.mode, args.plant, args.seed, args.dt, args.out, progress=not args.quiet, record=not args.no_recording, validator=args.validator)
    except (ValueError, FileNotFoundError) as e:
        print(f"harness run: error: {e}", file=sys.stderr)
        return 2
    print(summary_line(m))
    print(f"wrote {args.out}/metrics.json, corrections.jsonl, drift.png, path.png" + ("" if args.no_recording else ", run.rrd"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

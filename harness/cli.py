"""Command line of the harness: `harness <command> --help` documents each."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from harness._core import CONTROL_PERIOD
from harness.engine import Interrupted
from harness.spec import Mode, Plant, RunSpec, SpecError, Validator

MODES = [m.value for m in Mode]
PLANT_LABELS = [p.value for p in Plant]
VALIDATORS = [v.value for v in Validator]
#: The flag that sets each library setting, for the library's errors.
FLAGS = {
    "robot": "--robot",
    "scenario": "--scenario",
    "mode": "--mode",
    "modes": "--modes",
    "plant": "--plant",
    "seed": "--seed",
    "seeds": "--seeds",
    "plant_dt": "--dt",
    "validator": "--validator",
    "out": "--out",
    "workers": "--workers",
    "vary": "--vary",
    "engine": "--engine",
    "address": "--address",
    "resume": "--resume",
    "ablation": "--ablation",
    "expect": "--expect",
    "junit": "--junit",
}


def _out_dir(text: str) -> Path:
    """An output directory. An empty one is refused: Path("") is the working
    directory, where a script's unset variable would quietly write."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} names no directory ('.' is this one)")
    return Path(text)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="harness",
        description="Closed-loop humanoid trajectory following: Rust controller, Drake plant.",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    m = sub.add_parser(
        "model-check",
        help="load a robot in Rust and in Drake, print its summary, and compare their kinematics",
    )
    _robot_flag(m, "the robot to check (default: hrp2)")
    r = sub.add_parser(
        "run",
        help="co-simulate one walk in Drake and write metrics.json, run.rrd, drift.png, path.png",
        description="Co-simulate one walk: the Rust controller drives the Drake plant at 200 Hz. "
        "Writes DIR/metrics.json, DIR/run.rrd (view with `rerun DIR/run.rrd`), DIR/drift.png and DIR/path.png. "
        "Exit code 0 on a completed run (a fall is a result, reported in metrics.json), 2 on bad input.",
    )
    r.add_argument(
        "--scenario",
        required=True,
        metavar="NAME|FILE",
        help="a shipped scenario name (models/scenarios) or a TOML file",
    )
    r.add_argument(
        "--mode",
        default="open-loop",
        choices=MODES,
        help="open-loop: the plan as planned; naive: proportional CoM/waist correction from motion "
        "capture (paper Fig. 2); "
        "corrected: the paper's footstep correction (default: open-loop)",
    )
    r.add_argument(
        "--validator",
        choices=VALIDATORS,
        default=None,
        help="corrected mode's step validator (default: the scenario's, else full); corrected mode only",
    )
    r.add_argument(
        "--plant",
        default="scenario",
        choices=PLANT_LABELS,
        help="'scenario': the scenario's [plant] drift sources; 'nominal': none (the ankle bush "
        "stays, it is the robot's); 'rigid': the drift sources on rigid ankles, with the "
        "stabilizer tuned for them (default: scenario)",
    )
    r.add_argument("--seed", type=int, default=0, help="random seed of the run's noise sources (default: 0)")
    r.add_argument(
        "--dt",
        type=float,
        default=CONTROL_PERIOD,
        help="plant time step in s, from 0.0001 to the 5 ms control period, which it must divide (default: 0.005)",
    )
    r.add_argument("--out", required=True, type=_out_dir, metavar="DIR", help="output directory (created)")
    r.add_argument("--no-recording", action="store_true", help="skip run.rrd")
    r.add_argument(
        "--html", action="store_true", help="also write run.html, a Meshcat replay that opens in a browser offline"
    )
    r.add_argument(
        "--meshcat",
        action="store_true",
        help="serve a live Meshcat view of the walk (its URL is printed), then its replay, until Ctrl-C",
    )
    r.add_argument(
        "--meshcat-host",
        default="localhost",
        metavar="HOST",
        help="the interface --meshcat listens on; Meshcat has no authentication (default: localhost)",
    )
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    _robot_flag(r)
    c = sub.add_parser(
        "compare",
        help="run open-loop, naive and corrected on the same plant, disturbances and seeds; write "
        "comparison.json/.md and plots",
        description="Runs the three modes on identical plant, disturbances, motion-capture noise and seeds. "
        "Writes DIR/comparison.json, DIR/comparison.md, DIR/drift_compare.png, DIR/path_compare.png and "
        "DIR/ROW/seed_N/ (everything `harness run` writes, with run.rrd, and run.html for "
        "the first seed), a row being a mode or, with --ablation, a variant of the correction. "
        "Exit code 2 on bad input.",
    )
    c.add_argument("--scenario", required=True, metavar="NAME|FILE", help="a shipped scenario name or a TOML file")
    c.add_argument("--seeds", default="0-4", help="seeds as A-B or A,B,C (default: 0-4)")
    c.add_argument("--plant", default="scenario", choices=PLANT_LABELS, help="drift sources (default: scenario)")
    c.add_argument("--validator", choices=VALIDATORS, default=None, help="corrected mode's step validator")
    c.add_argument("--dt", type=float, default=CONTROL_PERIOD, help="plant time step in s (default: 0.005)")
    c.add_argument("--out", required=True, type=_out_dir, metavar="DIR", help="output directory (created)")
    c.add_argument("--no-recording", action="store_true", help="skip the run.rrd files")
    c.add_argument("--quiet", action="store_true", help="no progress bar and no summary table")
    _robot_flag(c)
    c.add_argument("--workers", type=int, default=None, help="worker processes (default: the machine's cores)")
    c.add_argument(
        "--ablation",
        action="store_true",
        help="instead of the three modes: the paper's scheme as written (paper filter, validator "
        "and CoM blend), each addition of this project in turn, open loop and naive",
    )
    w = sub.add_parser(
        "sweep",
        help="Monte Carlo co-simulations over modes, seeds and scenario parameters, locally or on Ray",
        description="Runs the cross product of --modes, --seeds and every --vary list, one co-simulation per task. "
        "Writes DIR/runs.jsonl (one line per finished run; a rerun with the same DIR skips them), DIR/runs.csv, "
        "DIR/summary.md, DIR/summary.json, DIR/error_distribution.png and DIR/success_vs_KEY.png. "
        "Unknown keys or bad values fail before any run, with exit code 2.",
    )
    w.add_argument("--scenario", required=True, metavar="NAME|FILE", help="a shipped scenario name or a TOML file")
    w.add_argument("--modes", default=",".join(MODES), help="comma-separated modes (default: all three)")
    w.add_argument("--seeds", default="0-49", help="seeds as A-B or A,B,C (default: 0-49)")
    w.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...",
        help="a scenario parameter by dotted key, e.g. mocap.sigma_xy=0.005,0.01,0.02 or plant.friction=0.4,0.9 "
        "(repeatable)",
    )
    w.add_argument("--plant", default="scenario", choices=PLANT_LABELS, help="drift sources (default: scenario)")
    w.add_argument("--dt", type=float, default=CONTROL_PERIOD, help="plant time step in s (default: 0.005)")
    w.add_argument(
        "--engine",
        default="local",
        choices=["local", "ray"],
        help="local: a process pool; ray: Ray tasks (the 'ray' extra) (default: local)",
    )
    w.add_argument(
        "--address",
        default=None,
        help="Ray cluster address; the job ships this project to its nodes, which need only Ray "
        "and Drake (default: start a local Ray instance)",
    )
    w.add_argument("--workers", type=int, default=None, help="worker processes (default: the machine's cores)")
    w.add_argument(
        "--out",
        required=True,
        type=_out_dir,
        metavar="DIR",
        help="output directory (created; the same sweep rerun into it resumes)",
    )
    w.add_argument("--resume", action="store_true", help="DIR holds a different sweep: add this one's runs to it")
    w.add_argument("--force", action="store_true", help="DIR holds a different sweep: discard its runs")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    _robot_flag(w)
    k = sub.add_parser(
        "check",
        help="walk a scenario and hold every run to its [expect] bounds; exit 1 if one fails (for CI)",
        description="Walks --modes x --seeds of a scenario, each run into DIR/MODE/seed_N (everything `harness run` "
        "writes, its replay included), and holds each to the scenario's [expect] bounds, with --expect over them. "
        "Prints expectation, bound, measured value (worst seed), margin and pass or fail, and writes DIR/check.txt "
        "and, with --junit, JUnit XML. Exit code 0 when every bound holds, 1 when one fails, 2 on bad input.",
    )
    k.add_argument("--scenario", required=True, metavar="NAME|FILE", help="a shipped scenario name or a TOML file")
    k.add_argument(
        "--modes",
        default=None,
        help="comma-separated modes (default: open-loop and corrected, and naive if [expect.naive] exists, "
        "each where [expect] bounds it)",
    )
    k.add_argument("--seeds", default="0-4", help="seeds as A-B or A,B,C (default: 0-4)")
    k.add_argument("--plant", default="scenario", choices=PLANT_LABELS, help="drift sources (default: scenario)")
    k.add_argument("--dt", type=float, default=CONTROL_PERIOD, help="plant time step in s (default: 0.005)")
    k.add_argument(
        "--expect",
        action="append",
        default=[],
        metavar="[MODE.]KEY=BOUND",
        help="add or override a bound, e.g. zmp_margin_p01_m=0.01 or corrected.final_error_m=0.02 (repeatable)",
    )
    k.add_argument("--junit", type=Path, default=None, metavar="FILE", help="also write JUnit XML here")
    k.add_argument("--workers", type=int, default=None, help="worker processes (default: the machine's cores)")
    k.add_argument("--out", required=True, type=_out_dir, metavar="DIR", help="output directory (created)")
    k.add_argument("--quiet", action="store_true", help="no progress bar")
    _robot_flag(k)
    sub.add_parser(
        "report",
        help="regenerate every README figure and the committed study from this commit",
        description="Runs the studies behind the README's tables (compare, sweeps, benches) and writes reports/, "
        "then rewrites the README's generated tables between their markers.",
    )
    b = sub.add_parser("bench", help="benchmarks that print figures (median, p99)")
    b.add_argument(
        "what",
        choices=["ik", "sim", "sweep", "compare"],
        help="ik: every tick of the paper plan through our IK, Drake's and Pink's; "
        "sim: real-time factor of the paper walk with the controller in the loop vs the plant replaying its targets; "
        "sweep: sweep throughput with 1 and 2 local workers and on Ray; "
        "compare: `make run`'s comparison with 1 worker and with every core (about 12 minutes)",
    )
    _robot_flag(b, "ik only: the robot whose inverse geometry is timed (default: hrp2)")
    return p


def _robot_flag(p: argparse.ArgumentParser, text: str | None = None) -> None:
    from harness import robots

    p.add_argument(
        "--robot",
        default=None,
        choices=robots.names(),
        help=text or "the robot that walks (models/ROBOT/robot.toml; default: the scenario's, else hrp2)",
    )


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return _dispatch(args)
    except KeyboardInterrupt:
        # Ctrl-C: the engine stopped the workers; what finished is kept
        # (a sweep resumes from runs.jsonl).
        print(f"harness {args.command}: interrupted", file=sys.stderr)
        return 130
    except Interrupted as e:
        print(f"harness {args.command}: {e}", file=sys.stderr)
        return 130


def _dispatch(args) -> int:
    if args.command == "model-check":
        from harness import model_check, robots

        return model_check.main(args.robot or robots.DEFAULT_ROBOT)
    if args.command == "run":
        return _run(args)
    if args.command == "compare":
        return _compare(args)
    if args.command == "sweep":
        return _sweep(args)
    if args.command == "check":
        return _check(args)
    if args.command == "report":
        from harness import regenerate

        return regenerate.main()
    if args.command == "bench":
        if args.what == "sim":
            from harness.bench import sim

            return sim.main()
        if args.what == "sweep":
            from harness.bench import sweep

            return sweep.main()
        if args.what == "compare":
            from harness.bench import compare

            return compare.main()
        from harness.bench import ik

        return ik.main(args.robot)
    return 2


def _error(command: str, e: Exception) -> int:
    """One line on stderr, exit 2. A setting's error names its flag."""
    if isinstance(e, SpecError) and e.setting in FLAGS:
        value = e.value.value if hasattr(e.value, "value") else e.value
        if value is True:  # a switch: its flag says it all
            text = f"{FLAGS[e.setting]}: {e.reason}"
        else:
            shown = repr(value) if isinstance(value, str) else value
            text = f"{FLAGS[e.setting]} {shown}: {e.reason}"
    else:
        text = str(e)
    print(f"harness {command}: error: {printable(text)}", file=sys.stderr)
    return 2


#: An error line longer than this is cut: a message quotes what it refuses,
#: which may be a whole file.
MAX_MESSAGE = 600


def printable(text: str) -> str:
    """`text` safe for a terminal, on one line: control characters (an
    escape sequence in a scenario name, say) are shown escaped, not sent."""
    out = "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)
    if len(out) > MAX_MESSAGE:
        out = f"{out[:MAX_MESSAGE]}… ({len(out) - MAX_MESSAGE} more characters)"
    return out


def _compare(args) -> int:
    from harness import compare
    from harness.seeds import parse_seeds

    try:
        workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
        compare.main(
            args.scenario,
            parse_seeds(args.seeds),
            plant=args.plant,
            validator=args.validator,
            plant_dt=args.dt,
            out=args.out,
            record=not args.no_recording,
            progress=not args.quiet,
            workers=workers,
            ablation=args.ablation,
            robot=args.robot,
        )
    except (ValueError, FileNotFoundError) as e:
        return _error("compare", e)
    if not args.quiet:
        table = (args.out / "comparison.md").read_text()
        print(table[table.index("Summary per mode") :], end="")
        print(
            f"wrote {args.out}/comparison.json, comparison.md, drift_compare.png, path_compare.png "
            "and one directory per run"
        )
    return 0


def _parse_expect(items: list[str]) -> dict[str, float]:
    """`--expect [MODE.]KEY=BOUND` pairs; the core checks the keys and bounds."""
    out: dict[str, float] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip() or not text.strip():
            raise SpecError("expect", item, "must be [MODE.]KEY=BOUND, e.g. zmp_margin_p01_m=0.01")
        try:
            value: float = int(text) if text.strip().lstrip("+-").isdigit() else float(text)
        except ValueError:
            raise SpecError("expect", item, f"the bound {text!r} is not a number") from None
        if key.strip() in out:
            raise SpecError("expect", item, f"{key.strip()} is given twice")
        out[key.strip()] = value
    return out


def _check(args) -> int:
    import time

    from harness import expectations
    from harness.seeds import parse_seeds

    start = time.perf_counter()
    try:
        expect = _parse_expect(args.expect)
        if args.modes is None:
            modes = expectations.default_modes(args.scenario, args.robot)
        else:
            modes = [m.strip() for m in args.modes.split(",")]
        specs = [
            RunSpec(args.scenario, mode, args.plant, seed, args.dt, robot=args.robot)
            for mode in modes
            for seed in parse_seeds(args.seeds)
        ]
        if args.junit is not None:
            if args.junit.is_dir():
                raise SpecError("junit", str(args.junit), "is a directory: give a file")
            there = next(p for p in (args.junit.parent.absolute(), *args.junit.parent.absolute().parents) if p.exists())
            if not there.is_dir():
                raise SpecError("junit", str(args.junit), f"{there} is a file, not a directory")
        workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
        report = expectations.check_many(specs, args.out, expect, workers=workers, progress=not args.quiet)
    except (ValueError, FileNotFoundError) as e:
        return _error("check", e)
    table = report.table()
    (args.out / "check.txt").write_text(table + "\n")
    if args.junit is not None:
        args.junit.parent.mkdir(parents=True, exist_ok=True)
        args.junit.write_bytes(expectations.junit_xml(report, time.perf_counter() - start))
    print(table)
    held = "every bound holds" if report.passed else f"{len(report.failures)} of {len(report.lines)} checks fail"
    print(
        f"harness check {args.scenario}: {held}; wrote {args.out}/check.txt"
        + (f" and {args.junit}" if args.junit else "")
    )
    return 0 if report.passed else 1


def _sweep(args) -> int:
    from harness import sweep
    from harness.seeds import parse_seeds

    try:
        if args.resume and args.force:
            raise ValueError("--resume and --force say opposite things: give one")
        tasks = sweep.make_tasks(
            args.scenario,
            [m.strip() for m in args.modes.split(",")],
            parse_seeds(args.seeds),
            sweep.parse_vary(args.vary),
            args.plant,
            args.dt,
            args.robot,
        )
        rows = sweep.run_sweep(
            tasks,
            args.out,
            args.engine,
            args.workers,
            args.address,
            progress=not args.quiet,
            resume=args.resume,
            force=args.force,
        )
    except (ValueError, FileNotFoundError) as e:
        return _error("sweep", e)
    bad = sum(r["status"] != "ok" for r in rows)
    print(f"{len(rows)} runs ({bad} fell or failed); wrote {args.out}/runs.csv, summary.md and plots")
    return 0


def _run(args) -> int:
    from harness import outputs
    from harness.run_output import run_to_dir, summary_line
    from harness.sim import cosim

    try:
        spec = RunSpec(args.scenario, args.mode, args.plant, args.seed, args.dt, args.validator, robot=args.robot)
        world = cosim.prepare(spec)
        outputs.claim_out(args.out, "run")
    except (ValueError, FileNotFoundError) as e:
        return _error("run", e)
    live = None
    if args.meshcat:
        from harness.report import replay

        live = replay.LiveView(world.scenario.obstacles, world.setup.robot, args.meshcat_host)
        print(f"Meshcat live view: {live.url}", flush=True)
    m, rec = run_to_dir(
        world,
        args.out,
        progress=not args.quiet,
        record=not args.no_recording,
        html=args.html,
        on_bodies=live.bodies if live else None,
    )
    print(summary_line(m))
    print(
        f"wrote {args.out}/metrics.json, corrections.jsonl, drift.png, path.png"
        + ("" if args.no_recording else ", run.rrd")
        + (", run.html" if args.html else ""),
        flush=True,
    )
    if live is not None:
        import signal
        import threading

        replay.publish(rec, live.mc)
        # Our own handler: the process's SIGINT disposition is not Python's
        # once Drake's Meshcat server runs, and Ctrl-C would kill it.
        stop = threading.Event()
        signal.signal(signal.SIGINT, lambda *_: stop.set())
        print(f"the replay is served at {live.url}; Ctrl-C to stop", flush=True)
        stop.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())

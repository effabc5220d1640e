"""Command line of the harness: `harness <command> --help` documents each."""

from __future__ import annotations

import argparse
import sys


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="harness",
        description="Closed-loop humanoid trajectory following: Rust controller, Drake plant.",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    sub.add_parser("model-check", help="load the HRP-2 model in Rust and in Drake and print its summary")
    b = sub.add_parser("bench", help="benchmarks that print figures (median, p99)")
    b.add_argument("what", choices=["ik"], help="ik: every tick of the paper plan through our IK, Drake's and Pink's")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "model-check":
        from harness import model_check

        return model_check.main()
    if args.command == "bench":
        from harness import bench

        return bench.main(args.what)
    return 2


if __name__ == "__main__":
    sys.exit(main())

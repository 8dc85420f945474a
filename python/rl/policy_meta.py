"""``python -m rl.policy_meta add-clock DIR...``: add the gait clock (:mod:`rl.clock`) to a policy
exported before ``policy.json`` carried it (the shipped ones) and seal ``policy.json`` again
(:func:`gaitopt.integrity.write_sealed_json`) after checking every file it lists.
"""

from __future__ import annotations

import os
import sys

from gaitopt.cliargs import Parser
from gaitopt.gaits.library import file_sha256
from gaitopt.integrity import write_sealed_json
from rl.clock import CLOCK_UPDATE, clock_frequency, clock_spec, clock_table
from rl.policy import PolicyError, read_policy_json, verify_files
from rl.rundir import policy_dir_of

__all__ = ["CLOCK_UPDATE", "clock_table", "clock_spec", "clock_frequency", "add_clock", "main"]


def add_clock(policy_dir: str, library: str | None = None, robot_dir: str | None = None) -> dict:
    """Add (or replace) ``policy.json["clock"]`` and seal the file again; return the clock.

    Every file ``policy.json`` lists is checked against its sha256 first (a corrupt directory is
    refused, not sealed); the files themselves are not changed, so their hashes stay valid.
    """
    path = os.path.join(policy_dir, "policy.json")
    meta = read_policy_json(policy_dir)
    verify_files(policy_dir, meta)
    clock = clock_spec(meta, library, robot_dir)
    if clock is None:
        raise ValueError(f"{path}: no gait_frequency to make a clock from")
    before = file_sha256(path)
    meta = {k: v for k, v in meta.items() if k != "sha256"}
    meta["clock"] = clock
    # the file it replaces: same files, same behaviour (eval.benchmark --reuse matches its trials)
    meta["supersedes"] = [*meta.get("supersedes", []), before]
    write_sealed_json(os.path.join(policy_dir, "policy.json"), meta, indent=2)
    read_policy_json(policy_dir)  # reads back sealed
    return clock


def main(argv=None) -> int:
    """``python -m rl.policy_meta add-clock DIR [DIR ...] [--library FILE]`` (exit 0, 2 bad input)."""
    p = Parser(prog="python -m rl.policy_meta", description="Edit an exported policy's policy.json.")
    sub = p.add_subparsers(dest="cmd", required=True)
    a_ = sub.add_parser("add-clock", help="store the gait clock's frequency table in policy.json and seal it")
    a_.add_argument("policy", nargs="+", help="exported policy directories (or training runs' directories)")
    a_.add_argument(
        "--library",
        default=None,
        help="gait library (default: the one policy.json records, or "
        "the robot's bundled library when its sha256 is the recorded one)",
    )
    a_.add_argument("--robot", default=None, help="robot directory for the bundled library (default robots/humanoid23)")
    a = p.parse_args(argv)
    for d in a.policy:
        d = policy_dir_of(d)
        try:
            clock = add_clock(d, a.library, a.robot)
        except (PolicyError, ValueError, OSError) as exc:
            print(f"python -m rl.policy_meta: error: {str(exc).splitlines()[0]}", file=sys.stderr)
            return 2
        size = (
            f"{len(clock['grid_vx'])}x{len(clock['grid_vy'])} table"
            if clock["kind"] == "bilinear"
            else f"{clock['frequency']:g} Hz"
        )
        print(f"{d}: clock {clock['kind']} ({size}); policy.json sealed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

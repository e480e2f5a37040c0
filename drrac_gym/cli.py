"""The ``drrac-gym`` command: ``list`` and ``reproduce``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _list(args: argparse.Namespace) -> int:
    from drrac_gym.envs import ENV_SPECS
    from drrac_gym.envs.arm_env import CONTROLLERS

    print("environments:")
    for env_id in ENV_SPECS:
        print(f"  {env_id}")
    print("controllers:")
    for name in CONTROLLERS:
        print(f"  {name}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from tabulate import tabulate

    from drrac_gym.reproduce import claims_table, two_link_claims, write_claims

    duration = 1.0 if args.quick else None
    claims, summary = two_link_claims(duration)
    print("two-link, tip (0, 0.5) -> target (0, 1.2) outside the workspace (Figs. 3/4):")
    print(tabulate([(c, *v.values()) for c, v in summary.items()],
                   headers=("controller", *next(iter(summary.values())).keys()), floatfmt=".4g"))
    print()
    print(claims_table(claims))
    write_claims(claims, args.out)
    print(f"\nwrote {args.out}/claims.md and claims.json")
    return 0 if all(c.passed for c in claims) else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="drrac-gym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the environments and controllers").set_defaults(run=_list)
    rep = sub.add_parser("reproduce", help="re-run the paper's scenarios and check its claims")
    rep.add_argument("--out", default="out/reproduce", help="output directory")
    rep.add_argument("--quick", action="store_true", help="shorter runs (for tests)")
    rep.set_defaults(run=_reproduce)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())

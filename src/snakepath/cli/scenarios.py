"""``snakepath scenarios``: list the scenarios shipped with the package, or print one."""

from __future__ import annotations

import tomllib


def cmd_scenarios(args) -> int:
    from .. import scenarios

    if args.name is not None:
        print(scenarios.text(args.name), end="")
        return 0
    names = scenarios.names()
    width = max(map(len, names))
    for name in names:  # read, not validated (`snakepath run --check NAME` validates one)
        table = tomllib.loads(scenarios.text(name))
        print(f"{name:<{width}}  {table.get('description') or table.get('name', 'paper')}")
    print("\nrun one with `snakepath run NAME`; copy one with `snakepath scenarios NAME > my.toml`")
    return 0


def add_subcommands(sub) -> None:
    """Register ``scenarios``."""
    p = sub.add_parser("scenarios", help="list the shipped scenarios (or print one as TOML)")
    p.add_argument("name", nargs="?", metavar="NAME", help="print this scenario's TOML")
    p.set_defaults(func=cmd_scenarios)

"""``snakepath compare``: every controller on one scenario (:func:`snakepath.comparison.run_comparison`)."""

from __future__ import annotations

import json
import math

from ..comparison.compare import CONTROLLERS


def add_subcommands(subparsers) -> None:
    p = subparsers.add_parser(
        "compare", help="run every controller on the same scenario; write compare.md and compare.png"
    )
    p.add_argument(
        "scenario", nargs="?", metavar="SCENARIO.toml", help="scenario file (default: the paper's)"
    )
    p.add_argument("--out", default="out", help="output folder, replaced as a whole (default: out)")
    p.add_argument(
        "--force", action="store_true",
        help="write into a folder that holds files snakepath did not write (they are kept)",
    )  # fmt: skip
    p.add_argument("--t-final", type=float, default=None, help="override simulation.t_final, s")
    p.add_argument(
        "--offsets", type=float, nargs="+", default=None, metavar="M",
        help="initial cross-track offsets, m (default: the scenario's initial state)",
    )  # fmt: skip
    p.add_argument(
        "--headings", type=float, nargs="+", default=None, metavar="RAD",
        help="initial headings relative to the path, rad (default: the scenario's)",
    )  # fmt: skip
    p.add_argument(
        "--controllers", nargs="+", default=list(CONTROLLERS), choices=CONTROLLERS, metavar="NAME",
        help=f"which controllers (default: all of {', '.join(CONTROLLERS)})",
    )  # fmt: skip
    p.add_argument("--workers", type=int, default=2, help="parallel processes (default: 2)")
    p.add_argument("--json", action="store_true", help="print the table as a JSON list of objects")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_compare)


def cmd_compare(args) -> int:
    import matplotlib.pyplot as plt

    from ..comparison.compare import figure, markdown_table, run_comparison
    from .common import OutputFolder, UserError, load_scenario, with_t_final

    if args.workers < 1:
        raise UserError(f"--workers must be >= 1 (got {args.workers})")
    for name, values in (("--offsets", args.offsets), ("--headings", args.headings)):
        if values and not all(math.isfinite(v) for v in values):
            raise UserError(f"{name} must be finite numbers (got {values})")
    scenario = with_t_final(load_scenario(args.scenario), args.t_final)
    folder = OutputFolder(args.out, command="compare", force=args.force)  # refuses before running
    rows, traces = run_comparison(
        scenario,
        controllers=tuple(dict.fromkeys(args.controllers)),
        offsets=args.offsets,
        headings=args.headings,
        workers=args.workers,
        progress=not (args.quiet or args.json),
    )
    table = markdown_table(rows)
    failures = [f"- `{r['controller']}` from offset {r['initial_offset_m']:g} m: {r['error']}"
                for r in rows if r["status"] == "error"]  # fmt: skip
    failed = ("\n\nFailed runs:\n\n" + "\n".join(failures)) if failures else ""
    title = f"# Controllers compared on scenario `{scenario.name}` ({scenario.simulation.t_final:g} s)"
    with folder as tmp:
        (tmp / "compare.md").write_text(f"{title}\n\n{table}{failed}\n")
        (tmp / "compare.json").write_text(json.dumps(rows, indent=2) + "\n")
        fig = figure(rows, traces, scenario)
        fig.savefig(tmp / "compare.png", dpi=120)
        plt.close(fig)
    out = folder.target
    if args.json:
        print(json.dumps(rows))
    else:
        print(table + failed)
        print(f"wrote {out / 'compare.md'}, {out / 'compare.json'}, {out / 'compare.png'}")
    return 0 if all(r["status"] == "completed" for r in rows) else 1

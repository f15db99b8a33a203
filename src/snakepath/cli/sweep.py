"""``snakepath sweep``: a grid of scenario variations run by :func:`snakepath.sweep.simulate_many`.

    snakepath sweep [SCENARIO.toml] --set controller.look_ahead=1,2,3 --set gait.amplitude=0.4,0.6 \\
        --out DIR [--workers N] [--dask tcp://scheduler:8786] [--json]

Each ``--set FIELD=V1,V2,...`` names a scenario field by its dotted TOML path; the runs are the
Cartesian product. Writes ``sweep.csv`` (one row per run: the swept values, then every metric of
``snakepath run --json``) and ``sweep.json``; prints the table. A run that fails keeps its row,
with ``status = error`` and the reason.
"""

from __future__ import annotations

import csv
import itertools
import json
import sys

from ..scenario import Scenario, ScenarioError


def parse_assignment(text: str) -> tuple[str, list]:
    """``"gait.amplitude=0.4,0.6"`` -> ``("gait.amplitude", [0.4, 0.6])`` (numbers, booleans or strings)."""
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected FIELD=VALUE[,VALUE...]")
    field, values = text.split("=", 1)
    field = field.strip()
    if not field or not values.strip():
        raise ScenarioError(f"--set {text!r}: expected FIELD=VALUE[,VALUE...]")
    return field, [_value(v.strip()) for v in values.split(",")]


def _value(text: str):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def variants(base: Scenario, assignments: list[tuple[str, list]]) -> list[tuple[dict, Scenario]]:
    """Every combination of the assigned values applied to ``base`` (validated)."""
    fields = [f for f, _ in assignments]
    out = []
    for combo in itertools.product(*(vals for _, vals in assignments)):
        data = base.to_dict()
        for field, value in zip(fields, combo, strict=True):
            _assign(data, field, value)
        setting = dict(zip(fields, combo, strict=True))
        data["name"] = f"{base.name}[" + ", ".join(f"{k}={v}" for k, v in setting.items()) + "]"
        out.append((setting, Scenario.from_dict(data, source=f"--set {setting}")))
    return out


def _assign(data: dict, field: str, value) -> None:
    keys = field.split(".")
    node = data
    for key in keys[:-1]:
        child = node.get(key)
        if child is None:
            child = node[key] = {}
        if not isinstance(child, dict):
            raise ScenarioError(f"--set {field}: {key!r} is a value, not a section")
        node = child
    node[keys[-1]] = value


def cmd_sweep(args) -> int:
    from ..comparison.compare import format_cell
    from ..sweep import simulate_many
    from .common import UserError, load_scenario, out_dir

    if not args.set:
        raise UserError("nothing to sweep: give at least one --set FIELD=V1,V2,...")
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be >= 1 (got {args.workers})")
    base = load_scenario(args.scenario)
    runs = variants(base, [parse_assignment(a) for a in args.set])
    out = out_dir(args.out)
    client = None
    if args.dask:
        try:
            from dask.distributed import Client
        except ImportError:
            raise UserError("--dask needs the dask extra: pip install -e '.[dask]'") from None
        client = Client(args.dask)
    results = simulate_many(
        [sc for _, sc in runs], workers=args.workers, client=client, progress=not args.quiet
    )
    rows = [{**setting, **result.metrics()} for (setting, _), result in zip(runs, results, strict=True)]
    columns = list(dict.fromkeys(k for row in rows for k in row))
    with (out / "sweep.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        # a list (per-segment metrics) is one cell holding its JSON, e.g. [0.14, null]
        writer.writerows({k: json.dumps(v) if isinstance(v, list) else v for k, v in r.items()} for r in rows)
    (out / "sweep.json").write_text(json.dumps(rows, indent=2) + "\n")
    if args.json:
        print(json.dumps(rows))
    else:
        shown = [c for c in columns if c in {f for f, _ in map(parse_assignment, args.set)}] + [
            "converged_at_s", "cross_track_rms_after_convergence_m", "first_entry_s",
            "cross_track_rms_after_first_entry_m", "cross_track_max_after_first_entry_m",
            "cross_track_max_per_segment_m", "mean_forward_speed_mps", "peak_torque_Nm", "status",
        ]  # fmt: skip
        print("| " + " | ".join(shown) + " |")
        print("|" + "---|" * len(shown))
        for row in rows:
            print("| " + " | ".join(format_cell(row.get(c)) for c in shown) + " |")
        print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.json'} ({len(rows)} runs)")
    failed = [row for row in rows if row.get("status") != "completed"]
    if failed:
        print(f"{len(failed)} of {len(rows)} runs did not complete", file=sys.stderr)
    return 0 if not failed else 1


def add_subcommands(sub) -> None:
    p = sub.add_parser("sweep", help="run a grid of scenario variations (local processes or Dask)")
    p.add_argument(
        "scenario", nargs="?", metavar="SCENARIO.toml", help="base scenario (default: the paper's)"
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="FIELD=V1,V2",
        help="a dotted scenario field and its values (repeatable)",
    )
    p.add_argument("--out", default="out/sweep", help="output folder (default: out/sweep)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: usable cores)")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="run on this Dask scheduler instead")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)

"""docs/conditions.md's table from the batches of examples/conditions.yaml.

    python examples/conditions_table.py off=cond_off comms=cond_comms fail=cond_fail

Each argument is ``label=batch folder``; prints one markdown row per condition and strategy.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path
from statistics import mean


def _mean(rows: list[dict], key: str) -> str:
    values = [float(r[key]) for r in rows if r.get(key) not in (None, "")]
    return f"{mean(values):.1f}" if values else "-"


def _per_robot_mean(rows: list[dict], suffix: str) -> str:
    values = [float(v) for r in rows for k, v in r.items() if k.endswith(suffix) and v not in (None, "")]
    return f"{mean(values):.1f}" if values else "-"


def main(args: list[str]) -> None:
    print("| condition | strategy | explored | time to 95 % [s] | team distance [m] | robots failed "
          "| messages | MB sent | out of contact per robot [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for arg in args:
        label, _, folder = arg.partition("=")
        with open(Path(folder) / "results.csv", newline="") as f:
            records = list(csv.DictReader(f))
        for strategy in dict.fromkeys(r["strategy"] for r in records):
            rows = [r for r in records if r["strategy"] == strategy]
            done = sum(r["complete"] == "True" for r in rows)
            mb = [float(r["comms_bytes"]) / 1e6 for r in rows if r.get("comms_bytes") not in (None, "")]
            print(f"| {label} | {strategy} | {done}/{len(rows)} | {_mean(rows, 'exploration_time_s')} "
                  f"| {_mean(rows, 'total_distance_m')} | {_mean(rows, 'robots_failed')} "
                  f"| {_mean(rows, 'comms_messages')} | {f'{mean(mb):.1f}' if mb else '-'} "
                  f"| {_per_robot_mean(rows, '_out_of_contact_s')} |")


if __name__ == "__main__":
    main(sys.argv[1:])

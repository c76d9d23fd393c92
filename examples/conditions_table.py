"""docs/conditions.md's table and figure from the batches of examples/conditions.yaml.

    python examples/conditions_table.py off=cond_off comms=cond_comms fail=cond_fail \
        [--figure conditions.png]

Each argument is ``label=batch folder``; prints one markdown row per condition and strategy.
``--figure FILE`` also draws each strategy's time to 95 % per condition (each run a dot, the mean
a bar; a run that did not reach 95 % is drawn at its stop time, hollow, above the bars).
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


def draw(batches: list[tuple[str, list[dict]]], out: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    strategies = list(dict.fromkeys(r["strategy"] for _, records in batches for r in records))
    figure = Figure(figsize=(6.4, 3.4))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    width = 0.8 / max(len(strategies), 1)
    for s, strategy in enumerate(strategies):
        for c, (_, records) in enumerate(batches):
            rows = [r for r in records if r["strategy"] == strategy]
            x = c + (s - (len(strategies) - 1) / 2) * width
            done = [float(r["exploration_time_s"]) for r in rows if r["complete"] == "True"]
            stopped = [float(r["sim_time_s"]) for r in rows if r["complete"] != "True"]
            if done:
                axes.bar(x, mean(done), width * 0.9, color=f"C{s}", alpha=0.5,
                         label=strategy if c == 0 else None)
            axes.plot([x] * len(done), done, "o", color=f"C{s}", markersize=4)
            axes.plot([x] * len(stopped), stopped, "o", mfc="none", color=f"C{s}", markersize=5)
    axes.set_xticks(range(len(batches)), [label for label, _ in batches])
    axes.set_ylabel("time to 95 % [s]")
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(out, dpi=110)


def main(args: list[str]) -> None:
    figure = None
    if "--figure" in args:
        at = args.index("--figure")
        figure = Path(args[at + 1])
        args = args[:at] + args[at + 2:]
    batches = []
    print("| condition | strategy | explored | time to 95 % [s] | team distance [m] | robots failed "
          "| messages | MB sent | out of contact per robot [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for arg in args:
        label, _, folder = arg.partition("=")
        with open(Path(folder) / "results.csv", newline="") as f:
            records = list(csv.DictReader(f))
        batches.append((label, records))
        for strategy in dict.fromkeys(r["strategy"] for r in records):
            rows = [r for r in records if r["strategy"] == strategy]
            done = sum(r["complete"] == "True" for r in rows)
            mb = [float(r["comms_bytes"]) / 1e6 for r in rows if r.get("comms_bytes") not in (None, "")]
            print(f"| {label} | {strategy} | {done}/{len(rows)} | {_mean(rows, 'exploration_time_s')} "
                  f"| {_mean(rows, 'total_distance_m')} | {_mean(rows, 'robots_failed')} "
                  f"| {_mean(rows, 'comms_messages')} | {f'{mean(mb):.1f}' if mb else '-'} "
                  f"| {_per_robot_mean(rows, '_out_of_contact_s')} |")
    if figure is not None:
        draw(batches, figure)


if __name__ == "__main__":
    main(sys.argv[1:])

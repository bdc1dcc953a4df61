"""Regret against the time budget per decision, from reconf-bench --suite --json.

Usage: build/venv/bin/python tools/suite_figure.py FIGURE.json OUT.png
"""
import json
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"standard": "#c0392b", "greedy": "#e67e22", "vanilla": "#7f8c8d",
          "previous": "#8e44ad", "defaults": "#2471a3"}


def budget_seconds(name):
    if name.endswith("ms"):
        return float(name[:-2]) / 1000.0
    if name.endswith("s"):
        return float(name[:-1])
    raise ValueError(name)


def main(path, out):
    with open(path) as f:
        rows = json.load(f)
    regrets = defaultdict(lambda: defaultdict(list))  # method -> budget -> regrets
    for r in rows:
        regrets[r["method"]][r["budget"]].append(r["regret"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for method, by_budget in regrets.items():
        color = COLORS.get(method, "black")
        if "-" in by_budget:  # a baseline: no budget, a horizontal line
            for ax, stat in zip(axes, (lambda v: sum(v) / len(v), max)):
                ax.axhline(max(stat(by_budget["-"]), 1e-4), color=color, ls="--", label=method)
            continue
        budgets = sorted(by_budget, key=budget_seconds)
        xs = [budget_seconds(b) for b in budgets]
        for ax, stat in zip(axes, (lambda v: sum(v) / len(v), max)):
            ax.plot(xs, [max(stat(by_budget[b]), 1e-4) for b in budgets], "o-", color=color,
                    label=method)
    problems = len({r["problem"] for r in rows})
    for ax, title in zip(axes, ("mean regret", "worst regret")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall-clock budget per decision (s)")
        ax.set_ylabel("summed risk above the reference")
        ax.set_title(f"{title} over {problems} problems (100 particles)")
        ax.axhline(0.005 if title.startswith("mean") else 0.02, color="black", lw=0.8, ls=":")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.text(0.01, 0.01, "regrets below 1e-4 (including 0) are drawn at 1e-4; dotted: the targets",
             fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

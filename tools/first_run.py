"""The PNG of tools/run: one true vehicle under the standard configuration and
under MCTSUP. Top: the configuration of every step; then the predicted risk per
step; then each unit's degradation (median and interquartile band of the
estimate), with the step where a true vehicle first fell short marked.

Usage: build/venv/bin/python tools/first_run.py STANDARD.csv MCTSUP.csv OUT.png
       TITLE STANDARD_LOST MCTSUP_LOST   (LOST: first short step, 0 = never)
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plots import MCTS_COLOR, STATES, STD_COLOR, read_rows, unit_states  # noqa: E402


def mark_lost(ax, runs):
    for _, label, color, lost in runs:
        if lost:
            ax.axvline(lost, color=color, linestyle=":", linewidth=1.5)


def configuration_panel(ax, runs):
    names = []
    for rows, _, _, _ in runs:
        for r in rows:
            if r["configuration"] not in names:
                names.append(r["configuration"])
    names.sort(key=lambda n: (n.count("+"), n))
    for k, (rows, label, color, lost) in enumerate(runs):
        steps = [int(r["step"]) for r in rows]
        y = [names.index(r["configuration"]) + (k - 0.5) * 0.15 for r in rows]
        ax.step(steps, y, where="mid", color=color, marker="o", markersize=4,
                label=label + ("" if not lost else ", true vehicle short on step %d" % lost))
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=8)
    ax.set_title("configuration applied at each step")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    mark_lost(ax, runs)


def risk_panel(ax, runs):
    width = 0.4
    for k, (rows, label, color, _) in enumerate(runs):
        steps = [int(r["step"]) + (k - 0.5) * width for r in rows]
        risk = [float(r["risk"]) for r in rows]
        ax.bar(steps, risk, width, color=color, label="%s: summed %.2f" % (label, sum(risk)))
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("risk")
    ax.set_title("predicted risk per step (fraction of the estimate's particles short)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, axis="y", alpha=0.3)
    mark_lost(ax, runs)


def unit_panel(ax, runs, prefix, unit, state):
    title, ylabel, log, limit, limit_label = STATES[state]
    for rows, label, color, _ in runs:
        steps = [int(r["step"]) for r in rows]
        q25 = [float(r[prefix + "_q25"]) for r in rows]
        q50 = [float(r[prefix + "_q50"]) for r in rows]
        q75 = [float(r[prefix + "_q75"]) for r in rows]
        ax.fill_between(steps, q25, q75, color=color, alpha=0.25, linewidth=0)
        ax.plot(steps, q50, color=color, marker="o", markersize=3, label=label)
    if log:
        ax.set_yscale("log")
    ax.axhline(limit, color="black", linestyle="--", linewidth=1, label=limit_label)
    ax.set_title("%s %s (median, IQR)" % (unit, title))
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, alpha=0.3)
    mark_lost(ax, runs)


def main():
    if len(sys.argv) != 7:
        raise SystemExit(__doc__)
    std_csv, mcts_csv, out, title = sys.argv[1:5]
    lost = [int(v) for v in sys.argv[5:7]]
    runs = [(read_rows(std_csv), "standard", STD_COLOR, lost[0]),
            (read_rows(mcts_csv), "MCTSUP", MCTS_COLOR, lost[1])]
    panels = unit_states(runs[0][0])
    unit_rows = (len(panels) + 1) // 2
    fig = plt.figure(figsize=(12, 3.2 * (2 + unit_rows)))
    grid = fig.add_gridspec(2 + unit_rows, 2)
    configuration_panel(fig.add_subplot(grid[0, :]), runs)
    risk_panel(fig.add_subplot(grid[1, :]), runs)
    for k, (prefix, unit, state) in enumerate(panels):
        ax = fig.add_subplot(grid[2 + k // 2, k % 2])
        unit_panel(ax, runs, prefix, unit, state)
        ax.set_xlabel("mission step (day)")
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(out, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()

"""Figures of docs/results.md from the CSVs of tools/evaluate and tools/figures_data.

Usage: build/venv/bin/python tools/plots.py RESULTS_DIR FIGURES_DIR
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STD_COLOR = "#c0392b"
MCTS_COLOR = "#2471a3"


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def degradation_figure(std, mcts, out):
    """Quartiles of the four degradations per step (the paper's Figs. 5, 6)."""
    panels = [
        ("l1", "Engine 1 boost leak", "leak area (m²)", False),
        ("l2", "Engine 2 boost leak", "leak area (m²)", False),
        ("e1", "Motor 1 eccentricity", "eccentricity (–)", True),
        ("e2", "Motor 2 eccentricity", "eccentricity (–)", True),
    ]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for ax, (key, title, ylabel, log) in zip(axes.flat, panels):
        for rows, label, color in ((std, "standard (E12, M12)", STD_COLOR), (mcts, "MCTSUP", MCTS_COLOR)):
            steps = [int(r["step"]) for r in rows]
            q25 = [float(r[key + "_q25"]) for r in rows]
            q50 = [float(r[key + "_q50"]) for r in rows]
            q75 = [float(r[key + "_q75"]) for r in rows]
            ax.fill_between(steps, q25, q75, color=color, alpha=0.25, linewidth=0)
            ax.plot(steps, q50, color=color, marker="o", markersize=3, label=label + " (median, IQR)")
        if log:
            ax.set_yscale("log")
            ax.axhline(10.0, color="black", linestyle="--", linewidth=1, label="failure (e = 10)")
        else:
            ax.axhline(0.01, color="black", linestyle="--", linewidth=1, label="A_L,max")
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("mission step (day)")
    axes[0][0].legend(loc="upper left", fontsize=8)
    axes[1][0].legend(loc="lower right", fontsize=8)
    fig.suptitle("Degradation quartiles, 100 particles, no monitor, seed 1")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def risk_figure(std, mcts, out):
    fig, ax = plt.subplots(figsize=(9, 4.5))
    steps = [int(r["step"]) for r in std]
    width = 0.4
    ax.bar([s - width / 2 for s in steps], [float(r["risk"]) for r in std], width, color=STD_COLOR,
           label="standard (E12, M12): summed %.2f" % sum(float(r["risk"]) for r in std))
    ax.bar([s + width / 2 for s in steps], [float(r["risk"]) for r in mcts], width, color=MCTS_COLOR,
           label="MCTSUP: summed %.2f" % sum(float(r["risk"]) for r in mcts))
    ax.set_xlabel("mission step (day)")
    ax.set_ylabel("risk (fraction of particles short)")
    ax.set_xticks(steps)
    ax.set_ylim(0, 1)
    ax.set_title("Predicted risk per step, 100 particles, no monitor, seed 1")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def wilson(k, n, z=1.959963984540054):
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2) / (1 + z2n)
    half = z * math.sqrt(p * (1 - p) / n + z2n / (4 * n)) / (1 + z2n)
    return centre - half, centre + half


def success_figure(evaluation, out):
    count = defaultdict(int)
    ok = defaultdict(int)
    order = []
    for r in evaluation:
        p = r["policy"]
        if p not in count:
            order.append(p)
        count[p] += 1
        ok[p] += int(r["success"])
    rates = [ok[p] / count[p] for p in order]
    intervals = [wilson(ok[p], count[p]) for p in order]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colors = {"standard": STD_COLOR, "greedy": "#7f8c8d", "mctsup": MCTS_COLOR}
    bars = ax.bar(order, rates, color=[colors.get(p, "grey") for p in order],
                  yerr=[[r - lo for r, (lo, _) in zip(rates, intervals)],
                        [hi - r for r, (_, hi) in zip(rates, intervals)]],
                  capsize=8)
    for bar, rate, (lo, hi) in zip(bars, rates, intervals):
        ax.text(bar.get_x() + bar.get_width() / 2, hi + 0.02, "%.1f%%\n[%.1f, %.1f]" % (100 * rate, 100 * lo, 100 * hi),
                ha="center", va="bottom", fontsize=9)
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("mission success rate (true vehicle never short)")
    ax.set_xlabel("policy")
    ax.set_title("Mission success over %d vehicles, 95%% Wilson intervals" % count[order[0]])
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def quality_figure(quality, standard_risk, out):
    by_it = defaultdict(list)
    secs = defaultdict(list)
    for r in quality:
        by_it[int(r["iterations"])].append(float(r["summed_risk"]))
        secs[int(r["iterations"])].append(float(r["decisions_s"]))
    its = sorted(by_it)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for it in its:
        ax.scatter([it] * len(by_it[it]), by_it[it], color=MCTS_COLOR, alpha=0.5, s=20)
    ax.plot(its, [sum(v) / len(v) for v in (by_it[i] for i in its)], color=MCTS_COLOR, marker="o",
            label="MCTSUP, mean of seeds 1-3 (dots: each seed)")
    ax.axhline(standard_risk, color=STD_COLOR, linestyle="--",
               label="standard configuration, seed 1 (%.2f)" % standard_risk)
    ax.set_xscale("log")
    ax.set_xlabel("MCTS iterations per decision")
    ax.set_ylabel("summed predicted risk over the mission")
    ax.set_title("Plan quality against iterations")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax2.plot(its, [sum(v) / len(v) for v in (secs[i] for i in its)], color=MCTS_COLOR, marker="o")
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("MCTS iterations per decision")
    ax2.set_ylabel("planning time for the whole mission (s)")
    ax2.set_title("Cost (this project's 2-core machine)")
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    results, figures = sys.argv[1], sys.argv[2]
    std = read_rows(results + "/standard.csv")
    mcts = read_rows(results + "/mctsup.csv")
    degradation_figure(std, mcts, figures + "/degradation_quartiles.png")
    risk_figure(std, mcts, figures + "/risk_per_step.png")
    success_figure(read_rows(results + "/eval.csv"), figures + "/success_rates.png")
    quality_figure(read_rows(results + "/quality.csv"), sum(float(r["risk"]) for r in std),
                   figures + "/quality_vs_iterations.png")


if __name__ == "__main__":
    main()

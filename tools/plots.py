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
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


# How each kind of unit state is drawn: (title, axis label, log scale, failure
# line, its label). The failure lines are the reference scenario's.
STATES = {
    "leak_area_m2": ("boost leak", "leak area (m²)", False, 0.01, "A_L,max"),
    "eccentricity": ("eccentricity", "eccentricity (–)", True, 10.0, "failure (e = 10)"),
}


def unit_states(rows):
    """(column prefix, unit, state) of every unit in the CSV, in column order:
    E1_leak_area_m2_q25 ... gives ("E1_leak_area_m2", "E1", "leak_area_m2")."""
    found = []
    for column in rows[0]:
        if not column.endswith("_q25"):
            continue
        prefix = column[: -len("_q25")]
        for state in STATES:
            if prefix.endswith("_" + state):
                found.append((prefix, prefix[: -len(state) - 1], state))
                break
        else:
            raise SystemExit("plots.py: unknown unit state in column %s" % column)
    if not found:
        raise SystemExit("plots.py: no per-unit quartile columns (..._q25) in the step CSV")
    return found


def configuration_name(rows):
    """The configuration of a run that keeps one (the standard policy's)."""
    names = {r["configuration"] for r in rows}
    return names.pop() if len(names) == 1 else "varies"


def degradation_figure(std, mcts, out):
    """Quartiles of every unit's degradation per step (the paper's Figs. 5, 6)."""
    panels = unit_states(std)
    cols = 2
    rows_n = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, figsize=(11, 3.75 * rows_n), sharex=True, squeeze=False)
    std_label = "standard (%s)" % configuration_name(std)
    legend_done = set()
    for ax, (prefix, unit, state) in zip(axes.flat, panels):
        title, ylabel, log, limit, limit_label = STATES[state]
        for rows, label, color in ((std, std_label, STD_COLOR), (mcts, "MCTSUP", MCTS_COLOR)):
            steps = [int(r["step"]) for r in rows]
            q25 = [float(r[prefix + "_q25"]) for r in rows]
            q50 = [float(r[prefix + "_q50"]) for r in rows]
            q75 = [float(r[prefix + "_q75"]) for r in rows]
            ax.fill_between(steps, q25, q75, color=color, alpha=0.25, linewidth=0)
            ax.plot(steps, q50, color=color, marker="o", markersize=3, label=label + " (median, IQR)")
        if log:
            ax.set_yscale("log")
        ax.axhline(limit, color="black", linestyle="--", linewidth=1, label=limit_label)
        if state not in legend_done:
            ax.legend(loc="lower right" if log else "upper left", fontsize=8)
            legend_done.add(state)
        ax.set_title("%s %s" % (unit, title))
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for c in range(cols):  # the lowest panel of each column gets the step axis
        shown = [axes[r][c] for r in range(rows_n) if r * cols + c < len(panels)]
        if shown:
            shown[-1].xaxis.set_tick_params(labelbottom=True)
            shown[-1].set_xlabel("mission step (day)")
    fig.suptitle("Degradation quartiles, 100 particles, no monitor, seed 1")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def risk_figure(std, mcts, out):
    fig, ax = plt.subplots(figsize=(9, 4.5))
    steps = [int(r["step"]) for r in std]
    width = 0.4
    ax.bar([s - width / 2 for s in steps], [float(r["risk"]) for r in std], width, color=STD_COLOR,
           label="standard (%s): summed %.2f" % (configuration_name(std), sum(float(r["risk"]) for r in std)))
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

"""Draw one explained decision: the block that reconf-sim --explain STEP prints
after the mission (an "explain step" line, a column header, one row per
alternative with the chosen one marked "*").

Usage: build/venv/bin/python tools/explain_figure.py RUN.txt OUT.png
"""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CHOSEN = "#2471a3"
OTHER = "#95a5a6"


def read_explanation(path):
    """(header line, rows of (chosen, name, visits, value, risk, exact))."""
    header, rows, inside = None, [], False
    with open(path) as f:
        for line in f:
            if line.startswith("explain step"):
                header = line.strip()
                continue
            if header and line.startswith("chosen configuration"):
                inside = True
                continue
            if inside:
                fields = line.split()
                if len(fields) not in (7, 8):
                    break
                chosen = fields[0] == "*"
                name, visits, value, risk, _success, _loss, exact = fields[1:] if chosen else fields
                rows.append((chosen, name, int(visits), float(value), float(risk), exact == "exact"))
    if not rows:
        raise SystemExit("explain_figure.py: no explanation block in %s" % path)
    return header, rows


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    header, rows = read_explanation(sys.argv[1])
    step = re.match(r"explain step (\d+):", header).group(1)
    iterations = re.search(r"(\d+) iterations", header).group(1)
    names = [r[1] for r in rows]
    colors = [CHOSEN if r[0] else OTHER for r in rows]
    hatches = ["" if r[5] else "//" for r in rows]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True)
    y = range(len(rows))
    bars = ax.barh(y, [r[4] for r in rows], color=colors, edgecolor="black", linewidth=0.5)
    for bar, hatch, r in zip(bars, hatches, rows):
        bar.set_hatch(hatch)
        ax.text(bar.get_width() + 0.02, bar.get_y() + bar.get_height() / 2,
                "%.2f%s" % (r[4], "  chosen" if r[0] else ""), va="center", fontsize=8)
    ax.set_yticks(list(y))
    ax.set_yticklabels(names)
    ax.invert_yaxis()
    ax.set_xlabel("summed risk of the best continuation, all particles")
    ax.set_title("continuation risk (hatched: estimated during the search)", fontsize=10)
    ax.set_xlim(0, max(r[4] for r in rows) * 1.25 + 0.05)
    ax.grid(True, axis="x", alpha=0.3)
    bars = ax2.barh(y, [r[2] for r in rows], color=colors, edgecolor="black", linewidth=0.5)
    for bar, r in zip(bars, rows):
        ax2.text(bar.get_width() * 1.15, bar.get_y() + bar.get_height() / 2,
                 "value %.3f" % r[3], va="center", fontsize=8)
    ax2.set_xscale("log")
    ax2.set_xlim(0.8, max(r[2] for r in rows) * 20)
    ax2.set_xlabel("visits (log scale); value = mean return of those iterations")
    ax2.set_title("the search's effort per alternative (%s iterations)" % iterations, fontsize=10)
    ax2.grid(True, axis="x", alpha=0.3)
    fig.suptitle("Why step %s's configuration: reconf-sim --policy mctsup --monitor none "
                 "--seed 1 --explain %s" % (step, step))
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(sys.argv[2], dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Histogram PNG per task from DIR/wcet-histograms.json (written by wcet_report).

usage: plot_wcet.py DIR
"""
import json
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    with open(out + "/wcet-histograms.json") as f:
        data = json.load(f)
    for t in data["tasks"]:
        counts = t["counts"]
        edges = t["edges_us"]
        widths = [b - a for a, b in zip(edges, edges[1:])]
        fig, ax = plt.subplots(figsize=(7, 3.6))
        ax.bar(edges[:-1], counts, width=widths, align="edge", color="#4a7ab5", edgecolor="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("run time [us] (log scale)")
        ax.set_ylabel("runs")
        for x, label, style in ((t["median_us"], "median", "--"), (t["p999_us"], "p99.9", ":"),
                                (t["max_us"], "max", "-")):
            ax.axvline(x, color="black", linestyle=style, linewidth=1)
            ax.annotate(label, (x, 1), rotation=90, va="bottom", ha="right", fontsize=8)
        title = "%s: budget %d us, max %.1f us, pWCET(1e-9) %.1f us" % (
            t["name"], t["budget_us"], t["max_us"], t["pwcet_us"])
        if edges[0] <= t["budget_us"] <= edges[-1] * 1.05:
            ax.axvline(t["budget_us"], color="red", linewidth=1)
            ax.annotate("budget", (t["budget_us"], 1), rotation=90, va="bottom", ha="right", fontsize=8,
                        color="red")
        ax.set_title(title, fontsize=9)
        fig.tight_layout()
        name = re.sub(r"[^A-Za-z0-9_]", "_", t["name"])
        fig.savefig("%s/hist-%s.png" % (out, name), dpi=100)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())

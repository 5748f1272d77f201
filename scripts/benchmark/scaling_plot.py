#!/usr/bin/env python3
"""Draws scaling_report.py's results.tsv as a PNG: SfM CPU time after SIFT (user + sys: the measure a
shared machine leaves comparable) against the number of images,
ours and COLMAP 3.8 (log-log; extrapolated COLMAP points dashed and hollow), and below it the ratio.
Needs Debian's python3-matplotlib. Usage: scaling_plot.py RESULTS_TSV OUT_PNG
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
    series = {}
    for r in rows:
        series.setdefault(r["column"], []).append((int(r["n"]), float(r["total_cpu"]), r["extrapolated"] == "1"))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1.4]})
    styles = {"ours": ("tab:blue", "ours: fv_mst_matcher + first_order_mapper"),
              "colmap": ("tab:red", "COLMAP 3.8: exhaustive_matcher + mapper")}
    for name, points in series.items():
        points.sort()
        color, label = styles.get(name, ("gray", name))
        measured = [p for p in points if not p[2]]
        top.plot([p[0] for p in measured], [p[1] for p in measured], "o-", color=color, label=label)
        extrapolated = [p for p in points if p[2]]
        if extrapolated:
            joined = measured[-1:] + extrapolated
            top.plot([p[0] for p in joined], [p[1] for p in joined], "--", color=color)
            top.plot([p[0] for p in extrapolated], [p[1] for p in extrapolated], "o", mfc="white", color=color,
                     label="COLMAP, extrapolated" if name == "colmap" else None)
    top.set_xscale("log")
    top.set_yscale("log")
    top.set_ylabel("SfM after SIFT, CPU s (user + sys)")
    top.grid(True, which="both", alpha=0.3)
    top.legend(loc="upper left", fontsize=8)
    top.set_title("Time against image count (generated survey scene, 640x480, 2-core VM)", fontsize=10)
    ours = {p[0]: p[1] for p in series.get("ours", [])}
    ratio = [(n, t / ours[n], e) for n, t, e in series.get("colmap", []) if n in ours]
    ratio.sort()
    bottom.plot([r[0] for r in ratio], [r[1] for r in ratio], "k-")
    for n, value, e in ratio:
        bottom.plot([n], [value], "o", color="k", mfc="white" if e else "k")
        bottom.annotate("%.1fx" % value, (n, value), textcoords="offset points", xytext=(4, 4), fontsize=8)
    bottom.set_xscale("log")
    bottom.set_ylabel("COLMAP / ours, CPU")
    bottom.set_xlabel("images N")
    ns = sorted({int(r["n"]) for r in rows})
    bottom.set_xticks(ns)
    bottom.set_xticklabels([str(n) for n in ns])
    bottom.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print("wrote " + sys.argv[2])


if __name__ == "__main__":
    main()

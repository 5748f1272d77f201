#!/usr/bin/env python3
"""Tabulates scaling_benchmark.sh's runs: OUT_DIR/results.tsv (one row per N and column) and
OUT_DIR/table.md (the docs/benchmarks.md table).

Times are "SfM after SIFT": the matcher plus the mapper of each column. Where COLMAP did not run
at an N (above COLMAP_MAX_N), its times are extrapolated from the largest measured N, marked "ext.":
exhaustive matching by its pair count N(N-1)/2 (it matches every pair), the mapper by the power law
through the two largest measured N (its growth there; one measured N: linear).
Usage: scaling_report.py OUT_DIR
"""
import glob
import json
import math
import os
import re
import sqlite3
import sys


def stages(path):
    rows = {}
    if os.path.exists(path):
        for line in open(path):
            f = line.split()  # common.sh's timed: STAGE wall cpu load_before load_after start peak_kib
            rows[f[0]] = {"wall": float(f[1]), "cpu": float(f[2]), "peak_mib": int(f[6]) / 1024.0,
                          "load": "%s-%s" % (f[3], f[4])}
    return rows


def pairs(db_path):
    if not os.path.exists(db_path):
        return None, None
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    matched = db.execute("SELECT COUNT(*) FROM matches WHERE rows > 0").fetchone()[0]
    verified = db.execute("SELECT COUNT(*) FROM two_view_geometries WHERE rows >= 15").fetchone()[0]
    return matched, verified


def column(scene_dir, name):
    ws = os.path.join(scene_dir, name)
    st = stages(os.path.join(ws, "stages.txt"))
    if "matcher" not in st or "mapper" not in st:
        return None
    poses = {}
    if os.path.exists(os.path.join(ws, "poses.json")):
        poses = json.load(open(os.path.join(ws, "poses.json")))
    matched, verified = pairs(os.path.join(ws, "database.db"))
    return {"matcher": st["matcher"], "mapper": st["mapper"], "poses": poses, "matched": matched,
            "verified": verified, "extrapolated": False}


def extrapolate(measured, n, scene_dir):
    """COLMAP's column at n from the measured ones (a dict n -> column). A matcher run stopped
    part-way at n (colmap/stages_partial.txt beside its database) scales by the pairs it matched."""
    ns = sorted(measured)
    n1 = ns[-1]
    m1 = measured[n1]
    out = {"extrapolated": True, "poses": {}, "matched": n * (n - 1) // 2, "verified": None, "partial": None}
    scale = n * (n - 1) / float(n1 * (n1 - 1))
    out["matcher"] = {k: m1["matcher"][k] * scale for k in ("wall", "cpu")}
    partial = stages(os.path.join(scene_dir, "colmap", "stages_partial.txt")).get("matcher")
    if partial:
        db = sqlite3.connect("file:%s?mode=ro" % os.path.join(scene_dir, "colmap", "database.db"), uri=True)
        done = db.execute("SELECT COUNT(*) FROM matches").fetchone()[0]  # every pair it finished, matched or not
        out["partial"] = {"pairs": done, "wall": partial["wall"], "cpu": partial["cpu"], "load": partial["load"]}
        out["matcher"] = {k: partial[k] * out["matched"] / float(done) for k in ("wall", "cpu")}
    if len(ns) >= 2:
        n0 = ns[-2]
        m0 = measured[n0]
        exps = {k: math.log(m1["mapper"][k] / m0["mapper"][k]) / math.log(n1 / float(n0)) for k in ("wall", "cpu")}
    else:
        exps = {"wall": 1.0, "cpu": 1.0}
    out["mapper"] = {k: m1["mapper"][k] * (n / float(n1)) ** exps[k] for k in ("wall", "cpu")}
    out["mapper_exponent"] = exps["wall"]
    return out


def our_stage_seconds(scene_dir):
    """Wall seconds of our stages from the logs: fv_mst_matcher's "time X: Ns" lines and
    first_order_mapper's "Stage X done in A s" lines."""
    out = {}
    log = os.path.join(scene_dir, "ours", "fv_mst_matcher.log")
    if os.path.exists(log):
        for line in open(log):
            # FormatDuration's forms: "12.2s", "1m17s", "1h02m".
            m = re.match(r"\s+time ([^:]+):\s+(?:(\d+)h)?(?:(\d+)m)?(?:([0-9.]+)s)?", line)
            if m and m.group(1) != "retrieval total" and any(m.group(k) for k in (2, 3, 4)):
                h, mi, se = (float(m.group(k) or 0) for k in (2, 3, 4))
                out["matcher: " + m.group(1)] = 3600 * h + 60 * mi + se
    log = os.path.join(scene_dir, "ours", "first_order_mapper.log")
    if os.path.exists(log):
        for line in open(log):
            m = re.search(r"Stage (.+) done in ([0-9.e+-]+) s", line)
            if m:
                key = "mapper: " + m.group(1)
                out[key] = out.get(key, 0.0) + float(m.group(2))
    return out


def fmt(v, digits=1):
    return "—" if v is None else ("%.*f" % (digits, v))


def main():
    out_dir = sys.argv[1]
    scenes = {}
    for d in glob.glob(os.path.join(out_dir, "grid*")):
        m = re.fullmatch(r"grid(\d+)", os.path.basename(d))
        if m:
            scenes[int(m.group(1))] = d
    ours, colmap = {}, {}
    for n, d in scenes.items():
        o = column(d, "ours")
        if o:
            ours[n] = o
        c = column(d, "colmap")
        if c:
            colmap[n] = c
    if not ours:
        sys.exit("scaling_report.py: no finished runs of ours in %s" % out_dir)
    measured = dict(colmap)
    for n in ours:
        if n not in colmap and measured:
            colmap[n] = extrapolate(measured, n, scenes[n])
    rows = []
    with open(os.path.join(out_dir, "results.tsv"), "w") as tsv:
        tsv.write("n\tcolumn\textrapolated\tmatcher_wall\tmatcher_cpu\tmapper_wall\tmapper_cpu\ttotal_wall\ttotal_cpu"
                  "\tpeak_mib\tpairs_matched\tpairs_verified\tregistered\tmedian_rotation_deg\tauc1\tauc3\tauc5"
                  "\tsift_wall\tsift_cpu\n")
        for n in sorted(ours):
            sift = stages(os.path.join(scenes[n], "stages.txt")).get("feature_extractor", {})
            for name, col in (("ours", ours.get(n)), ("colmap", colmap.get(n))):
                if col is None:
                    continue
                tw = col["matcher"]["wall"] + col["mapper"]["wall"]
                tc = col["matcher"]["cpu"] + col["mapper"]["cpu"]
                peak = None if col["extrapolated"] else max(col["matcher"]["peak_mib"], col["mapper"]["peak_mib"])
                p = col["poses"]
                vals = [n, name, int(col["extrapolated"]), col["matcher"]["wall"], col["matcher"]["cpu"],
                        col["mapper"]["wall"], col["mapper"]["cpu"], tw, tc, peak, col["matched"], col["verified"],
                        p.get("num_registered"), p.get("median_rotation_error_deg"), p.get("auc1"), p.get("auc3"),
                        p.get("auc5"), sift.get("wall"), sift.get("cpu")]
                tsv.write("\t".join("" if v is None else str(v) for v in vals) + "\n")
                rows.append(dict(zip(["n", "column", "ext", "mw", "mc", "pw", "pc", "tw", "tc", "peak", "matched",
                                      "verified", "reg", "rot", "auc1", "auc3", "auc5", "siftw", "siftc"], vals)))
    lines = ["| N | column | matching s (CPU s) | mapping s (CPU s) | SfM after SIFT s (CPU s) | s per image |"
             " ratio COLMAP / ours, wall (CPU) | pairs matched / verified | registered | median rot. error |"
             " AUC@1/3/5 | peak memory | SIFT s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        mark = " (ext.)" if r["ext"] else ""
        ratio = ""
        if r["column"] == "colmap":
            o = next(x for x in rows if x["n"] == r["n"] and x["column"] == "ours")
            ratio = "**%.1fx** (%.1fx)%s" % (r["tw"] / o["tw"], r["tc"] / o["tc"], mark)
        reg = "—" if r["reg"] is None else "%d/%d" % (r["reg"], r["n"])
        auc = "—" if r["auc1"] is None else "%.1f / %.1f / %.1f" % (r["auc1"], r["auc3"], r["auc5"])
        rot = "—" if r["rot"] is None else "%.3f°" % r["rot"]
        verified = "—" if r["verified"] is None else str(r["verified"])
        lines.append("| %d | %s%s | %s (%s) | %s (%s) | %s (%s) | %.2f | %s | %s / %s | %s | %s | %s | %s | %s |" % (
            r["n"], r["column"], mark, fmt(r["mw"]), fmt(r["mc"]), fmt(r["pw"]), fmt(r["pc"]), fmt(r["tw"]),
            fmt(r["tc"]), r["tw"] / r["n"], ratio, r["matched"], verified, reg, rot, auc,
            "—" if r["peak"] is None else "%.0f MiB" % r["peak"],
            "" if r["column"] == "colmap" else fmt(r["siftw"])))
    # Our stages per image, and their growth from the smallest to the largest N.
    per_stage = {n: our_stage_seconds(scenes[n]) for n in sorted(ours)}
    ns = sorted(per_stage)
    keys = []
    for n in ns:
        keys += [k for k in per_stage[n] if k not in keys]
    lines.append("")
    lines.append("| our stage | " + " | ".join("N = %d: s (ms/image)" % n for n in ns) +
                 " | ms/image, N = %d / N = %d |" % (ns[-1], ns[0]))
    lines.append("| --- |" + " --- |" * (len(ns) + 1))
    for k in keys:
        cells = []
        for n in ns:
            v = per_stage[n].get(k)
            cells.append("—" if v is None else "%.2f (%.1f)" % (v, 1000 * v / n))
        a, b = per_stage[ns[0]].get(k), per_stage[ns[-1]].get(k)
        growth = "%.2f" % ((b / ns[-1]) / (a / ns[0])) if a and b and a > 0.005 else "—"
        lines.append("| %s | %s | %s |" % (k, " | ".join(cells), growth))
    exps = [c.get("mapper_exponent") for c in colmap.values() if c.get("extrapolated")]
    if exps:
        lines.append("")
        lines.append("ext.: extrapolated from COLMAP's largest measured N (matching by N(N-1)/2 pairs, the mapper "
                     "by its measured growth, exponent %.2f)." % exps[0])
    for n in sorted(colmap):
        part = colmap[n].get("partial")
        if part:
            lines.append("At N = %d COLMAP's exhaustive_matcher was stopped after matching %d of %d pairs in %.0f s "
                         "wall, %.0f s CPU (load %s); its matching time above scales that run by the pairs." % (
                             n, part["pairs"], colmap[n]["matched"], part["wall"], part["cpu"], part["load"]))
    open(os.path.join(out_dir, "table.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

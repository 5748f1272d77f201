#!/usr/bin/env python3
"""Tables of the paper-parity benchmark (salient_gpu_prepare.sh's runs, gs_runs_device.sh's output).

Run folders are named SCENE__VARIANT__capCAP__sSEED. For every scene, cap and variant it prints the
held-out PSNR as the protocol evaluates it (at the fitted held-out poses when they were fitted,
else at the SfM poses), mean over seeds with the spread (max - min), the difference to vanilla at
the same scene and cap, the pose accuracy of the refined model against gt/ (AUC@1 input -> refined,
from poses_input.json / poses_refined.json), and the importance diagnostics of the last pass.
Usage: salient_table.py OUT_DIR [OUT_DIR ...]   (folders holding the unpacked run folders)"""
import collections
import csv
import json
import os
import sys


def load(run_dir):
    mj = os.path.join(run_dir, "metrics.json")
    if not os.path.isfile(mj):
        return None
    m = json.load(open(mj))
    r = {"psnr": m.get("mean_psnr_pose_fit"), "psnr_sfm": m.get("mean_psnr"), "ssim": m.get("mean_ssim_pose_fit"),
         "gaussians": m.get("num_gaussians"), "train_s": m.get("train_seconds")}
    if r["psnr"] is None or r["psnr"] != r["psnr"]:  # no held-out fit: the SfM poses
        r["psnr"], r["ssim"] = m.get("mean_psnr"), m.get("mean_ssim")
    for key, f in (("auc_in", "poses_input.json"), ("auc_out", "poses_refined.json")):
        p = os.path.join(run_dir, f)
        if os.path.isfile(p):
            lines = [l for l in open(p) if l.startswith("{")]
            if lines:
                j = json.loads(lines[-1])
                r[key] = j.get("auc1")
                r[key + "_rot"] = j.get("median_rotation_error_deg")
    log = os.path.join(run_dir, "training_log.csv")
    if os.path.isfile(log):
        rows = [row for row in csv.DictReader(open(log)) if row.get("imp_iteration")]
        if rows:
            r["diag"] = rows[-1]
    return r


def main():
    runs = collections.defaultdict(list)
    for out in sys.argv[1:]:
        for name in sorted(os.listdir(out)):
            parts = name.split("__")
            if len(parts) != 4:
                continue
            r = load(os.path.join(out, name))
            if r is not None:
                runs[(parts[0], parts[2], parts[1])].append((parts[3], r))
    def mean(xs):
        xs = [x for x in xs if x is not None]
        return (sum(xs) / len(xs), max(xs) - min(xs), len(xs)) if xs else (None, None, 0)
    print("| scene | cap | variant | held-out PSNR (mean, spread, seeds) | vs vanilla | SSIM | Gaussians | train s | AUC@1 in -> out | last pass: s_imp p50/p90/p99, above tau, redundant, ESS birth/reloc/opacity, birth mass moved |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for (scene, cap, variant) in sorted(runs, key=lambda k: (k[0], k[1], k[2] != "full", k[2] != "vanilla", k[2])):
        rs = [r for _, r in runs[(scene, cap, variant)]]
        p, spread, n = mean([r["psnr"] for r in rs])
        v, _, _ = mean([r["psnr"] for _, r in runs.get((scene, cap, "vanilla"), [])])
        s, _, _ = mean([r["ssim"] for r in rs])
        g, _, _ = mean([r["gaussians"] for r in rs])
        t, _, _ = mean([r["train_s"] for r in rs])
        ai, _, _ = mean([r.get("auc_in") for r in rs])
        ao, _, _ = mean([r.get("auc_out") for r in rs])
        d = rs[0].get("diag")
        diag = "-"
        if d:
            diag = "%.1f/%.1f/%.1f, %.0f %%, %.2f %%, %.2f/%.2f/%.2f, %.2f" % (
                float(d["imp_p50"]), float(d["imp_p90"]), float(d["imp_p99"]), 100 * float(d["imp_above_tau"]),
                100 * float(d["red_above_tau"]), float(d["ess_birth"]), float(d["ess_relocation"]), float(d["ess_opacity"]),
                float(d.get("tv_birth") or 0))
        f = lambda x, q=2: "-" if x is None else f"{x:.{q}f}"
        vs = "-" if p is None or v is None or variant == "vanilla" else f"{p - v:+.2f}"
        auc = "-" if ai is None else f"{f(ai, 1)} -> {f(ao, 1)}"
        print(f"| {scene} | {cap[3:]} | {variant} | {f(p)} ({f(spread)}, {n}) | {vs} | {f(s, 4)} | {f(g, 0)} | {f(t, 0)} | {auc} | {diag} |")


if __name__ == "__main__":
    main()

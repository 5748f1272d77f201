#!/usr/bin/env python3
"""Tables from the results of scripts/benchmark/gs_runs_device.sh (its $OUT folder, fetched here).

For each run folder: held-out PSNR/SSIM at the SfM poses and after the held-out pose fit, the
Gaussian count and training time from metrics.json; for runs whose scene has a gt/ model, the pose
accuracy of the refined model (images.bin + cameras.bin came back; points are not needed) through
`colmap evaluate_poses`, next to the initial model's (bench_out/gs_ablation/<scene>/poses_initial.json).
Input models: bench_out/gs_ablation/<scene>/undistorted/sparse (gs_ablation_prepare.sh) or, for
runs named e2e_<scene>_<column>..., .device_bundle_e2e/<scene>/<column>/sparse (end_to_end_bundle.sh).
Usage: gs_runs_table.py OUT_DIR [COLMAP_FRONT_END]"""
import json
import os
import subprocess
import sys
import tempfile

out = sys.argv[1]
colmap = sys.argv[2] if len(sys.argv) > 2 else "build-lead/bin/colmap"
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
data = os.environ.get("SALIENTGS_SHARED_DATA", os.path.join(root, "..", "shared", "data"))
scenes = ["fountain-P11", "Herz-Jesus-P8", "entry-P10"]


def scene_of(name):
    for s in scenes:
        if s in name:
            return s
    return "fountain-P11"


def poses(run_dir, scene, points3d):
    """Pose accuracy of a run's refined model; points3d: the input model's points3D.bin (same ids)."""
    if not os.path.exists(os.path.join(run_dir, "images.bin")) or not os.path.exists(points3d):
        return None
    with tempfile.TemporaryDirectory() as tmp:
        for f in ("images.bin", "cameras.bin"):
            os.symlink(os.path.abspath(os.path.join(run_dir, f)), os.path.join(tmp, f))
        os.symlink(os.path.abspath(points3d), os.path.join(tmp, "points3D.bin"))
        r = subprocess.run([colmap, "evaluate_poses", "--model_path", tmp, "--gt_path",
                            os.path.join(data, scene, "gt")], capture_output=True, text=True)
        lines = [l for l in r.stdout.splitlines() if l.startswith("{")]
        return json.loads(lines[-1]) if lines else None


def fmt(v, p=2):
    return "-" if v is None else f"{v:.{p}f}"


print("| run | Gaussians | train s | PSNR | SSIM | PSNR (pose fit) | SSIM (pose fit) | rot. err. deg initial -> refined | AUC@1/3/5 initial -> refined |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for name in sorted(os.listdir(out)):
    d = os.path.join(out, name)
    mj = os.path.join(d, "metrics.json")
    if not os.path.isfile(mj):
        continue
    m = json.load(open(mj))
    scene = scene_of(name)
    if name.startswith("e2e_"):
        column = "colmap" if "_colmap" in name else "ours"
        model = os.path.join(root, ".device_bundle_e2e", scene, column, "sparse")
        init = None
        if os.path.isdir(model):
            r = subprocess.run([colmap, "evaluate_poses", "--model_path", model, "--gt_path",
                                os.path.join(data, scene, "gt")], capture_output=True, text=True)
            lines = [l for l in r.stdout.splitlines() if l.startswith("{")]
            init = json.loads(lines[-1]) if lines else None
    else:
        model = os.path.join(root, "bench_out", "gs_ablation", scene, "undistorted", "sparse")
        init_path = os.path.join(root, "bench_out", "gs_ablation", scene, "poses_initial.json")
        init = json.load(open(init_path)) if os.path.exists(init_path) else None
    ev = poses(d, scene, os.path.join(model, "points3D.bin"))
    rot = auc = "-"
    if ev and init:
        rot = f"{init['median_rotation_error_deg']:.4f} -> {ev['median_rotation_error_deg']:.4f}"
        auc = (f"{init['auc1']:.1f}/{init['auc3']:.1f}/{init['auc5']:.1f} -> "
               f"{ev['auc1']:.1f}/{ev['auc3']:.1f}/{ev['auc5']:.1f}")
    print(f"| {name} | {m['num_gaussians']} | {fmt(m['train_seconds'], 1)} | {fmt(m['mean_psnr'])} | "
          f"{fmt(m['mean_ssim'], 4)} | {fmt(m.get('mean_psnr_pose_fit'))} | {fmt(m.get('mean_ssim_pose_fit'), 4)} | "
          f"{rot} | {auc} |")

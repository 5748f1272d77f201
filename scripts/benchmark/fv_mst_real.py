#!/usr/bin/env python3
"""Benchmark `colmap fv_mst_matcher` against `colmap exhaustive_matcher` on real scenes.

Scenes (from ../shared/data or $SALIENTGS_SHARED_DATA):
  collection40  fountain-P11 + Herz-Jesus-P8 + entry-P10 + sceaux-castle as one unordered
                40-image collection (image names keep their scene folder)
  lego          nerf-synthetic-lego, 100 images

Stages (each writes JSON under --work; results are cached per stage):
  extract     COLMAP CPU SIFT into <work>/<scene>/features.db (shared by both matchers)
  exhaustive  copy features.db, run exhaustive_matcher, then mapper
  ours        copy features.db, run fv_mst_matcher (--k), then mapper
  report      print the markdown rows for docs/benchmarks.md

Wall times are measured around the whole subprocess. Python stdlib only.
"""
import argparse
import glob
import json
import os
import resource
import shutil
import sqlite3
import struct
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = {
    "collection40": ["fountain-P11", "Herz-Jesus-P8", "entry-P10", "sceaux-castle"],
    "lego": ["nerf-synthetic-lego"],
}
MAX_PAIR = 2147483647


def shared_data():
    return os.environ.get("SALIENTGS_SHARED_DATA", os.path.join(os.path.dirname(REPO), "shared", "data"))


LAST_CPU_S = [0.0]


def run(cmd, log_path):
    """Runs cmd; returns its wall seconds and leaves its CPU seconds (user+sys of
    the child and its children) in LAST_CPU_S[0]: less sensitive to other jobs on
    a shared machine than wall time."""
    print("+", " ".join(cmd), flush=True)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    with open(log_path, "w") as log:
        proc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT,
                              env=dict(os.environ, QT_QPA_PLATFORM="offscreen"))
    wall = time.time() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    LAST_CPU_S[0] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if proc.returncode != 0:
        sys.exit("command failed (exit %d), see %s" % (proc.returncode, log_path))
    return wall


def image_list(scene):
    """(image_path root, names relative to it)."""
    data = shared_data()
    if scene == "lego":
        root = os.path.join(data, "nerf-synthetic-lego", "images")
        return root, sorted(os.listdir(root))
    names = []
    for s in SCENES[scene]:
        for f in sorted(os.listdir(os.path.join(data, s, "images"))):
            names.append(s + "/images/" + f)
    return data, names


def scene_of(name):
    return name.split("/")[0] if "/" in name else "lego"


def db_stats(db_path, min_inliers):
    con = sqlite3.connect(db_path)
    names = dict(con.execute("SELECT image_id, name FROM images"))
    rows = con.execute("SELECT pair_id, rows FROM two_view_geometries").fetchall()
    con.close()
    verified, cross = 0, 0
    for pair_id, n in rows:
        if n >= min_inliers:
            verified += 1
            i2 = pair_id % MAX_PAIR
            i1 = (pair_id - i2) // MAX_PAIR
            if scene_of(names[i1]) != scene_of(names[i2]):
                cross += 1
    return {"images": len(names), "pairs_tried": len(rows), "pairs_verified": verified,
            "verified_cross_scene": cross}


def read_registered_names(model_dir):
    path = os.path.join(model_dir, "images.bin")
    names = []
    with open(path, "rb") as f:
        (n,) = struct.unpack("<Q", f.read(8))
        for _ in range(n):
            f.read(4 + 7 * 8 + 4)
            name = b""
            while True:
                c = f.read(1)
                if c == b"\0":
                    break
                name += c
            (npts,) = struct.unpack("<Q", f.read(8))
            f.read(npts * 24)
            names.append(name.decode())
    return names


def read_models(sparse):
    """[(model folder, registered image names)] of a mapper's output folder, largest first."""
    ms = []
    for m in sorted(os.listdir(sparse)) if os.path.isdir(sparse) else []:
        p = os.path.join(sparse, m)
        if os.path.isfile(os.path.join(p, "images.bin")):
            ms.append((p, read_registered_names(p)))
    return sorted(ms, key=lambda x: -len(x[1]))


def evaluate_poses(frontend, model, gt):
    """`colmap evaluate_poses` (our front-end) as a dict; {} when it cannot run."""
    if not os.access(frontend, os.X_OK):
        return {}
    r = subprocess.run([frontend, "evaluate_poses", "--model_path", model, "--gt_path", gt],
                       capture_output=True, text=True)
    try:
        return json.loads(r.stdout.strip().splitlines()[-1])
    except Exception:
        return {}


def prefixed_gt(gt_dir, prefix, out_dir):
    """The text model gt_dir copied to out_dir (once) with `prefix` before every image name, e.g. the
    "scene__name" links of the mixed40 folder, so that evaluate_poses pairs the images by name."""
    if not os.path.isdir(out_dir):
        os.makedirs(out_dir)
        for f in ("cameras.txt", "points3D.txt"):
            open(os.path.join(out_dir, f), "w").write(open(os.path.join(gt_dir, f)).read())
        lines, k = [], 0
        for l in open(os.path.join(gt_dir, "images.txt")):
            if l.startswith("#"):
                lines.append(l)
                continue
            if k % 2 == 0 and l.strip():
                p = l.split()
                p[9] = prefix + p[9]
                l = " ".join(p) + "\n"
            lines.append(l)
            k += 1
        open(os.path.join(out_dir, "images.txt"), "w").writelines(lines)
    return out_dir


def run_mapper(colmap, db, image_root, out_dir, logs):
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    # min_model_size 5: Herz-Jesus-P8 has 8 images, below COLMAP's default of 10,
    # so with the default its model would be discarded whatever the matching.
    wall = run([colmap, "mapper", "--database_path", db, "--image_path", image_root,
                "--output_path", out_dir, "--Mapper.min_model_size", "5"], os.path.join(logs, "mapper.log"))
    models = []
    for m in sorted(glob.glob(os.path.join(out_dir, "*"))):
        if os.path.isfile(os.path.join(m, "images.bin")):
            models.append(read_registered_names(m))
    # Per scene: the largest number of its images registered in one model.
    per_scene = {}
    for names in models:
        counts = {}
        for n in names:
            counts[scene_of(n)] = counts.get(scene_of(n), 0) + 1
        for s, c in counts.items():
            per_scene[s] = max(per_scene.get(s, 0), c)
    return {"mapper_wall_s": wall, "mapper_cpu_s": LAST_CPU_S[0], "num_models": len(models), "registered_per_scene": per_scene}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stage", choices=["extract", "exhaustive", "ours", "mapper", "report"])
    ap.add_argument("--method", default="exhaustive", help="mapper stage: which result to re-map")
    ap.add_argument("scene", choices=sorted(SCENES) + ["all"])
    ap.add_argument("--work", default=os.path.join(REPO, "bench_out", "fv_mst"))
    ap.add_argument("--colmap", default=shutil.which("colmap") or "/usr/bin/colmap",
                    help="the real COLMAP 3.8 binary")
    ap.add_argument("--frontend", default=os.path.join(REPO, "build", "bin", "colmap"),
                    help="our front-end (runs fv_mst_matcher)")
    ap.add_argument("--driver", default="",
                    help="fallback when --frontend is absent: build-*/bin/fv_mst_benchmark, run with "
                         "--run_matcher 1 (the same RunFvMstMatching body)")
    ap.add_argument("--k", type=int, default=20)
    ap.add_argument("--max_image_size", type=int, default=1024)
    ap.add_argument("--max_num_features", type=int, default=0,
                    help="0: 4096 for collection40, 2048 for lego (keeps exhaustive lego under ~15 min)")
    ap.add_argument("--no_mapper", action="store_true")
    ap.add_argument("--extra", nargs="*", default=[], help="extra fv_mst_matcher options")
    a = ap.parse_args()
    scenes = sorted(SCENES) if a.scene == "all" else [a.scene]
    for scene in scenes:
        d = os.path.join(a.work, scene)
        os.makedirs(d, exist_ok=True)
        root, names = image_list(scene)
        feats = os.path.join(d, "features.db")
        if a.stage == "extract":
            if os.path.exists(feats):
                print("cached:", feats)
                continue
            with open(os.path.join(d, "image_list.txt"), "w") as f:
                f.write("\n".join(names) + "\n")
            max_features = a.max_num_features or (2048 if scene == "lego" else 4096)
            tmp = feats + ".tmp"
            if os.path.exists(tmp):
                os.remove(tmp)
            cam = ["--ImageReader.single_camera", "1"] if scene == "lego" else \
                  ["--ImageReader.single_camera_per_folder", "1"]
            wall = run([a.colmap, "feature_extractor", "--database_path", tmp, "--image_path", root,
                        "--image_list_path", os.path.join(d, "image_list.txt"),
                        "--SiftExtraction.use_gpu", "0",
                        "--SiftExtraction.max_image_size", str(a.max_image_size),
                        "--SiftExtraction.max_num_features", str(max_features)] + cam,
                       os.path.join(d, "extract.log"))
            os.rename(tmp, feats)
            json.dump({"wall_s": wall, "images": len(names), "max_image_size": a.max_image_size,
                       "max_num_features": max_features},
                      open(os.path.join(d, "extract.json"), "w"), indent=1)
        elif a.stage in ("exhaustive", "ours"):
            tag = "exhaustive" if a.stage == "exhaustive" else "ours_k%d" % a.k
            out = os.path.join(d, tag)
            shutil.rmtree(out, ignore_errors=True)
            os.makedirs(out)
            db = os.path.join(out, "database.db")
            shutil.copy(feats, db)
            if a.stage == "exhaustive":
                cmd = [a.colmap, "exhaustive_matcher", "--database_path", db, "--SiftMatching.use_gpu", "0"]
            else:
                runner = [a.frontend, "fv_mst_matcher"] if os.path.exists(a.frontend) else \
                         [a.driver, "--run_matcher", "1"]
                cmd = runner + ["--database_path", db,
                       "--FvMstMatching.num_neighbors", str(a.k),
                       "--FvMstMatching.pair_list_path", os.path.join(out, "pairs.txt")] + a.extra
            wall = run(cmd, os.path.join(out, "matcher.log"))
            res = {"method": tag, "matcher_wall_s": wall, "matcher_cpu_s": LAST_CPU_S[0],
                   "n": len(names), "command": cmd[:2],
                   "all_pairs": len(names) * (len(names) - 1) // 2}
            res.update(db_stats(db, 15))
            if a.stage == "ours":
                for line in open(os.path.join(out, "matcher.log")):
                    if "time retrieval total:" in line and "(" in line:
                        res["retrieval_s"] = float(line.split("(")[1].split()[0])
            if not a.no_mapper:
                res.update(run_mapper(a.colmap, db, root, os.path.join(out, "sparse"), out))
            res["load_after"] = os.getloadavg()
            json.dump(res, open(os.path.join(out, "result.json"), "w"), indent=1)
            print(json.dumps(res, indent=1))
        elif a.stage == "mapper":
            out = os.path.join(d, a.method)
            res = json.load(open(os.path.join(out, "result.json")))
            res.update(run_mapper(a.colmap, os.path.join(out, "database.db"), root, os.path.join(out, "sparse"), out))
            json.dump(res, open(os.path.join(out, "result.json"), "w"), indent=1)
            print(json.dumps(res, indent=1))
        else:
            for r in sorted(glob.glob(os.path.join(d, "*", "result.json"))):
                res = json.load(open(r))
                print("| %s | %s | %d | %d / %d | %d | %d | %.0f s | %s | %s |" % (
                    scene, res["method"], res["n"], res["pairs_tried"], res["all_pairs"],
                    res["pairs_verified"], res["verified_cross_scene"], res["matcher_wall_s"],
                    json.dumps(res.get("registered_per_scene", {}), sort_keys=True),
                    "%.1f" % res["load_after"][0]))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""How many of a database's verified inlier matches the ground-truth geometry rejects.

For every pair in two_view_geometries with >= --min_inliers inliers whose two images are both in one of
the given ground-truth models, each inlier match gets its epipolar distance under the GT relative pose
(the larger of the two point-to-epipolar-line distances, pixels); prints the inlier count, the share
beyond 1 px and beyond --max_px (COLMAP's default verification threshold is 4 px) and the median.

Usage: gt_epipolar_inliers.py DATABASE GT_DIR[:NAME_PREFIX] ...
  e.g. gt_epipolar_inliers.py db.db ../shared/data/nerf-synthetic-lego/gt
       gt_epipolar_inliers.py db.db ../shared/data/fountain-P11/gt:fountain-P11__ ...   (mixed40 names)
GT models are COLMAP text models (PINHOLE / SIMPLE_PINHOLE cameras at the images' resolution).
Python stdlib only.
"""
import argparse
import math
import sqlite3
import struct

MAX_IMAGE_ID = 2147483647


def quat_to_rot(qw, qx, qy, qz):
    return [[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
            [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
            [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def read_gt(gt_dir, prefix):
    """name -> (K^-1, R, t) of a COLMAP text model."""
    cams = {}
    for line in open(gt_dir + "/cameras.txt"):
        if line.startswith("#") or not line.strip():
            continue
        p = line.split()
        params = [float(x) for x in p[4:]]
        fx, fy, cx, cy = params if p[1] == "PINHOLE" else (params[0], params[0], params[1], params[2])
        cams[int(p[0])] = [[1 / fx, 0, -cx / fx], [0, 1 / fy, -cy / fy], [0, 0, 1]]
    images, lines = {}, [l for l in open(gt_dir + "/images.txt") if not l.startswith("#")]
    for line in lines[0::2]:
        p = line.split()
        if len(p) < 10:
            continue
        images[prefix + p[9]] = (cams[int(p[8])], quat_to_rot(*map(float, p[1:5])), [float(x) for x in p[5:8]])
    return images


def fundamental(gt1, gt2):
    (kinv1, r1, t1), (kinv2, r2, t2) = gt1, gt2
    r = matmul(r2, transpose(r1))
    t = [t2[i] - sum(r[i][k] * t1[k] for k in range(3)) for i in range(3)]
    tx = [[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]]
    return matmul(matmul(transpose(kinv2), matmul(tx, r)), kinv1)


def line_distance(line, x, y):
    return abs(line[0] * x + line[1] * y + line[2]) / math.hypot(line[0], line[1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("database")
    ap.add_argument("gt", nargs="+", help="GT_DIR[:NAME_PREFIX]")
    ap.add_argument("--min_inliers", type=int, default=15)
    ap.add_argument("--max_px", type=float, default=4.0)
    a = ap.parse_args()
    gts = []
    for g in a.gt:
        d, _, prefix = g.partition(":")
        gts.append(read_gt(d, prefix))
    con = sqlite3.connect(a.database)
    names = dict(con.execute("SELECT image_id, name FROM images"))
    keypoints = {}
    for image_id, rows, cols, data in con.execute("SELECT image_id, rows, cols, data FROM keypoints"):
        v = struct.unpack("<%df" % (rows * cols), data)
        keypoints[image_id] = [(v[i * cols], v[i * cols + 1]) for i in range(rows)]
    distances, pairs = [], 0
    for pair_id, rows, data in con.execute("SELECT pair_id, rows, data FROM two_view_geometries"):
        if rows < a.min_inliers:
            continue
        id2 = pair_id % MAX_IMAGE_ID
        id1 = (pair_id - id2) // MAX_IMAGE_ID
        gt = next((g for g in gts if names[id1] in g and names[id2] in g), None)
        if gt is None:
            continue
        pairs += 1
        f = fundamental(gt[names[id1]], gt[names[id2]])
        ft = transpose(f)
        m = struct.unpack("<%dI" % (2 * rows), data)
        for k in range(rows):
            x1, y1 = keypoints[id1][m[2 * k]]
            x2, y2 = keypoints[id2][m[2 * k + 1]]
            l2 = [f[i][0] * x1 + f[i][1] * y1 + f[i][2] for i in range(3)]
            l1 = [ft[i][0] * x2 + ft[i][1] * y2 + ft[i][2] for i in range(3)]
            distances.append(max(line_distance(l2, x2, y2), line_distance(l1, x1, y1)))
    distances.sort()
    n = len(distances)
    beyond = lambda px: sum(d > px for d in distances) / max(1, n)
    print("pairs %d inliers %d beyond_1px %.4f beyond_%gpx %.4f median_px %.3f" % (
        pairs, n, beyond(1.0), a.max_px, beyond(a.max_px), distances[n // 2] if n else float("nan")))


if __name__ == "__main__":
    main()

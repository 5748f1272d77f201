#!/usr/bin/env python3
"""Prints the poses of a COLMAP images.bin as text, one line per image:
IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (images.txt's first line, without the 2D points)."""
import struct
import sys


def read_poses(path):
    with open(path, "rb") as f:
        (num_images,) = struct.unpack("<Q", f.read(8))
        for _ in range(num_images):
            image_id, qw, qx, qy, qz, tx, ty, tz, camera_id = struct.unpack("<I7dI", f.read(64))
            name = bytearray()
            while (c := f.read(1)) != b"\0":
                if not c:
                    raise ValueError(f"{path}: truncated image name")
                name += c
            (num_points2d,) = struct.unpack("<Q", f.read(8))
            f.seek(24 * num_points2d, 1)  # x, y (double) and point3D_id (int64) each
            yield image_id, (qw, qx, qy, qz), (tx, ty, tz), camera_id, name.decode()


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: colmap_poses.py IMAGES_BIN")
    for image_id, q, t, camera_id, name in read_poses(sys.argv[1]):
        print(image_id, *(f"{v:.12g}" for v in q + t), camera_id, name)


if __name__ == "__main__":
    main()

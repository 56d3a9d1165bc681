#!/usr/bin/env python3
"""Cuts a LAS/LAZ/COPC file into a survey of square tiles with laspy, as a
survey is delivered: every point once, every dimension and VLR kept (COPC's
own VLRs left out), each tile's header bounds and counts its own.

    python3 scripts/cut_tiles.py IN OUT_DIR [--grid N] [--laz-every K] [--prefix P]

--grid N cuts N × N tiles over the points' x and y range (the cuts off the
exact middle so that few points lie on one); --laz-every K writes every
K-th tile as LAZ and the others as LAS (0: all as the input's kind). Prints
the tiles written, one per line, with their point counts.
"""
import argparse
import os

import laspy
import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input")
    parser.add_argument("out_dir")
    parser.add_argument("--grid", type=int, default=2)
    parser.add_argument("--laz-every", type=int, default=0)
    parser.add_argument("--prefix", default="tile")
    args = parser.parse_args()
    las = laspy.read(args.input)
    x, y = np.asarray(las.x), np.asarray(las.y)
    n = args.grid
    # Cut lines a little off the even split: real tile edges are not where points sit.
    fx = (x - x.min()) / max(x.max() - x.min(), 1e-12) * n * 0.999713
    fy = (y - y.min()) / max(y.max() - y.min(), 1e-12) * n * 0.999713
    col, row = np.minimum(fx.astype(int), n - 1), np.minimum(fy.astype(int), n - 1)
    compressed = args.input.lower().endswith(".laz")
    os.makedirs(args.out_dir, exist_ok=True)
    for j in range(n):
        for i in range(n):
            k = j * n + i
            keep = (col == i) & (row == j)
            if not keep.any():
                continue
            header = laspy.LasHeader(point_format=las.header.point_format, version=las.header.version)
            header.scales, header.offsets = las.header.scales, las.header.offsets
            header.global_encoding = las.header.global_encoding
            header.vlrs.extend(v for v in las.header.vlrs if v.user_id != "copc")
            tile = laspy.LasData(header)
            tile.points = las.points[keep].copy()
            tile.update_header()
            laz = compressed if args.laz_every == 0 else k % args.laz_every == args.laz_every - 1
            path = os.path.join(args.out_dir, f"{args.prefix}_{i}_{j}.{'laz' if laz else 'las'}")
            tile.write(path)
            print(path, int(keep.sum()))


if __name__ == "__main__":
    main()

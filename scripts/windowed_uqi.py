#!/usr/bin/env python3
"""An independent windowed UQI (Wang & Bovik 2002, SPEC §8) in numpy, to check
`colorsmooth uqi --windowed` against: two-pass means, variances and covariance
per 8×8 window (not colorsmooth's integer summed-area tables).

    python3 scripts/windowed_uqi.py clean.ply other.ply
    colorsmooth uqi clean.ply other.ply --windowed --json

Reads binary little-endian PLY with float x, y, z, uchar red, green, blue and
`obj_info num_cols` / `num_rows` (as `colorsmooth scene` writes them).
"""
import sys

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

TYPES = {"float": "<f4", "double": "<f8", "uchar": "u1", "uint8": "u1"}


def read(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    info = {l.split()[1]: int(l.split()[2]) for l in header if l.startswith("obj_info")}
    fields = [(l.split()[2], TYPES[l.split()[1]]) for l in header if l.startswith("property")]
    w, h = info["num_cols"], info["num_rows"]
    a = np.frombuffer(data[end:], dtype=np.dtype(fields), count=w * h)
    positions = np.stack([a["x"], a["y"], a["z"]], 1).reshape(h, w, 3)
    colors = np.stack([a["red"], a["green"], a["blue"]], 1).astype(np.float64).reshape(h, w, 3)
    return positions, colors


def main(reference, other):
    p, x_all = read(reference)
    q, y_all = read(other)
    valid = np.isfinite(p).all(2) & np.isfinite(q).all(2)
    complete = sliding_window_view(valid, (8, 8)).all((2, 3))
    bands = []
    for b in range(3):
        x = sliding_window_view(x_all[:, :, b], (8, 8))[complete].reshape(-1, 64)
        y = sliding_window_view(y_all[:, :, b], (8, 8))[complete].reshape(-1, 64)
        mx, my = x.mean(1), y.mean(1)
        vx = ((x - mx[:, None]) ** 2).sum(1) / 63
        vy = ((y - my[:, None]) ** 2).sum(1) / 63
        cov = ((x - mx[:, None]) * (y - my[:, None])).sum(1) / 63
        den = (vx + vy) * (mx**2 + my**2)
        identical = (x == y).all(1)
        q_b = np.where(den == 0, identical.astype(float), 4 * cov * mx * my / np.where(den == 0, 1, den))
        bands.append(q_b.mean())
    print({"uqi_windowed": float(np.mean(bands)), "bands_windowed": [float(v) for v in bands],
           "windows": int(complete.sum())})


if __name__ == "__main__":
    main(*sys.argv[1:3])

#!/usr/bin/env python3
"""A generated aerial lidar tile of N colored points, as LAZ, for the
scale measurements of docs/scale.md.

    python3 scripts/make_aerial_laz.py OUT.laz --points 100000000 [--density 20] [--seed 1]

The ground is a square of N/density m² (20 points a square metre, an
aerial survey's density) with rolling terrain, boxes for buildings and a
colored texture (fields, roads, roofs) plus Gaussian color noise (σ = 10
levels): what the smoothing is for. Points are written as a scanner
gives them: flight strips 200 m across, each in scan lines 25 cm apart
across the strip (alternating direction), in LAS 1.2 point format 3 with 8-bit
colors scaled by 257 and a 1 cm scale, through laspy and lazrs — the
field's own writer, so the file is not one colorsmooth wrote.
"""
import argparse

import laspy
import numpy as np

STRIP = 200.0


def terrain(x, y):
    return 100 + 8 * np.sin(x / 90.0) * np.cos(y / 130.0) + 3 * np.sin((x + y) / 40.0)


def buildings(x, y):
    cell_x, cell_y = np.floor(x / 60.0), np.floor(y / 60.0)
    h = (np.sin(cell_x * 12.9898 + cell_y * 78.233) * 43758.5453) % 1.0
    inside = ((x % 60.0) > 15) & ((x % 60.0) < 45) & ((y % 60.0) > 15) & ((y % 60.0) < 45)
    return np.where(inside & (h > 0.55), 6 + 20 * h, 0.0), inside & (h > 0.55), h


def colors(x, y, roof, h, rng):
    field = (np.floor(x / 35.0) + np.floor(y / 25.0)) % 3
    base = np.stack([
        np.choose(field.astype(int), [90, 150, 60]),
        np.choose(field.astype(int), [130, 120, 100]),
        np.choose(field.astype(int), [60, 70, 40]),
    ], axis=1).astype(np.float64)
    road = (np.abs((x % 300.0) - 150) < 4) | (np.abs((y % 300.0) - 150) < 4)
    base[road] = [110, 110, 115]
    base[roof] = np.stack([150 + 80 * h[roof], 60 + 40 * h[roof], 50 + 30 * h[roof]], axis=1)
    base += 12 * np.sin(x / 3.0)[:, None] * np.cos(y / 2.0)[:, None]
    noisy = base + rng.normal(0, 10, base.shape)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint16) * 257


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--points", type=int, default=100_000_000)
    p.add_argument("--density", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    side = (a.points / a.density) ** 0.5
    rng = np.random.default_rng(a.seed)
    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales = [0.01, 0.01, 0.01]
    header.offsets = [500000.0, 4000000.0, 0.0]
    strips = max(1, int(np.ceil(side / STRIP)))
    per_strip = np.full(strips, a.points // strips)
    per_strip[: a.points - per_strip.sum()] += 1
    with laspy.open(a.out, mode="w", header=header, do_compress=a.out.endswith(".laz")) as w:
        for s, n in enumerate(per_strip):
            x0 = s * side / strips
            width = side / strips
            pieces = max(1, int(np.ceil(n / 2_000_000)))
            for piece in range(pieces):
                m = n // pieces + (1 if piece < n % pieces else 0)
                x = x0 + rng.random(m) * width
                y = (piece + rng.random(m)) * side / pieces
                line = np.floor(y / 0.25)
                order = np.lexsort((np.where(line % 2 == 0, x, -x), line))
                x, y = x[order], y[order]
                roof_z, roof, h = buildings(x, y)
                z = terrain(x, y) + roof_z + rng.normal(0, 0.03, m)
                pts = laspy.ScaleAwarePointRecord.zeros(m, header=header)
                pts.x, pts.y, pts.z = x + 500000.0, y + 4000000.0, z
                rgb = colors(x, y, roof, h, rng)
                pts.red, pts.green, pts.blue = rgb[:, 0], rgb[:, 1], rgb[:, 2]
                pts.intensity = rng.integers(0, 4096, m).astype(np.uint16)
                pts.classification = np.where(roof, 6, 2).astype(np.uint8)
                w.write_points(pts)
    print(f"{a.out}: {a.points} points over {side:.0f} m × {side:.0f} m in {strips} strips")


if __name__ == "__main__":
    main()

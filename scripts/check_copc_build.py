#!/usr/bin/env python3
"""Checks a COPC written by `colorsmooth copc IN OUT` with laspy's CopcReader.

    python3 scripts/check_copc_build.py INPUT OUTPUT.copc.laz

- a valid COPC: CopcReader opens it, the whole-cube query finds every point
  of the header, every node's points lie in its cube, no leaf holds more
  than 100,000 points;
- every point once: a LAS/LAZ input's points, every dimension (point formats
  2 and 3 as their format 7 fields: the scan angle to 0.006°), are the
  output's in some order; a PLY's or PCD's coordinates to the output's
  scale and its colors as L·257 (given as a JSON of x y z r g b lists on
  stdin by the caller, since laspy reads neither).

Prints one line and exits 1 on the first difference.
"""
import json
import sys

import laspy
import numpy as np
from laspy.copc import CopcReader, load_octree_for_query

LEAF_POINTS = 100_000


def fail(message):
    print(f"check_copc_build: {message}", file=sys.stderr)
    sys.exit(1)


def sorted_by_position(points, columns):
    """The columns in one order of the points: by every scalar column (extra
    bytes may be arrays), X, Y, Z first."""
    keys = [np.asarray(points[c]) for c in columns if np.asarray(points[c]).ndim == 1]
    order = np.lexsort(tuple(reversed(keys)))
    return {c: np.asarray(points[c])[order] for c in columns}


def check_octree(path):
    with CopcReader.open(path) as reader:
        count = reader.header.point_count
        whole = reader.query()
        if len(whole) != count:
            fail(f"the whole-cube query found {len(whole)} of {count} points")
        nodes = [n for n in load_octree_for_query(reader.source, reader.copc_info, reader.root_page) if n.point_count > 0]
        keys = {(n.key.level, n.key.x, n.key.y, n.key.z) for n in nodes}
        scale = reader.header.scales
        for node in nodes:
            points = reader._fetch_and_decompress_points_of_nodes([node])
            low, high = node.bounds.mins, node.bounds.maxs
            for axis, values in zip(range(3), (points.x, points.y, points.z)):
                if len(values) and (values.min() < low[axis] - scale[axis] or values.max() > high[axis] + scale[axis]):
                    fail(f"node {node.key} holds points outside its cube on axis {axis}")
            leaf = not any((node.key.level + 1, 2 * node.key.x + dx, 2 * node.key.y + dy, 2 * node.key.z + dz) in keys
                           for dx in (0, 1) for dy in (0, 1) for dz in (0, 1))
            if leaf and node.point_count > LEAF_POINTS:
                fail(f"leaf {node.key} holds {node.point_count} points")
        depth = max(n.key.level for n in nodes)
        return whole, len(nodes), depth


def main(source, path):
    whole, nodes, depth = check_octree(path)
    out = laspy.read(path)
    if out.header.point_format.id not in (6, 7, 8):
        fail(f"point format {out.header.point_format.id}")
    if source.lower().endswith((".las", ".laz")):
        before = laspy.read(source)
        if len(before.points) != len(out.points):
            fail(f"{len(out.points)} points, the input has {len(before.points)}")
        legacy = before.header.point_format.id < 6
        names = [d for d in before.point_format.dimension_names if d not in ("scan_angle_rank", "scan_angle")]
        columns = ["X", "Y", "Z"] + [d for d in names if d not in ("X", "Y", "Z")]
        a, b = sorted_by_position(before, columns), sorted_by_position(out, columns)
        for d in columns:
            if not np.array_equal(a[d], b[d]):
                fail(f"dimension {d} differs")
        angle_in = np.asarray(before.scan_angle_rank if legacy else before.scan_angle, float) * (1 if legacy else 0.006)
        angle_out = np.asarray(out.scan_angle, float) * 0.006
        order_in = np.lexsort((before.Z, before.Y, before.X, np.asarray(before.gps_time) if "gps_time" in names else before.Z))
        order_out = np.lexsort((out.Z, out.Y, out.X, np.asarray(out.gps_time) if "gps_time" in names else out.Z))
        if not np.allclose(angle_in[order_in], angle_out[order_out], atol=0.0031):
            fail("the scan angles differ")
    else:
        given = json.load(sys.stdin)
        xyz = np.array(given["xyz"], float).reshape(-1, 3)
        rgb = np.array(given["rgb"], int).reshape(-1, 3)
        if len(xyz) != len(out.points):
            fail(f"{len(out.points)} points, the input has {len(xyz)} with a finite position")
        scale, offset = out.header.scales, out.header.offsets
        quantized = np.floor((xyz - offset) / scale + 0.5).astype(np.int64)
        mine = np.concatenate([quantized, rgb * 257], axis=1)
        theirs = np.stack([np.asarray(out[d], np.int64) for d in ("X", "Y", "Z", "red", "green", "blue")], axis=1)
        sort = lambda rows: rows[np.lexsort(rows.T[::-1])]
        if not np.array_equal(sort(mine), sort(theirs)):
            fail("the points are not the input's, quantized at the output's scale, with colors as levels · 257")
    print(f"{path}: a COPC of {len(whole)} points in {nodes} nodes, depth {depth}; every point of {source} once")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail(__doc__)
    main(*sys.argv[1:])

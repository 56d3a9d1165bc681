#!/usr/bin/env python3
"""Checks a smoothed COPC file with an independent reader, laspy's CopcReader.

    python3 scripts/check_copc.py INPUT.copc.laz SMOOTHED.copc.laz [EXPECTED.las]

- the whole cube: a query finds every point of the header, and the points
  (every dimension) are those a plain LAS read of the file gives;
- every node on its own: each node of the octree decompresses alone to its
  points, which are the file's points of that chunk, in order;
- against the input: the same points in the same order with the same
  coordinates and every other dimension, only the colors changed; with
  EXPECTED (e.g. the smoothed cloud as colorsmooth wrote it as LAS), the
  colors are those.

Prints one line per file and exits 1 on the first difference.
"""
import sys

import laspy
import numpy as np
from laspy.copc import CopcReader, load_octree_for_query

COLORS = {"red", "green", "blue"}


def fail(message):
    print(f"check_copc: {message}", file=sys.stderr)
    sys.exit(1)


def same(a, b, dims, what):
    for d in dims:
        if not np.array_equal(np.asarray(a[d]), np.asarray(b[d])):
            fail(f"{what}: dimension {d} differs")


def main(source, smoothed, expected=None):
    before = laspy.read(source)
    after = laspy.read(smoothed)
    dims = list(after.point_format.dimension_names)
    if len(after.points) != len(before.points):
        fail(f"{len(after.points)} points, the input has {len(before.points)}")
    same(before.points, after.points, [d for d in dims if d not in COLORS], "against the input")
    with CopcReader.open(smoothed) as reader:
        whole = reader.query()
        if len(whole) != reader.header.point_count:
            fail(f"the whole-cube query found {len(whole)} of {reader.header.point_count} points")
        nodes = load_octree_for_query(reader.source, reader.copc_info, reader.root_page)
        nodes = sorted((n for n in nodes if n.point_count > 0), key=lambda n: n.offset)
        start = 0
        for node in nodes:
            points = reader._fetch_and_decompress_points_of_nodes([node])
            part = after.points[start : start + node.point_count]
            same(points, part, dims, f"node {node.key}")
            start += node.point_count
        if start != len(after.points):
            fail(f"the nodes hold {start} of {len(after.points)} points")
        order = np.lexsort((whole.X, whole.Y, whole.Z))
        ref = np.lexsort((after.X, after.Y, after.Z))
        for d in dims:
            if not np.array_equal(np.asarray(whole[d])[order], np.asarray(after[d])[ref]):
                fail(f"the whole-cube query's {d} differs from the file's")
    changed = int(sum((before[c] != after[c]).sum() for c in COLORS))
    if expected is not None:
        wanted = laspy.read(expected)
        same(wanted.points, after.points, sorted(COLORS), "against the expected colors")
    print(f"{smoothed}: {len(nodes)} nodes, {len(after.points)} points found by the whole cube "
          f"and node by node; {changed} color values changed; everything else as the input")


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        fail(__doc__)
    main(*sys.argv[1:])

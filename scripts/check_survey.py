#!/usr/bin/env python3
"""Checks a survey smoothed as one cloud against the one file smoothed
whole, with laspy: every tile's points have the whole run's colors (matched
by every other dimension: the tiles are cuts of the file), and every
dimension but the colors is the input tile's, in its order.

    python3 scripts/check_survey.py WHOLE_SMOOTHED TILE_IN TILE_OUT [TILE_IN TILE_OUT …]

Prints one line and exits 1 on the first difference.
"""
import sys
from collections import defaultdict

import laspy
import numpy as np

COLORS = ("red", "green", "blue")


def fail(message):
    print(f"check_survey: {message}", file=sys.stderr)
    sys.exit(1)


def keyed(las):
    """Each point's other fields as bytes, and its colors."""
    fields = [f for f in las.points.array.dtype.names if f not in COLORS]
    rest = las.points.array[fields]
    keys = [bytes(r) for r in np.ascontiguousarray(rest).view(np.uint8).reshape(len(rest), -1)]
    colors = np.stack([np.asarray(las[c]) for c in COLORS], 1)
    return keys, colors


def main():
    whole, pairs = sys.argv[1], sys.argv[2:]
    if not pairs or len(pairs) % 2:
        fail("give WHOLE_SMOOTHED and pairs of TILE_IN TILE_OUT")
    expected = defaultdict(list)
    keys, colors = keyed(laspy.read(whole))
    for k, c in zip(keys, colors):
        expected[k].append(tuple(c))
    got = defaultdict(list)
    points = 0
    for tile_in, tile_out in zip(pairs[::2], pairs[1::2]):
        before, after = laspy.read(tile_in), laspy.read(tile_out)
        if len(before.points) != len(after.points):
            fail(f"{tile_out} holds {len(after.points)} points, {tile_in} {len(before.points)}")
        for name in before.point_format.dimension_names:
            if name not in COLORS and not np.array_equal(np.asarray(before[name]), np.asarray(after[name])):
                fail(f"{tile_out}: {name} differs from {tile_in}'s")
        keys, colors = keyed(after)
        for k, c in zip(keys, colors):
            got[k].append(tuple(c))
        points += len(keys)
    for k, cs in got.items():
        if sorted(cs) != sorted(expected.get(k, [])):
            fail(f"a point's colors {sorted(cs)} are not the whole run's {sorted(expected.get(k, []))}")
    if sum(map(len, expected.values())) != points:
        fail(f"the tiles hold {points} points, the whole file {sum(map(len, expected.values()))}")
    print(f"check_survey: {points} points in {len(pairs) // 2} tiles have the whole run's colors")


if __name__ == "__main__":
    main()

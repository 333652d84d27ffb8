#!/usr/bin/env python3
"""Writes meshes/Twistycool_closed_env.obj: the published Twistycool environment plus three
boxes (an end wall, a side wall, a top wall) that close the chamber on the divider's -z side, so
the twisted hole is the only way from there to the open side. Boxes touch the published faces
but do not overlap them; the slits left at the divider's edges (0.5 and 0.76 mm) are far narrower
than the ROBOT (about 50 mm). Run from data/puzzles/."""

SRC = "meshes/Twistycool_env.obj"
DST = "meshes/Twistycool_closed_env.obj"

# (x0, x1), (y0, y1), (z0, z1) in mm, the published mesh's frame.
BOXES = [
    ((14.46045, 472.0), (-24.25, 335.0), (-519.0, -504.8551)),     # end wall behind the chamber
    ((457.9604, 472.0), (-24.25, 335.0), (-504.8551, -293.8551)),  # side wall at +x
    ((14.46045, 457.9604), (321.25, 335.0), (-504.8551, -293.8551)),  # top wall at +y
]

# Outward-wound quads of a box over corner index bits (x, y, z).
QUADS = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def main():
    lines = open(SRC).read().splitlines()
    count = sum(1 for line in lines if line.startswith("v "))
    out = list(lines)
    for (x, y, z) in BOXES:
        first = count + 1
        for i in range(8):
            out.append("v %.6f %.6f %.6f" % (x[i & 1], y[(i >> 1) & 1], z[(i >> 2) & 1]))
        count += 8
        for a, b, c, d in QUADS:
            out.append("f %d %d %d" % (first + a, first + b, first + c))
            out.append("f %d %d %d" % (first + a, first + c, first + d))
    open(DST, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()

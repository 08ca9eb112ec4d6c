#!/usr/bin/env python3
"""Writes the ASCII STL of a cone-nosed body: a cone of half-angle ALPHA (degrees from the
axis) and base radius R, apex down at the origin, under a cylinder of the same radius and
length L, closed by a flat top; N sides, with vertices at the angles 2 pi k / N, so that the
plane y = 0 holds edges and cuts no triangle (the symmetry plane of a half model).

Usage: tools/cone-stl.py ALPHA R L N > file.stl
The built-in cases/meshes/cone-45.stl: tools/cone-stl.py 45 0.026 0.05 64
(the rigid cone of Boom et al. 2024, reference/boom2024_*: R = 0.026 m; the body behind
the cone is not documented there, a cylinder of 0.05 m stands for it)."""
import math
import sys

alpha, r, length, n = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
h = r / math.tan(math.radians(alpha))
ring = lambda z: [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), z) for k in range(n)]
low, high = ring(h), ring(h + length)
apex, centre = (0.0, 0.0, 0.0), (0.0, 0.0, h + length)
tris = []
for k in range(n):
    j = (k + 1) % n
    tris.append((apex, low[j], low[k]))
    tris.append((low[k], low[j], high[j]))
    tris.append((low[k], high[j], high[k]))
    tris.append((centre, high[k], high[j]))
out = ["solid cone"]
for t in tris:
    out += ["facet normal 0 0 0", "outer loop"]
    out += ["vertex %.9e %.9e %.9e" % p for p in t]
    out += ["endloop", "endfacet"]
out.append("endsolid cone")
print("\n".join(out))

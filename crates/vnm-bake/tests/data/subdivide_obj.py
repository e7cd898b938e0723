#!/usr/bin/env python3
"""Midpoint-subdivides an OBJ's triangles N times (each into four at its edge midpoints, shared
midpoints once), for the big-mesh timings of docs/DECISIONS.md ("Open meshes"):

    python3 crates/vnm-bake/tests/data/subdivide_obj.py \
        assets/bunny_in_resin/stanford-bunny.obj bunny2.obj 2   # 1,111,216 triangles

Faces with more than three corners are fanned first; normals and texture coordinates dropped.
"""
import sys


def main(src, dst, times):
    vertices, triangles = [], []
    with open(src) as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                vertices.append(tuple(map(float, p[1:4])))
            elif p[0] == "f":
                face = [int(x.split("/")[0]) - 1 for x in p[1:]]
                for i in range(1, len(face) - 1):
                    triangles.append((face[0], face[i], face[i + 1]))
    for _ in range(times):
        midpoints = {}

        def midpoint(a, b):
            key = (a, b) if a < b else (b, a)
            if key not in midpoints:
                va, vb = vertices[a], vertices[b]
                vertices.append(tuple((x + y) / 2 for x, y in zip(va, vb)))
                midpoints[key] = len(vertices) - 1
            return midpoints[key]

        finer = []
        for a, b, c in triangles:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            finer += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        triangles = finer
    with open(dst, "w") as out:
        for v in vertices:
            out.write("v %.7g %.7g %.7g\n" % v)
        for a, b, c in triangles:
            out.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
    print(f"{dst}: {len(vertices)} vertices, {len(triangles)} triangles")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: subdivide_obj.py IN.obj OUT.obj TIMES")
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))

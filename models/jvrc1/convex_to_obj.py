"""Makes `convex/<LINK>.obj` from the description's convex hulls.

jrl-umi3218/jvrc_description ships each link's shape twice: COLLADA meshes
(`meshes/*.dae`), which Drake does not read, and their convex hulls as qhull
prints them (`convex/jvrc1/<LINK>-ch.txt`: the dimension, the counts of
points, facets and ridges, the points, then each facet's vertex indices).
This writes each hull as a Wavefront OBJ that Drake and Meshcat read: its
vertices to 0.01 mm and its facets as triangles, turned to face outward.
The URDF here names these files in place of the meshes (PROVENANCE.md).

Run it against a checkout of the description, once:

    .venv/bin/python models/jvrc1/convex_to_obj.py PATH/TO/jvrc_description
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def read_hull(path: Path) -> tuple[np.ndarray, list[list[int]]]:
    lines = path.read_text().split("\n")
    if lines[0].strip() != "3":
        raise ValueError(f"{path}: a 3-D hull starts with '3', not {lines[0]!r}")
    n_points, n_facets = (int(x) for x in lines[1].split()[:2])
    points = np.array([[float(x) for x in lines[2 + i].split()] for i in range(n_points)])
    facets = []
    for line in lines[2 + n_points : 2 + n_points + n_facets]:
        fields = [int(x) for x in line.split()]
        if fields[0] != len(fields) - 1 or fields[0] < 3:
            raise ValueError(f"{path}: a facet line is its vertex count then the vertices, not {line!r}")
        facets.append(fields[1:])
    return points, facets


def write_obj(points: np.ndarray, facets: list[list[int]], out: Path) -> None:
    used = sorted({i for f in facets for i in f})
    index = {old: new + 1 for new, old in enumerate(used)}
    centre = points[used].mean(axis=0)
    lines = [f"# convex hull of {out.stem}, from jrl-umi3218/jvrc_description convex/jvrc1 (BSD 2-Clause)"]
    lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in points[used]]
    for f in facets:
        # qhull lists a facet's vertices in no set turn: order them about
        # the facet's centre, then face the normal away from the hull's.
        p = points[f]
        c = p.mean(axis=0)
        normal = np.cross(p[1] - p[0], p[2] - p[0])
        if np.linalg.norm(normal) < 1e-15:
            continue
        normal /= np.linalg.norm(normal)
        u = (p[0] - c) / np.linalg.norm(p[0] - c)
        v = np.cross(normal, u)
        order = np.argsort(np.arctan2((p - c) @ v, (p - c) @ u))
        ring = [f[k] for k in order]
        if np.dot(normal, c - centre) < 0:
            ring.reverse()
        for k in range(1, len(ring) - 1):
            lines.append(f"f {index[ring[0]]} {index[ring[k]]} {index[ring[k + 1]]}")
    out.write_text("\n".join(lines) + "\n")


def main(description: str) -> int:
    hulls = sorted((Path(description) / "convex" / "jvrc1").glob("*-ch.txt"))
    if not hulls:
        print(f"no convex/jvrc1/*-ch.txt under {description}", file=sys.stderr)
        return 2
    for path in hulls:
        points, facets = read_hull(path)
        write_obj(points, facets, HERE / "convex" / f"{path.name.removesuffix('-ch.txt')}.obj")
    print(f"wrote {len(hulls)} hulls into {HERE / 'convex'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))

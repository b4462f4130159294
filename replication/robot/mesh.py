"""The ball's mesh: a fine icosphere as OBJ text (no PyBullet needed)."""
from __future__ import annotations

import numpy as np

BALL_MESH_SUBDIVISIONS = 4  # icosphere: 2,562 vertices (a GEOM_SPHERE renders as a 42-point hull)


def icosphere_obj(subdivisions: int = BALL_MESH_SUBDIVISIONS) -> str:
    """A unit icosphere as OBJ text: the ball is drawn as this fine mesh so that its rendered
    silhouette is a true disc (PyBullet's tiny renderer draws GEOM_SPHERE as a coarse hull that
    covers ~93 % of the disc, biasing the familiar-size estimate by ~+3 %)."""
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
             (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [tuple(np.array(v) / np.linalg.norm(v)) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        cache, new = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                v = (np.array(verts[a]) + np.array(verts[b])) / 2
                verts.append(tuple(v / np.linalg.norm(v)))
                cache[key] = len(verts) - 1
            return cache[key]

        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in verts]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"

"""The packed terrain array (core/terrain.py): its layout and its packing, numpy only.

Configuration code (config/road.py) validates and packs a road with these, so that a
process that reads a scenario without simulating it (the driver node, the launcher)
does not import numba, which costs more than a second of start-up. core/terrain.py
re-exports every name here: its compiled functions read the same layout.
"""
from __future__ import annotations

import math

import numpy as np

# header of the packed terrain array
T_KIND = 0          # 0 plane, 1 grid
T_H0 = 1
T_GX = 2
T_GY = 3
T_MU = 4            # default friction coefficient
T_NPATCH = 5
T_NX = 6
T_NY = 7
T_X0 = 8
T_DX = 9
T_Y0 = 10
T_DY = 11
T_HEADER = 12
PATCH_SIZE = 5


# The road friction of a road that states none: the tyre data's own test surface.
DEFAULT_FRICTION = 1.0


class TerrainError(ValueError):
    """Terrain data that cannot be packed (the reason in the message)."""


def plane(h0=0.0, gx=0.0, gy=0.0, mu=DEFAULT_FRICTION, patches=()):
    return pack("plane", h0=h0, gx=gx, gy=gy, mu=mu, patches=patches)


def pack(kind, *, h0=0.0, gx=0.0, gy=0.0, mu=DEFAULT_FRICTION, patches=(), grid=None):
    patches = np.asarray(patches, dtype=float).reshape(-1, PATCH_SIZE)
    for i, p in enumerate(patches):
        if not (p[0] < p[1] and p[2] < p[3]) or not p[4] >= 0.0:
            raise TerrainError(f"friction patch {i}: expected [x0 < x1, y0 < y1, mu >= 0], got {p.tolist()}")
    if not (math.isfinite(mu) and mu >= 0.0):
        raise TerrainError(f"default friction coefficient must be >= 0 (got {mu!r})")
    head = np.zeros(T_HEADER)
    head[T_H0], head[T_GX], head[T_GY], head[T_MU] = h0, gx, gy, mu
    head[T_NPATCH] = len(patches)
    body = [head, patches.reshape(-1)]
    if kind == "grid":
        xs, ys, zs = grid
        xs, ys, zs = np.asarray(xs, float), np.asarray(ys, float), np.asarray(zs, float)
        if zs.shape != (len(ys), len(xs)) or len(xs) < 2 or len(ys) < 2:
            raise TerrainError(f"height grid: z must have shape (len(y), len(x)) with at least 2x2 points, "
                               f"got z {zs.shape}, x {xs.shape}, y {ys.shape}")
        dx, dy = np.diff(xs), np.diff(ys)
        if not (np.allclose(dx, dx[0], rtol=1e-9) and np.allclose(dy, dy[0], rtol=1e-9) and dx[0] > 0 and dy[0] > 0):
            raise TerrainError("height grid: x and y must be increasing and evenly spaced")
        if not np.all(np.isfinite(zs)):
            raise TerrainError("height grid: heights must be finite")
        head[T_KIND] = 1
        head[T_NX], head[T_NY] = len(xs), len(ys)
        head[T_X0], head[T_DX], head[T_Y0], head[T_DY] = xs[0], dx[0], ys[0], dy[0]
        body.append(zs.reshape(-1))
    elif kind != "plane":
        raise TerrainError(f"terrain kind must be 'plane' or 'grid' (got {kind!r})")
    return np.ascontiguousarray(np.concatenate(body))

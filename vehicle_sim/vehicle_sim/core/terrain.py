"""Terrain: ground height, normal and friction under each contact.

Two kinds of ground, both in the inertial frame I (z up):

* ``plane``: z = h0 + gx X + gy Y (flat, or a constant slope);
* ``grid``: a height map z(X, Y) on a regular grid (bilinear); outside the grid
  the edge heights continue. Reading grid files and a scenario's ``road``
  mapping is configuration: ``vehicle_sim.config.road``.

Friction: the road's coefficient mu, relative to the surface the tyre data
were measured on: 1 is that surface (``DEFAULT_FRICTION``, the default of
a road that states none), 0.3 a road with 0.3 times its grip. It scales the tyre's
friction the Magic Formula way (lambda_mu): peaks scale, slip stiffnesses
stay (tires/models.py). Plus rectangular patches ``[x0, x1, y0, y1, mu]``
in I (the last patch that contains the point wins), e.g. a split-mu or a
wet stretch.

The compiled side sees one float array (``pack``); the contact model asks
``height_normal(T, x, y)`` at the point below the wheel centre and uses the
local tangent plane there.
"""
from __future__ import annotations

import math

from numba import njit

# the array's layout and packing (numpy only; re-exported: T.pack, T.T_MU, ...)
from .terrain_layout import (  # noqa: F401
    DEFAULT_FRICTION, PATCH_SIZE, T_DX, T_DY, T_GX, T_GY, T_H0, T_HEADER, T_KIND, T_MU, T_NPATCH, T_NX, T_NY,
    T_X0, T_Y0, TerrainError, pack, plane)

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT)
def _grid_z(T, i, j):
    nx = int(T[T_NX])
    base = T_HEADER + PATCH_SIZE * int(T[T_NPATCH])
    return T[base + j * nx + i]


@njit(**_JIT)
def height_normal(T, x, y):
    """Ground height at (x, y) and the unit normal there (inertial frame)."""
    if T[T_KIND] == 0.0:
        gx = T[T_GX]
        gy = T[T_GY]
        h = T[T_H0] + gx * x + gy * y
    else:
        nx = int(T[T_NX])
        ny = int(T[T_NY])
        fx = (x - T[T_X0]) / T[T_DX]
        fy = (y - T[T_Y0]) / T[T_DY]
        fx = min(max(fx, 0.0), nx - 1.0)
        fy = min(max(fy, 0.0), ny - 1.0)
        i = min(int(fx), nx - 2)
        j = min(int(fy), ny - 2)
        tx = fx - i
        ty = fy - j
        z00 = _grid_z(T, i, j)
        z10 = _grid_z(T, i + 1, j)
        z01 = _grid_z(T, i, j + 1)
        z11 = _grid_z(T, i + 1, j + 1)
        h = (z00 * (1 - tx) * (1 - ty) + z10 * tx * (1 - ty) + z01 * (1 - tx) * ty + z11 * tx * ty)
        gx = ((z10 - z00) * (1 - ty) + (z11 - z01) * ty) / T[T_DX]
        gy = ((z01 - z00) * (1 - tx) + (z11 - z10) * tx) / T[T_DY]
    n = math.sqrt(1.0 + gx * gx + gy * gy)
    return h, (-gx / n, -gy / n, 1.0 / n)


@njit(**_JIT)
def friction(T, x, y):
    mu = T[T_MU]
    for k in range(int(T[T_NPATCH])):
        b = T_HEADER + PATCH_SIZE * k
        if T[b] <= x <= T[b + 1] and T[b + 2] <= y <= T[b + 3]:
            mu = T[b + 4]
    return mu


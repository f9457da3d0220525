"""Road specifications (a scenario's ``road`` mapping) -> the packed terrain array.

    road:
      terrain: plane          # plane (default) | grid
      height: 0.0             # plane: z = height + slope[0] X + slope[1] Y   (m, inertial frame I)
      slope: [0.0, 0.0]       #   dz/dX, dz/dY
      file: heights.npz       # grid: height-grid file, relative to the scenario file (or absolute)
      friction: 1.0           # the road's friction relative to the tyre data's test surface
                              # (default core.terrain.DEFAULT_FRICTION = 1.0: that surface)
      friction_patches:       # rectangles [x0, x1, y0, y1, mu] in I (m); the last one containing
        - [0, 50, -5, 0, 0.3] #   a point wins, e.g. a split-mu or a wet stretch

Height-grid files: ``.npz`` with arrays ``x`` (nx), ``y`` (ny), ``z`` (ny, nx), or a CSV
whose first row is ``nan, x0, x1, ...`` and each next row ``y_i, z_i0, z_i1, ...``
(m; x and y increasing and evenly spaced). Parsing and reading are here; building and
packing the compiled array (and its meaning) is :mod:`vehicle_sim.core.terrain`.
Every error names the file, the field and the value (config/schema.py).
"""
from __future__ import annotations

import os

import numpy as np

from ..core import terrain_layout as T
from .schema import Checker, ConfigError

ROAD_FIELDS = {"terrain", "height", "slope", "file", "friction", "friction_patches"}
TERRAINS = ("plane", "grid")
DEFAULT_FRICTION = T.DEFAULT_FRICTION


class RoadError(ConfigError, T.TerrainError):
    """A road specification or height-grid file is invalid (also a ``TerrainError``,
    which ``except`` clauses written for the core's packing errors still catch)."""


def check(ck, d, where="road", base_dir=".", need_file=True):
    """The road mapping ``d`` validated with the checker ``ck``, as the keyword arguments
    of the core's terrain (kind, h0, gx, gy, mu, patches; ``grid_file``: the absolute
    path of a grid's file). ``need_file``: a grid's file must exist."""
    d = ck.mapping(d, where, none_ok=True)
    ck.no_unknown(d, ROAD_FIELDS, where)
    kind = ck.get(d, "terrain", where, "choice", default="plane", options=TERRAINS)
    out = {"kind": kind, "mu": ck.get(d, "friction", where, "nonneg", default=DEFAULT_FRICTION),
           "patches": _patches(ck, d.get("friction_patches", []), f"{where}.friction_patches"),
           "h0": 0.0, "gx": 0.0, "gy": 0.0, "grid_file": None}
    if kind == "plane":
        for key in ("file",):
            if key in d:
                ck.fail(f"{where}.{key}", d[key], "only a 'grid' terrain reads a file")
        out["h0"] = ck.get(d, "height", where, "number", default=0.0)
        if "slope" in d:
            out["gx"], out["gy"] = ck.numbers(d["slope"], f"{where}.slope", min_len=2, max_len=2)
    else:
        for key in ("height", "slope"):
            if key in d:
                ck.fail(f"{where}.{key}", d[key], "a 'grid' terrain takes its heights from its file")
        f = ck.get(d, "file", where, "string", nonempty=True)
        out["grid_file"] = path = f if os.path.isabs(f) else os.path.join(base_dir, f)
        if need_file and not os.path.isfile(path):
            ck.fail(f"{where}.file", f, f"no such height-grid file (relative to {base_dir})")
    return out


def _patches(ck, v, where):
    rows = ck.sequence(v, where)
    out = []
    for i, p in enumerate(rows):
        w = f"{where}[{i}]"
        x0, x1, y0, y1, mu = ck.numbers(p, w, min_len=5, max_len=5)
        if not (x0 < x1 and y0 < y1):
            ck.fail(w, p, "expected [x0, x1, y0, y1, mu] with x0 < x1 and y0 < y1")
        ck.nonneg(p[4], f"{w}[4]")
        out.append([x0, x1, y0, y1, mu])
    return out


def from_dict(d, base_dir=".", where="road", ck=None):
    """The packed terrain (core.terrain) of a road mapping; relative grid files are
    taken from ``base_dir``. Errors raise ``ck``'s error (default :class:`RoadError`,
    no file named)."""
    ck = ck or Checker(None, error=RoadError)
    spec = check(ck, d, where, base_dir)
    if spec["kind"] == "plane":
        return T.plane(spec["h0"], spec["gx"], spec["gy"], spec["mu"], spec["patches"])
    f = d["file"]
    try:
        xs, ys, zs = read_height_grid(spec["grid_file"])
        return T.pack("grid", mu=spec["mu"], patches=spec["patches"], grid=(xs, ys, zs))
    except (OSError, KeyError, ValueError) as e:      # TerrainError is a ValueError
        ck.fail(f"{where}.file", f, f"cannot use the height grid {spec['grid_file']}: {_reason(e)}")


def _reason(e):
    if isinstance(e, OSError) and e.strerror:
        return e.strerror
    if isinstance(e, KeyError):
        return f"no array {e.args[0]!r} (an .npz grid needs x, y and z)"
    return str(e)


def read_height_grid(path):
    """(x, y, z) of a height-grid file (see the module docstring); raises OSError,
    KeyError (an .npz without x, y or z) or ValueError (unreadable numbers)."""
    path = os.fspath(path)
    if path.endswith(".npz"):
        with np.load(path) as d:
            for k in ("x", "y", "z"):
                if k not in d.files:
                    raise KeyError(k)
            return d["x"], d["y"], d["z"]
    a = np.loadtxt(path, delimiter=",", ndmin=2)
    return a[0, 1:], a[1:, 0], a[1:, 1:]


def load_grid(path, mu=DEFAULT_FRICTION, patches=()):
    """The packed terrain of a height-grid file; errors name the file."""
    path = os.fspath(path)
    try:
        return T.pack("grid", mu=mu, patches=patches, grid=read_height_grid(path))
    except (OSError, KeyError, ValueError) as e:
        Checker(path, error=RoadError).fail_input(f"cannot use the height grid: {_reason(e)}")
